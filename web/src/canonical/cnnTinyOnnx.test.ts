// The tiny canonical-expression CNN (training/cnn, preset `tiny`) in onnxruntime-web (wasm backend, run
// in Node) against the PyTorch outputs in tests/vectors/cnn_tiny.v1.json, which embeds the ONNX model.
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import * as ort from 'onnxruntime-web';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';

const ROOT = path.resolve(import.meta.dirname, '../../..');
const VECTORS = path.join(ROOT, 'tests/vectors/cnn_tiny.v1.json');
const HINT = 'regenerate with `.venv/bin/python -m training.cnn.smoke --vectors tests/vectors/cnn_tiny.v1.json`';

interface TensorSpec { shape: number[]; dims: (number | string)[]; dtype: string }
interface Case { pixels_u8: number[]; expected_logits: number[]; expected_probabilities: number[]; expected_label: string }
const doc = JSON.parse(readFileSync(VECTORS, 'utf8')) as {
  format: string; version: number; kind: string; labels: string[]; model_sha256: string; model_bytes: number;
  model_onnx_b64: string; inputs: Record<string, TensorSpec>; outputs: Record<string, TensorSpec & { expected: string }>;
  tolerance: { abs: number }; cases: Case[];
};
const image = doc.inputs.image;
const pixelsPerImage = image.shape.reduce((a, b) => a * b, 1);
const nLabels = doc.labels.length;

/** The (N, 1, S, S) float32 grey/255 tensor the graph takes, from N row-major uint8 crops. */
function toInput(cases: Case[]): ort.Tensor {
  const data = new Float32Array(cases.length * pixelsPerImage);
  cases.forEach((c, i) => c.pixels_u8.forEach((v, j) => { data[i * pixelsPerImage + j] = v / 255; }));
  return new ort.Tensor('float32', data, [cases.length, ...image.shape.slice(1)]);
}

function maxAbsDiff(got: ArrayLike<number>, want: number[], offset = 0): number {
  return Math.max(...want.map((w, j) => Math.abs(got[offset + j] - w)));
}

describe('tiny canonical CNN (ONNX, from the vectors file) in onnxruntime-web', () => {
  let session: ort.InferenceSession;
  const bytes = new Uint8Array(Buffer.from(doc.model_onnx_b64, 'base64'));

  beforeAll(async () => {
    ort.env.wasm.numThreads = 1; // no worker threads under vitest
    session = await ort.InferenceSession.create(bytes, { executionProviders: ['wasm'] });
  });
  afterAll(async () => { await session?.release(); });

  it('is the model the vectors describe', () => {
    expect(doc.format).toBe('mimic.cnn-vectors');
    expect(doc.version).toBe(1);
    expect(doc.kind).toBe('cnn');
    expect(doc.labels).toEqual(['anger', 'disgust', 'fear', 'joy', 'neutral', 'sadness', 'surprise']);
    expect(bytes.length, HINT).toBe(doc.model_bytes);
    expect(createHash('sha256').update(bytes).digest('hex'), HINT).toBe(doc.model_sha256);
    expect(doc.cases.length).toBeGreaterThan(0);
  });

  it('has the input and output names and shapes the vectors give', () => {
    expect(session.inputNames).toEqual(Object.keys(doc.inputs));
    expect(session.outputNames).toEqual(Object.keys(doc.outputs));
    const specs = [
      ...session.inputMetadata.map((m) => [m, doc.inputs[m.name]] as const),
      ...session.outputMetadata.map((m) => [m, doc.outputs[m.name]] as const),
    ];
    for (const [meta, spec] of specs) {
      expect(meta.isTensor, meta.name).toBe(true);
      if (!meta.isTensor) continue;
      expect(meta.type, meta.name).toBe(spec.dtype);
      expect(meta.shape, meta.name).toEqual(spec.dims);
      expect(spec.shape.length, meta.name).toBe(spec.dims.length);
      spec.dims.forEach((d, i) => { if (typeof d === 'number') expect(spec.shape[i], meta.name).toBe(d); });
    }
    expect(doc.outputs.logits.shape).toEqual([1, nLabels]);
    expect(doc.cases.every((c) => c.pixels_u8.length === pixelsPerImage)).toBe(true);
  });

  it.each(doc.cases.map((c, i) => [i, c.expected_label, c] as const))(
    'case %i (%s) matches PyTorch', async (i, _label, c) => {
      const out = await session.run({ image: toInput([c]) });
      for (const [name, spec] of Object.entries(doc.outputs)) {
        const t = out[name];
        expect(t.dims, name).toEqual(spec.shape);
        const want = c[spec.expected as keyof Case] as number[];
        const d = maxAbsDiff(t.data as Float32Array, want);
        expect(d, `case ${i} ${name}: max |diff| ${d}; ${HINT}`).toBeLessThanOrEqual(doc.tolerance.abs);
      }
      const p = Array.from(out.probabilities.data as Float32Array);
      expect(p.reduce((a, b) => a + b, 0)).toBeCloseTo(1, 5);
      expect(doc.labels[p.indexOf(Math.max(...p))]).toBe(c.expected_label);
    });

  it('runs all cases as one batch', async () => {
    const n = doc.cases.length;
    const out = await session.run({ image: toInput(doc.cases) });
    for (const [name, spec] of Object.entries(doc.outputs)) {
      const t = out[name];
      expect(t.dims, name).toEqual([n, nLabels]);
      doc.cases.forEach((c, i) => {
        const d = maxAbsDiff(t.data as Float32Array, c[spec.expected as keyof Case] as number[], i * nLabels);
        expect(d, `batch case ${i} ${name}`).toBeLessThanOrEqual(doc.tolerance.abs);
      });
    }
  });
});
