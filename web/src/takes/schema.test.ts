/**
 * The take's published JSON Schema (docs/formats/take.v1.schema.json, generated from the pydantic
 * models in server/take_format/schema.py) works for a tool that is not Mimic: a standard validator
 * (Ajv, draft 2020-12) accepts the reference take and refuses every vector variant marked "schema",
 * while the "rule" variants (times, coverage, labels that belong) pass it — they are what
 * validate.ts and server/take_format/validate.py check beyond the schema.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import Ajv2020 from 'ajv/dist/2020';
import { describe, expect, it } from 'vitest';
import { RIG_KEYS, TAKE_FEATURE_BLOCKS } from './validate';

const ROOT = path.resolve(import.meta.dirname, '../../..');
const read = (rel: string) => JSON.parse(readFileSync(path.join(ROOT, rel), 'utf8')) as Record<string, unknown>;
const SCHEMA = read('docs/formats/take.v1.schema.json');
const VECTORS = read('tests/vectors/take_v1.json') as {
  serialized: string;
  invalid: { name: string; by: 'json' | 'schema' | 'rule'; text?: string; set?: [(string | number)[], unknown]; delete?: (string | number)[] }[];
};

const validate = new Ajv2020({ allErrors: false, strict: false }).compile(SCHEMA);

/** The JSON edits of server/take_format/vectors.py apply_variant (text-level variants are "json"). */
function edited(v: (typeof VECTORS.invalid)[number]): unknown {
  if (v.text !== undefined) return JSON.parse(v.text);
  const doc = JSON.parse(VECTORS.serialized) as Record<string | number, unknown>;
  const [p, value] = v.set ?? [v.delete!, undefined];
  let node = doc;
  for (const key of p.slice(0, -1)) node = node[key] as Record<string | number, unknown>;
  if (v.set) node[p[p.length - 1]] = value;
  else delete node[p[p.length - 1]];
  return doc;
}

describe('docs/formats/take.v1.schema.json', () => {
  it('accepts the reference take', () => {
    expect(validate(JSON.parse(VECTORS.serialized)), JSON.stringify(validate.errors)).toBe(true);
  });

  it('splits the invalid variants as the vectors say', () => {
    const kinds = new Set(VECTORS.invalid.map((v) => v.by));
    expect([...kinds].sort()).toEqual(['json', 'rule', 'schema']);
    for (const v of VECTORS.invalid.filter((x) => x.by !== 'json')) {
      expect(validate(edited(v)), `${v.name} (${v.by})`).toBe(v.by === 'rule');
    }
  });

  it("is what the browser's reader reads: the rig channels and feature blocks in the schema's order", () => {
    const defs = SCHEMA.$defs as Record<string, { properties: Record<string, unknown> }>;
    // retarget: optional (absent in geometric mode), read by validate.ts apart from the channels.
    expect(Object.keys(defs.TakeRig.properties)).toEqual([...RIG_KEYS, 'retarget']);
    expect(Object.keys(defs.TakeFeatures.properties)).toEqual([...TAKE_FEATURE_BLOCKS]);
  });
});
