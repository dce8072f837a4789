/**
 * The semantic face model (seed 003) in onnxruntime-web: vae.json (training/vae/export.py, format
 * `mimic.vae-onnx` version 1) and its ONNX graphs — identity encoder (neutral cm → z_id),
 * expression encoder (52 blendweights → z_exp), decoder (z_id, z_exp → 468 × 3 cm, the reference
 * mesh included) and landmark model (936 normalised landmark coordinates → z_exp).
 * The onnxruntime module is passed in: the worker uses the WASM build, the tests the Node build.
 * No DOM, no three.js.
 */
import type * as OrtTypes from 'onnxruntime-web';
import { LINEAR_WEIGHT_COUNT, parseLinearBaseline, type LinearBaseline } from './linear';
import { LANDMARK_INPUT_SIZE } from './normalize';

export type Ort = typeof OrtTypes;

export const VAE_FORMAT = 'mimic.vae-onnx';
export const VAE_VERSION = 1;
/** The four graphs, by their file stem in vae.json's `models`. */
export const VAE_PARTS = ['identity_encoder', 'expression_encoder', 'decoder', 'landmark_model'] as const;
export type VaePart = (typeof VAE_PARTS)[number];

export interface VaePartInfo {
  readonly file: string;
  readonly sha256: string;
  readonly inputs: readonly string[];
  readonly outputs: readonly string[];
}

/** vae.json, validated. */
export interface VaeDocument {
  readonly preset: string;
  readonly nId: number;
  readonly nExp: number;
  readonly nVertices: number;
  readonly blendshapeNames: readonly string[];
  /** nVertices × 3 cm: the mean neutral the decoder's displacements are added to. */
  readonly reference: Float32Array;
  /** Three vertex indices per triangle (898 for MediaPipe's topology), or null when not exported. */
  readonly triangles: Uint16Array | null;
  /** The landmark model is optional (trained with --no-landmarks it is absent). */
  readonly parts: Readonly<Partial<Record<VaePart, VaePartInfo>>>;
  /** The linear baseline's file (linear.bin) and its sha256, when the export lists one. */
  readonly linearFile: string | null;
  readonly linearSha256: string | null;
}

function fail(source: string, what: string): never {
  throw new Error(`face model ${source}: ${what}; re-export it with python -m training.vae.export`);
}

function positiveInt(v: unknown, key: string, source: string): number {
  if (typeof v !== 'number' || !Number.isInteger(v) || v <= 0) fail(source, `"${key}" must be a positive integer, got ${JSON.stringify(v)}`);
  return v;
}

function numbers(v: unknown, key: string, length: number, source: string): number[] {
  if (!Array.isArray(v) || v.length !== length) fail(source, `"${key}" must be ${length} numbers, got ${Array.isArray(v) ? v.length : typeof v}`);
  for (let i = 0; i < v.length; i++) if (typeof v[i] !== 'number' || !Number.isFinite(v[i])) fail(source, `"${key}"[${i}] is not a finite number`);
  return v as number[];
}

/** Validate parsed vae.json; throws an Error naming the first problem. */
export function parseVaeDocument(json: unknown, source = 'vae.json'): VaeDocument {
  if (typeof json !== 'object' || json === null || Array.isArray(json)) fail(source, 'expected a JSON object');
  const o = json as Record<string, unknown>;
  if (o.format !== VAE_FORMAT) fail(source, `format is ${JSON.stringify(o.format)}, expected "${VAE_FORMAT}"`);
  if (o.version !== VAE_VERSION) fail(source, `version is ${JSON.stringify(o.version)}, expected ${VAE_VERSION}`);
  const nId = positiveInt(o.n_id, 'n_id', source);
  const nExp = positiveInt(o.n_exp, 'n_exp', source);
  const nVertices = positiveInt(o.n_vertices, 'n_vertices', source);
  const names = o.blendshape_names;
  if (!Array.isArray(names) || names.length !== LINEAR_WEIGHT_COUNT || names.some((n) => typeof n !== 'string')) {
    fail(source, `"blendshape_names" must be the ${LINEAR_WEIGHT_COUNT} blendshape names`);
  }
  const reference = Float32Array.from(numbers(o.reference, 'reference', nVertices * 3, source));
  let triangles: Uint16Array | null = null;
  if (o.triangles !== null && o.triangles !== undefined) {
    if (!Array.isArray(o.triangles) || o.triangles.length % 3 !== 0) fail(source, '"triangles" must be a flat list of vertex index triples');
    for (let i = 0; i < o.triangles.length; i++) {
      const t = o.triangles[i];
      if (!Number.isInteger(t) || t < 0 || t >= nVertices) fail(source, `triangles[${i}] = ${JSON.stringify(t)} is not a vertex index`);
    }
    triangles = Uint16Array.from(o.triangles as number[]);
  }
  const models = o.models;
  if (typeof models !== 'object' || models === null) fail(source, '"models" is missing');
  const parts: Partial<Record<VaePart, VaePartInfo>> = {};
  for (const part of VAE_PARTS) {
    const m = (models as Record<string, unknown>)[part] as Record<string, unknown> | undefined;
    if (!m) {
      if (part === 'landmark_model') continue;
      fail(source, `"models" has no ${part}`);
    }
    if (typeof m.file !== 'string' || !/^[\w.-]+\.onnx$/.test(m.file)) fail(source, `${part}.file must be a plain .onnx file name`);
    if (typeof m.sha256 !== 'string' || !/^[0-9a-f]{64}$/.test(m.sha256)) fail(source, `${part}.sha256 must be 64 hex digits`);
    if (!Array.isArray(m.inputs) || !Array.isArray(m.outputs) || m.outputs.length !== 1) fail(source, `${part} must list its inputs and one output`);
    parts[part] = { file: m.file, sha256: m.sha256, inputs: m.inputs as string[], outputs: m.outputs as string[] };
  }
  const linear = o.linear as { file?: unknown; sha256?: unknown } | undefined;
  const linearFile = linear && typeof linear.file === 'string' && /^[\w.-]+$/.test(linear.file) ? linear.file : null;
  const linearSha256 = linear && typeof linear.sha256 === 'string' && /^[0-9a-f]{64}$/.test(linear.sha256) ? linear.sha256 : null;
  return { preset: String(o.preset ?? 'unknown'), nId, nExp, nVertices, blendshapeNames: names as string[], reference, triangles, parts, linearFile, linearSha256 };
}

/** Reads one file of the export folder (a fetch in the browser, a file read in tests). */
export type ReadBytes = (file: string) => Promise<Uint8Array>;

async function sha256Hex(bytes: Uint8Array): Promise<string> {
  const digest = await crypto.subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>);
  return Array.from(new Uint8Array(digest), (b) => b.toString(16).padStart(2, '0')).join('');
}

/** Loaded sessions; every method takes and returns flat float32 batches (B rows). */
export class FaceModel {
  private constructor(
    private readonly ort: Ort,
    readonly doc: VaeDocument,
    private readonly sessions: Readonly<Partial<Record<VaePart, OrtTypes.InferenceSession>>>,
    readonly linear: LinearBaseline | null,
    /** Why `linear` is null (linear.bin missing or malformed), else null. */
    readonly linearError: string | null,
  ) {}

  /**
   * Open every graph vae.json lists, after checking each file's sha256 against it (a stale copy
   * would decode a wrong face without any error). The linear baseline is optional: when linear.bin
   * is missing or malformed, `linear` is null and `linearError` says why.
   */
  static async create(ort: Ort, doc: VaeDocument, read: ReadBytes): Promise<FaceModel> {
    const sessions: Partial<Record<VaePart, OrtTypes.InferenceSession>> = {};
    for (const part of VAE_PARTS) {
      const info = doc.parts[part];
      if (!info) continue;
      const bytes = await read(info.file);
      const got = await sha256Hex(bytes);
      if (got !== info.sha256) throw new Error(`face model ${info.file}: sha256 ${got.slice(0, 12)}… does not match vae.json (${info.sha256.slice(0, 12)}…); copy the export again (npm run setup)`);
      sessions[part] = await ort.InferenceSession.create(bytes, { executionProviders: ['wasm'] });
    }
    let linear: LinearBaseline | null = null;
    let linearError: string | null = null;
    try {
      const file = doc.linearFile ?? 'linear.bin';
      const bytes = await read(file);
      if (doc.linearSha256 && (await sha256Hex(bytes)) !== doc.linearSha256) throw new Error(`${file}: sha256 does not match vae.json; copy the export again (npm run setup)`);
      linear = parseLinearBaseline(bytes, doc.nVertices, file);
    } catch (err) {
      linearError = err instanceof Error ? err.message : String(err);
    }
    return new FaceModel(ort, doc, sessions, linear, linearError);
  }

  get hasLandmarkModel(): boolean {
    return this.sessions.landmark_model !== undefined;
  }

  private async run(part: VaePart, inputs: readonly Float32Array[], widths: readonly number[]): Promise<Float32Array> {
    const session = this.sessions[part];
    const info = this.doc.parts[part];
    if (!session || !info) throw new Error(`the face model has no ${part.replace('_', ' ')}`);
    const batch = inputs[0].length / widths[0];
    const feeds: Record<string, OrtTypes.Tensor> = {};
    inputs.forEach((x, i) => {
      if (!Number.isInteger(batch) || batch < 1 || x.length !== batch * widths[i]) {
        throw new Error(`${part}: input ${info.inputs[i]} has ${x.length} numbers, expected a multiple of ${widths[i]} matching the batch`);
      }
      feeds[info.inputs[i]] = new this.ort.Tensor('float32', x, [batch, widths[i]]);
    });
    const out = await session.run(feeds);
    return out[info.outputs[0]].data as Float32Array;
  }

  /** (B × nId) identity codes + (B × nExp) expression codes → (B × nVertices·3) cm. */
  decode(zId: Float32Array, zExp: Float32Array): Promise<Float32Array> {
    return this.run('decoder', [zId, zExp], [this.doc.nId, this.doc.nExp]);
  }

  /** (B × nVertices·3) neutral meshes, cm, canonical frame, rigid motion removed → (B × nId). */
  encodeIdentity(neutral: Float32Array): Promise<Float32Array> {
    return this.run('identity_encoder', [neutral], [this.doc.nVertices * 3]);
  }

  /** (B × 52) blendweights in MediaPipe's order (`_neutral` ignored by the model) → (B × nExp). */
  encodeExpression(weights: Float32Array): Promise<Float32Array> {
    return this.run('expression_encoder', [weights], [LINEAR_WEIGHT_COUNT]);
  }

  /** (B × 936) normalised landmarks (normalize.ts) → (B × nExp). */
  expressionFromLandmarks(landmarks: Float32Array): Promise<Float32Array> {
    return this.run('landmark_model', [landmarks], [LANDMARK_INPUT_SIZE]);
  }

  async dispose(): Promise<void> {
    for (const s of Object.values(this.sessions)) await s?.release();
  }
}
