/**
 * The face model's message handler: loads vae.json and its graphs (onnxruntime-web WASM, one
 * thread) and answers decode / encode requests one at a time in arrival order (a session cannot run
 * twice at once). It runs in the face-model worker (faceModel.worker.ts) — or, for the benchmark's
 * comparison, on the main thread behind the same messages (client.ts, `?faceModelThread=main`).
 */
import * as ort from 'onnxruntime-web/wasm';
import { FaceModel, parseVaeDocument } from './model';
import { LANDMARK_INPUT_SIZE, landmarkInputFromImage } from './normalize';
import type { FromFaceModelWorker, ToFaceModelWorker } from './protocol';

export type Post = (m: FromFaceModelWorker, transfer?: Transferable[]) => void;

const message = (err: unknown) => (err instanceof Error ? err.message : String(err));

async function sha256Hex(bytes: ArrayBuffer): Promise<string> {
  return Array.from(new Uint8Array(await crypto.subtle.digest('SHA-256', bytes)), (b) => b.toString(16).padStart(2, '0')).join('');
}

/** A handler for ToFaceModelWorker messages that answers through `post`. */
export function createFaceModelHost(post: Post): (msg: ToFaceModelWorker) => void {
  let model: FaceModel | null = null;
  let loadError: string | null = 'the face model is still loading';
  let zId: Float32Array | null = null;
  let chain: Promise<void> = Promise.resolve();
  const landmarkInput = new Float32Array(LANDMARK_INPUT_SIZE);
  const scratch = new Float64Array(LANDMARK_INPUT_SIZE);

  async function load(vaeUrl: string, vaeSha256: string | null, wasmBaseUrl: string): Promise<void> {
    ort.env.wasm.wasmPaths = wasmBaseUrl;
    ort.env.wasm.numThreads = 1;
    const baseUrl = vaeUrl.slice(0, vaeUrl.lastIndexOf('/') + 1);
    const res = await fetch(vaeUrl);
    if (!res.ok) throw new Error(`${vaeUrl} is missing (HTTP ${res.status}); run npm run setup (it copies models/face/ to public/models/face/)`);
    const text = await res.arrayBuffer();
    // The manifest pins vae.json, and vae.json pins every graph: a stale copy fails here, not as a wrong face.
    if (vaeSha256 && (await sha256Hex(text)) !== vaeSha256) throw new Error(`${vaeUrl} is not the file the manifest lists (sha256 differs); run npm run setup`);
    let json: unknown;
    try {
      json = JSON.parse(new TextDecoder().decode(text));
    } catch {
      throw new Error(`${vaeUrl} is not valid JSON; export the face model again`);
    }
    const doc = parseVaeDocument(json, vaeUrl);
    model = await FaceModel.create(ort as unknown as Parameters<typeof FaceModel.create>[0], doc, async (file) => {
      const r = await fetch(`${baseUrl}${file}`);
      if (!r.ok) throw new Error(`${baseUrl}${file} is missing (HTTP ${r.status}); run npm run setup`);
      return new Uint8Array(await r.arrayBuffer());
    });
  }

  async function handle(msg: ToFaceModelWorker): Promise<void> {
    if (msg.type === 'setIdentity') {
      zId = msg.zId;
      return;
    }
    if (msg.type === 'init') return;
    const m = model;
    if (!m) return post({ type: 'error', id: msg.id, message: loadError ?? 'the face model is not loaded' });
    try {
      if (msg.type === 'encodeIdentity') {
        const code = await m.encodeIdentity(msg.neutral);
        return post({ type: 'identityCode', id: msg.id, zId: code }, [code.buffer]);
      }
      const t0 = performance.now();
      const e = msg.expression;
      let normalizeMs: number | undefined;
      let zExp: Float32Array;
      if (e.kind === 'landmarks') {
        landmarkInputFromImage(e.landmarks, e.aspect, e.mirrored, landmarkInput, scratch);
        normalizeMs = performance.now() - t0;
        zExp = await m.expressionFromLandmarks(landmarkInput);
      } else if (e.kind === 'weights') {
        zExp = await m.encodeExpression(e.weights);
      } else {
        zExp = e.zExp;
      }
      const t1 = performance.now();
      const batch = zExp.length / m.doc.nExp;
      const id = msg.zId ?? zId;
      // One identity for the whole batch unless the request brought one per row; none = the mean face.
      let ids: Float32Array;
      if (id && id.length === m.doc.nId * batch) ids = id;
      else {
        ids = new Float32Array(m.doc.nId * batch);
        if (id && id.length === m.doc.nId) for (let b = 0; b < batch; b++) ids.set(id, b * m.doc.nId);
      }
      const vertices = await m.decode(ids, zExp);
      const t2 = performance.now();
      const code = zExp.slice();
      post(
        { type: 'vertices', id: msg.id, vertices, zExp: code, timings: { normalizeMs, expressionMs: t1 - t0 - (normalizeMs ?? 0), decodeMs: t2 - t1, totalMs: t2 - t0 } },
        [vertices.buffer, code.buffer],
      );
    } catch (err) {
      post({ type: 'error', id: msg.id, message: message(err) });
    }
  }

  return (msg: ToFaceModelWorker) => {
    if (msg.type === 'init') {
      chain = chain.then(async () => {
        try {
          await model?.dispose();
          model = null;
          await load(msg.vaeUrl, msg.vaeSha256, msg.wasmBaseUrl);
          loadError = null;
          const m = model!;
          const d = m.doc;
          const linearDeltas = m.linear ? m.linear.deltas.slice() : null;
          post(
            {
              type: 'ready',
              info: {
                preset: d.preset, nId: d.nId, nExp: d.nExp, nVertices: d.nVertices, blendshapeNames: d.blendshapeNames,
                reference: d.reference.slice(), triangles: d.triangles ? d.triangles.slice() : null,
                hasLandmarkModel: m.hasLandmarkModel, linearDeltas, linearError: m.linearError,
              },
            },
            linearDeltas ? [linearDeltas.buffer] : [],
          );
        } catch (err) {
          model = null;
          loadError = `Semantic face model unavailable: ${message(err)}`;
          post({ type: 'unavailable', message: loadError });
        }
      });
      return;
    }
    chain = chain.then(() => handle(msg));
  };
}
