// The semantic face model (model.ts) in onnxruntime-web (wasm backend, run in Node): vae.json
// validation, and — with an exported model in models/face/ (or MIMIC_FACE_MODEL_DIR) — the graphs
// themselves, against the Python reference's outputs in tests/vectors/face_landmark_input.v1.json.
import { createHash } from 'node:crypto';
import fs from 'node:fs';
import path from 'node:path';
import * as ort from 'onnxruntime-web';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { FaceModel, parseVaeDocument, type VaeDocument } from './model';
import { linearDecode } from './linear';
import { landmarkInputFromImage } from './normalize';

const ROOT = path.resolve(import.meta.dirname, '../../..');
const DIR = process.env.MIMIC_FACE_MODEL_DIR ?? path.join(ROOT, 'models/face');
const HAS_MODEL = fs.existsSync(path.join(DIR, 'vae.json'));
const VECTORS = path.join(ROOT, 'tests/vectors/face_landmark_input.v1.json');
const HINT = 'regenerate with `.venv/bin/python -m training.vae.vectors` after exporting the model';

function minimalDoc(over: Record<string, unknown> = {}): Record<string, unknown> {
  const part = (file: string, inputs: string[], outputs: string[]) => ({ file, sha256: 'a'.repeat(64), inputs, outputs });
  return {
    format: 'mimic.vae-onnx', version: 1, preset: 'tiny', n_id: 8, n_exp: 16, n_vertices: 3,
    blendshape_names: Array.from({ length: 52 }, (_, i) => `b${i}`), reference: [0, 0, 0, 1, 0, 0, 0, 1, 0], triangles: [0, 1, 2],
    models: {
      identity_encoder: part('identity_encoder.onnx', ['neutral'], ['z_id']),
      expression_encoder: part('expression_encoder.onnx', ['weights'], ['z_exp']),
      decoder: part('decoder.onnx', ['z_id', 'z_exp'], ['vertices']),
    },
    ...over,
  };
}

describe('parseVaeDocument', () => {
  it('reads sizes, reference and triangles; the landmark model is optional', () => {
    const d = parseVaeDocument(minimalDoc());
    expect([d.nId, d.nExp, d.nVertices]).toEqual([8, 16, 3]);
    expect(Array.from(d.triangles!)).toEqual([0, 1, 2]);
    expect(d.parts.landmark_model).toBeUndefined();
    expect(d.linearFile).toBeNull();
  });

  it.each([
    [{ format: 'other' }, /format is "other", expected "mimic.vae-onnx"/],
    [{ version: 2 }, /version is 2, expected 1/],
    [{ n_id: 0 }, /"n_id" must be a positive integer/],
    [{ reference: [0, 0] }, /"reference" must be 9 numbers, got 2/],
    [{ triangles: [0, 1, 7] }, /triangles\[2\] = 7 is not a vertex index/],
    [{ blendshape_names: ['a'] }, /52 blendshape names/],
    [{ models: { decoder: {} } }, /"models" has no identity_encoder/],
  ])('names the problem: %j', (over, msg) => {
    expect(() => parseVaeDocument(minimalDoc(over), 'vae.json')).toThrow(msg);
    expect(() => parseVaeDocument(minimalDoc(over), 'vae.json')).toThrow(/re-export it/);
  });

  it('refuses a file name that leaves the folder', () => {
    const doc = minimalDoc();
    (doc.models as Record<string, Record<string, unknown>>).decoder.file = '../x.onnx';
    expect(() => parseVaeDocument(doc)).toThrow(/decoder.file must be a plain .onnx file name/);
  });
});

describe.skipIf(!HAS_MODEL)(`the exported model in ${path.relative(ROOT, DIR)} (skipped until it is exported there)`, () => {
  let doc: VaeDocument;
  let model: FaceModel;
  const read = async (file: string) => new Uint8Array(fs.readFileSync(path.join(DIR, file)));

  beforeAll(async () => {
    ort.env.wasm.numThreads = 1; // no worker threads under vitest
    doc = parseVaeDocument(JSON.parse(fs.readFileSync(path.join(DIR, 'vae.json'), 'utf8')));
    model = await FaceModel.create(ort, doc, read);
  });
  afterAll(async () => { await model?.dispose(); });

  it('opens every graph it lists, with 898 triangles on 468 vertices', () => {
    expect(doc.nVertices).toBe(468);
    expect(doc.triangles!.length).toBe(898 * 3);
    expect(model.hasLandmarkModel).toBe(Boolean(doc.parts.landmark_model));
    for (const p of Object.values(doc.parts)) expect(createHash('sha256').update(fs.readFileSync(path.join(DIR, p!.file))).digest('hex')).toBe(p!.sha256);
  });

  it('refuses a graph whose sha256 does not match vae.json', async () => {
    const tampered = { ...doc, parts: { ...doc.parts, decoder: { ...doc.parts.decoder!, sha256: '0'.repeat(64) } } };
    await expect(FaceModel.create(ort, tampered, read)).rejects.toThrow(/decoder.onnx: sha256 .* does not match vae.json/);
  });

  it('decodes the mean identity with a neutral expression close to the reference mesh', async () => {
    const zExp = await model.encodeExpression(new Float32Array(52));
    const v = await model.decode(new Float32Array(doc.nId), zExp);
    expect(v.length).toBe(1404);
    let sum = 0;
    for (let i = 0; i < 468; i++) sum += Math.hypot(v[3 * i] - doc.reference[3 * i], v[3 * i + 1] - doc.reference[3 * i + 1], v[3 * i + 2] - doc.reference[3 * i + 2]);
    expect((10 * sum) / 468, 'mean distance to the reference, mm').toBeLessThan(3);
  });

  it('opens the jaw for jawOpen and decodes a batch as its rows', async () => {
    const w = new Float32Array(2 * 52);
    w[52 + 25] = 1; // row 1: jawOpen
    const z = await model.encodeExpression(w);
    const both = await model.decode(new Float32Array(2 * doc.nId), z);
    const gap = (v: Float32Array, o: number) => Math.hypot(v[o + 3 * 13] - v[o + 3 * 14], v[o + 3 * 13 + 1] - v[o + 3 * 14 + 1], v[o + 3 * 13 + 2] - v[o + 3 * 14 + 2]);
    expect(gap(both, 1404) - gap(both, 0), 'inner-lip gap jawOpen − neutral, cm').toBeGreaterThan(0.3);
    const single = await model.decode(new Float32Array(doc.nId), z.slice(doc.nExp));
    for (let i = 0; i < 1404; i++) expect(Math.abs(single[i] - both[1404 + i])).toBeLessThan(1e-5);
  });

  it('encodes a neutral back to an identity that decodes to it', async () => {
    const zId = await model.encodeIdentity(doc.reference);
    expect(zId.length).toBe(doc.nId);
    const v = await model.decode(zId, await model.encodeExpression(new Float32Array(52)));
    let sum = 0;
    for (let i = 0; i < 468; i++) sum += Math.hypot(v[3 * i] - doc.reference[3 * i], v[3 * i + 1] - doc.reference[3 * i + 1], v[3 * i + 2] - doc.reference[3 * i + 2]);
    expect((10 * sum) / 468).toBeLessThan(3);
  });

  it('ships a linear baseline that fits the model', () => {
    expect(model.linearError).toBeNull();
    expect(model.linear!.deltas.length).toBe(52 * 1404);
  });

  it('checks input sizes', async () => {
    await expect(model.decode(new Float32Array(3), new Float32Array(doc.nExp))).rejects.toThrow(/multiple of/);
  });

  // The vectors were written with one particular export: only that one is compared.
  const vec = fs.existsSync(VECTORS) ? JSON.parse(fs.readFileSync(VECTORS, 'utf8')) : null;
  const sameModel = vec !== null && HAS_MODEL && createHash('sha256').update(fs.readFileSync(path.join(DIR, 'vae.json'))).digest('hex') === vec.model.vae_json_sha256;
  describe.skipIf(!sameModel)('against Python (face_landmark_input.v1.json, same export)', () => {
    const tol = vec?.tolerance ?? {};
    const worst = (got: ArrayLike<number>, want: number[]) => want.reduce((m, x, i) => Math.max(m, Math.abs(got[i] - x)), 0);
    it.each(((vec?.cases ?? []) as Record<string, unknown>[]).map((c) => [String(c.name), c] as const))('%s: landmarks → code → vertices match', async (_n, c) => {
      const input = c.input as { landmarks_normalized: number[]; image_width_px: number; image_height_px: number };
      const want = c.expected as { z_exp: number[]; z_id: number[]; vertices: number[] };
      const z = await model.expressionFromLandmarks(landmarkInputFromImage(input.landmarks_normalized, input.image_width_px / input.image_height_px, false));
      expect(worst(z, want.z_exp), HINT).toBeLessThanOrEqual(tol.z.abs);
      const v = await model.decode(Float32Array.from(want.z_id), z);
      expect(worst(v, want.vertices), HINT).toBeLessThanOrEqual(tol.vertices_cm.abs);
    });
    it.each(((vec?.blendweight_cases ?? []) as Record<string, unknown>[]).map((c) => [String(c.name), c] as const))('blendweights %s: VAE and linear baseline match', async (_n, c) => {
      const w = Float32Array.from((c.input as { blendweights: number[] }).blendweights);
      const want = c.expected as { z_exp: number[]; z_id: number[]; vertices: number[]; linear_vertices: number[] };
      const z = await model.encodeExpression(w);
      expect(worst(z, want.z_exp), HINT).toBeLessThanOrEqual(tol.z.abs);
      expect(worst(await model.decode(Float32Array.from(want.z_id), z), want.vertices), HINT).toBeLessThanOrEqual(tol.vertices_cm.abs);
      expect(worst(linearDecode(model.linear!, doc.reference, w), want.linear_vertices), HINT).toBeLessThanOrEqual(tol.vertices_cm.abs);
    });
  });
});
