// The committed fer FER2013 mini-Xception ONNX model in onnxruntime-web (wasm backend, run in Node)
// against the original Keras outputs, tests/vectors/canonical_fer.v1.json.
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import * as ort from 'onnxruntime-web';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';

const ROOT = path.resolve(import.meta.dirname, '../../..');
const MODEL = path.join(ROOT, 'models/canonical/fer_mini_xception.onnx');
const VECTORS = path.join(ROOT, 'tests/vectors/canonical_fer.v1.json');
const HINT = 'regenerate with `.venv/bin/python -m training.convert.fer` (and the vectors with training.convert.fer_vectors)';
const SIZE = 64;

interface Case { name: string; grey_b64: string; expected: number[]; expected_label: string }
const doc = JSON.parse(readFileSync(VECTORS, 'utf8')) as { labels: string[]; tolerance: { abs: number }; cases: Case[] };
const sidecar = JSON.parse(readFileSync(`${MODEL}.json`, 'utf8')) as {
  sha256: string; labels: string[]; input: { name: string }; output: { name: string };
};

describe('fer mini-Xception (ONNX) in onnxruntime-web', () => {
  let session: ort.InferenceSession;
  const bytes = readFileSync(MODEL);

  beforeAll(async () => {
    ort.env.wasm.numThreads = 1;
    session = await ort.InferenceSession.create(new Uint8Array(bytes), { executionProviders: ['wasm'] });
  });
  afterAll(async () => { await session?.release(); });

  it('is the file the sidecar describes', () => {
    expect(createHash('sha256').update(bytes).digest('hex'), HINT).toBe(sidecar.sha256);
    expect(sidecar.labels).toEqual(doc.labels);
  });

  it.each(doc.cases.map((c) => [c.name, c] as const))('%s matches Keras', async (_name, c) => {
    const grey = Float32Array.from(Buffer.from(c.grey_b64, 'base64'));
    expect(grey.length).toBe(SIZE * SIZE);
    const out = await session.run({ [sidecar.input.name]: new ort.Tensor('float32', grey, [1, SIZE, SIZE, 1]) });
    const p = Array.from(out[sidecar.output.name].data as Float32Array);
    const maxDiff = Math.max(...p.map((v, i) => Math.abs(v - c.expected[i])));
    expect(maxDiff, `${c.name}: max |dp| ${maxDiff}; ${HINT}`).toBeLessThanOrEqual(doc.tolerance.abs);
    expect(doc.labels[p.indexOf(Math.max(...p))]).toBe(c.expected_label);
  });
});
