// The committed face-api FaceExpressionNet ONNX model in onnxruntime-web (wasm backend, run in Node)
// against face-api's own tfjs outputs, tests/vectors/canonical_faceapi.v1.json.
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import * as ort from 'onnxruntime-web';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';

const ROOT = path.resolve(import.meta.dirname, '../../..');
const MODEL = path.join(ROOT, 'models/canonical/face_expression.onnx');
const VECTORS = path.join(ROOT, 'tests/vectors/canonical_faceapi.v1.json');
const HINT = 'regenerate with `.venv/bin/python -m training.convert.faceapi` (and the vectors with training.convert.faceapi_vectors)';
const SIZE = 112;

interface Case { name: string; rgb_b64: string; expected: number[]; expected_label: string }
const doc = JSON.parse(readFileSync(VECTORS, 'utf8')) as {
  format: string; version: number; labels: string[]; tolerance: { abs: number }; cases: Case[];
};
const sidecar = JSON.parse(readFileSync(`${MODEL}.json`, 'utf8')) as {
  sha256: string; labels: string[]; input: { name: string; shape: (string | number)[] }; output: { name: string };
  outputs: { name: string }[];
};
// The `cnn` feature block: onnxruntime (Python, the reference) on the same crops.
const FEATURE_VECTORS = path.join(ROOT, 'tests/vectors/canonical_faceapi_features.v1.json');
const features = JSON.parse(readFileSync(FEATURE_VECTORS, 'utf8')) as {
  model: { sha256: string; output: string }; tolerance: { abs: number; rel: number }; cases: { name: string; expected: number[] }[];
};
const FEATURE_HINT = 'regenerate with `.venv/bin/python -m training.convert.faceapi_features`';

/** The NHWC float32 0..255 tensor the model takes, from 112*112*3 RGB bytes. */
function toInput(rgb: Uint8Array, batch = 1): ort.Tensor {
  return new ort.Tensor('float32', Float32Array.from(rgb), [batch, SIZE, SIZE, 3]);
}

describe('face-api FaceExpressionNet (ONNX) in onnxruntime-web', () => {
  let session: ort.InferenceSession;
  const bytes = readFileSync(MODEL);

  beforeAll(async () => {
    ort.env.wasm.numThreads = 1; // no worker threads under vitest
    session = await ort.InferenceSession.create(new Uint8Array(bytes), { executionProviders: ['wasm'] });
  });
  afterAll(async () => { await session?.release(); });

  it('is the file the sidecar describes', () => {
    expect(createHash('sha256').update(bytes).digest('hex'), HINT).toBe(sidecar.sha256);
    expect(sidecar.labels).toEqual(doc.labels);
    expect(session.inputNames).toEqual([sidecar.input.name]);
    expect(session.outputNames).toEqual(sidecar.outputs.map((o) => o.name));
    expect(session.outputNames).toEqual([sidecar.output.name, 'features']);
    expect(features.model.sha256, FEATURE_HINT).toBe(sidecar.sha256);
  });

  it.each(features.cases.map((c) => [c.name, c] as const))('%s: the cnn block matches onnxruntime (Python)', async (name, f) => {
    const c = doc.cases.find((x) => x.name === name)!;
    const out = await session.run({ [sidecar.input.name]: toInput(new Uint8Array(Buffer.from(c.rgb_b64, 'base64'))) });
    const got = out[features.model.output].data as Float32Array;
    expect(got).toHaveLength(256);
    for (let i = 0; i < got.length; i++) {
      const tol = features.tolerance.abs + features.tolerance.rel * Math.abs(f.expected[i]);
      expect(Math.abs(got[i] - f.expected[i]), `${name}[${i}]; ${FEATURE_HINT}`).toBeLessThanOrEqual(tol);
    }
  });

  it.each(doc.cases.map((c) => [c.name, c] as const))('%s matches tfjs', async (_name, c) => {
    const rgb = new Uint8Array(Buffer.from(c.rgb_b64, 'base64'));
    expect(rgb.length).toBe(SIZE * SIZE * 3);
    const out = await session.run({ [sidecar.input.name]: toInput(rgb) });
    const p = Array.from(out[sidecar.output.name].data as Float32Array);
    expect(p).toHaveLength(doc.labels.length);
    const maxDiff = Math.max(...p.map((v, i) => Math.abs(v - c.expected[i])));
    expect(maxDiff, `${c.name}: max |dp| ${maxDiff}; ${HINT}`).toBeLessThanOrEqual(doc.tolerance.abs);
    expect(doc.labels[p.indexOf(Math.max(...p))]).toBe(c.expected_label);
  });

  it('runs a batch', async () => {
    const n = doc.cases.length;
    const all = new Uint8Array(n * SIZE * SIZE * 3);
    doc.cases.forEach((c, i) => all.set(Buffer.from(c.rgb_b64, 'base64'), i * SIZE * SIZE * 3));
    const out = await session.run({ [sidecar.input.name]: toInput(all, n) });
    const p = out[sidecar.output.name];
    expect(p.dims).toEqual([n, doc.labels.length]);
    const data = p.data as Float32Array;
    doc.cases.forEach((c, i) => {
      c.expected.forEach((e, j) => expect(Math.abs(data[i * doc.labels.length + j] - e)).toBeLessThanOrEqual(doc.tolerance.abs));
    });
  });
});
