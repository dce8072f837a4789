// The TypeScript port against the Python reference, value by value, on tests/vectors/features.v1.json.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { extractFeatures, FEATURE_BLOCKS, FEATURE_SCHEMA_VERSION, hogFeatures, lbpFeatures, normalizeFace, EQ5_NAMES, MESH_NAMES } from './index';

const VECTORS = path.resolve(import.meta.dirname, '../../../tests/vectors/features.v1.json');
const HINT = 'if the Python reference changed on purpose, regenerate with `.venv/bin/python -m recognition.vectors_features`';

interface Case {
  name: string;
  input: {
    landmarks_normalized?: (number | null)[][] | null;
    image_width_px?: number;
    image_height_px?: number;
    blendshapes?: number[];
    crop_grey_b64?: string;
  };
  expected: Record<string, unknown>;
}
const doc = JSON.parse(readFileSync(VECTORS, 'utf8')) as {
  format: string;
  version: number;
  tolerance: { abs: number; rel: number };
  schema: { version: number; blocks: { name: string; size: number }[]; eq5_names: string[]; mesh_names: string[] };
  cases: Case[];
};
const tol = doc.tolerance;

function flat(v: unknown): number[] {
  return Array.isArray(v) ? v.flatMap(flat) : [v as number];
}

function expectClose(got: ArrayLike<number>, want: unknown, what: string): void {
  const w = flat(want);
  expect(got.length, `${what}: length; ${HINT}`).toBe(w.length);
  for (let i = 0; i < w.length; i++) {
    const err = Math.abs(got[i] - w[i]);
    if (!(err <= tol.abs + tol.rel * Math.abs(w[i]))) {
      expect.fail(`${what}[${i}]: got ${got[i]}, want ${w[i]} (|err| ${err}, tolerance abs ${tol.abs} rel ${tol.rel}); ${HINT}`);
    }
  }
}

const crop = (b64: string) => new Uint8Array(Buffer.from(b64, 'base64'));

describe('shared feature vectors (features.v1.json)', () => {
  it('has the expected header and the same schema as this port', () => {
    expect(doc.format).toBe('mimic.features-vectors');
    expect(doc.version).toBe(1);
    expect(doc.schema.version, HINT).toBe(FEATURE_SCHEMA_VERSION);
    expect(doc.schema.blocks.map((b) => [b.name, b.size])).toEqual(FEATURE_BLOCKS.map((b) => [b.name, b.size]));
    expect(doc.schema.eq5_names).toEqual([...EQ5_NAMES]);
    expect(doc.schema.mesh_names).toEqual([...MESH_NAMES]);
  });

  it.each(doc.cases.map((c) => [c.name, c] as const))('%s', (_name, c) => {
    const inp = c.input;
    const exp = c.expected;
    const cropPx = inp.crop_grey_b64 ? crop(inp.crop_grey_b64) : null;
    if ('landmarks_normalized' in inp) {
      const pts = inp.landmarks_normalized?.map(([x, y, z]) => ({ x: x ?? NaN, y: y ?? NaN, z: z ?? NaN })) ?? null;
      const frame = normalizeFace(pts, inp.image_width_px!, inp.image_height_px!);
      if (!frame.ok) {
        expect(frame.reason, `${c.name}; ${HINT}`).toBe(exp.error);
        return;
      }
      const res = extractFeatures(frame, inp.blendshapes ?? null, cropPx);
      if (!res.ok) {
        expect(res.reason, `${c.name}; ${HINT}`).toBe(exp.error);
        return;
      }
      expect(exp.error, `${c.name}: TS succeeded where Python failed; ${HINT}`).toBeUndefined();
      expectClose(frame.matrixPxToCrop, exp.matrix_px_to_crop, `${c.name}.matrix_px_to_crop`);
      expectClose([frame.rollRad], [exp.roll_rad], `${c.name}.roll_rad`);
      expectClose([frame.interocularPx], [exp.interocular_px], `${c.name}.interocular_px`);
      expectClose(frame.landmarksCropPx, exp.landmarks_crop_px, `${c.name}.landmarks_crop_px`);
      const names = Object.keys(exp).filter((k) => FEATURE_BLOCKS.some((b) => b.name === k));
      expect(Object.keys(res.blocks).sort()).toEqual(names.sort());
      for (const k of names) expectClose(res.blocks[k as keyof typeof res.blocks]!, exp[k], `${c.name}.${k}`);
    } else {
      expectClose(hogFeatures(cropPx!), exp.hog, `${c.name}.hog`);
      expectClose(lbpFeatures(cropPx!), exp.lbp, `${c.name}.lbp`);
    }
  });
});
