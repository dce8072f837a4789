/**
 * Take files: the shared vectors (tests/vectors/take_v1.json, written by the Python reference) —
 * the canonical text is reproduced byte for byte and every invalid variant is refused with the
 * reference's message — plus round trips a user relies on (export → import → export).
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import type { Take } from './format';
import { MAX_FRAMES, MAX_LABELS, MAX_NAME_CHARS, TakeFormatError, jsonProblem, parseTake, serializeTake, validateTake } from './validate';

interface Variant {
  name: string;
  error: string;
  text?: string;
  truncate?: number;
  replace?: [string, string];
  set?: [(string | number)[], unknown];
  delete?: (string | number)[];
}
const VECTORS = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/take_v1.json'), 'utf8')) as {
  format: string;
  version: number;
  generator: string;
  limits: { maxFrames: number; maxNameChars: number; maxLabels: number };
  take: Take;
  serialized: string;
  invalid: Variant[];
};

/** The same edits as server/take_format/vectors.py apply_variant. */
function applyVariant(text: string, v: Variant): string {
  if (v.text !== undefined) return v.text;
  if (v.truncate !== undefined) return text.slice(0, v.truncate);
  if (v.replace) {
    expect(text).toContain(v.replace[0]);
    return text.replace(v.replace[0], v.replace[1]);
  }
  const doc = JSON.parse(text) as Record<string | number, unknown>;
  const [p, value] = v.set ?? [v.delete!, undefined];
  let node = doc;
  for (const key of p.slice(0, -1)) node = node[key] as Record<string | number, unknown>;
  if (v.set) node[p[p.length - 1]] = value;
  else delete node[p[p.length - 1]];
  return JSON.stringify(doc);
}

function errorOf(fn: () => unknown): string {
  try {
    fn();
  } catch (err) {
    expect(err).toBeInstanceOf(TakeFormatError);
    return (err as Error).message;
  }
  throw new Error('expected a TakeFormatError, nothing was thrown');
}

describe('take vectors (tests/vectors/take_v1.json)', () => {
  it('has the expected header and the same limits as this module', () => {
    expect(VECTORS.format).toBe('mimic.take-vectors');
    expect(VECTORS.version).toBe(1);
    expect(VECTORS.limits).toEqual({ maxFrames: MAX_FRAMES, maxNameChars: MAX_NAME_CHARS, maxLabels: MAX_LABELS });
  });

  it('reads the valid take and writes exactly the reference text', () => {
    const take = parseTake(VECTORS.serialized);
    expect(take).toEqual(VECTORS.take);
    expect(serializeTake(take)).toBe(VECTORS.serialized);
    // The object form (keys in whatever order) serialises the same.
    expect(serializeTake(validateTake(VECTORS.take))).toBe(VECTORS.serialized);
  });

  for (const v of VECTORS.invalid) {
    it(`refuses: ${v.name}`, () => {
      const message = errorOf(() => parseTake(applyVariant(VECTORS.serialized, v)));
      expect(message).toContain(v.error);
    });
  }
});

describe('parseTake / serializeTake', () => {
  it('import → export is byte-identical, and key order or extra keys in the file do not matter', () => {
    const shuffled = JSON.parse(VECTORS.serialized) as Record<string, unknown>;
    const reordered = Object.fromEntries(Object.entries({ ...shuffled, extraField: 'from a newer tool' }).reverse());
    expect(serializeTake(parseTake(JSON.stringify(reordered, null, 2)))).toBe(VECTORS.serialized);
  });

  it('names NaN values handed over in memory (not through JSON) by frame and field', () => {
    const take = structuredClone(VECTORS.take) as unknown as { frames: { landmarks: number[] }[] };
    take.frames[1].landmarks[7] = Number.NaN;
    expect(errorOf(() => validateTake(take))).toBe('frame 1: landmarks[7] is NaN; values must be finite');
    expect(errorOf(() => serializeTake(take as unknown as Take))).toContain('frame 1: landmarks[7] is NaN');
  });

  it('says a cut-off file is cut off, wherever the cut falls', () => {
    for (const n of [1, 10, 100, 1000, 5000, VECTORS.serialized.length - 3]) {
      const cut = VECTORS.serialized.slice(0, n);
      expect(errorOf(() => parseTake(cut))).toBe(`not JSON (the file is cut off at byte ${new TextEncoder().encode(cut).length}?): export the take again`);
    }
  });

  it('finds JSON problems the way the Python scanner does', () => {
    expect(jsonProblem('{"a":[1,2,{"b":"c\\u00e9"}],"d":-1.5e-3}')).toBeNull();
    expect(jsonProblem('[1,2')).toMatchObject({ kind: 'end', pos: 4 });
    expect(jsonProblem('{"tMs":NaN}')).toMatchObject({ kind: 'constant', pos: 7, token: 'NaN' });
    expect(jsonProblem('[1,-Infinity]')).toMatchObject({ kind: 'constant', pos: 3, token: '-Infinity' });
    expect(jsonProblem('{"a":1,}')).toMatchObject({ kind: 'char', pos: 7 });
    expect(jsonProblem('{"a":1}x')).toMatchObject({ kind: 'char', pos: 7 });
  });
});
