// The manifest's canonical networks against their committed sidecars (models/canonical/*.onnx.json):
// checksum, label order and tensor names, so a re-conversion that forgets the manifest fails here.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { CANONICAL_MODELS, MODELS } from './manifest';

const DIR = path.resolve(import.meta.dirname, '../../../models/canonical');
const sidecar = (url: string) =>
  JSON.parse(readFileSync(path.join(DIR, `${path.basename(url)}.json`), 'utf8')) as {
    sha256: string; labels: string[]; input: { name: string; shape: (string | number)[] }; output: { name: string }; outputs?: { name: string }[];
  };

describe('canonical networks in the manifest', () => {
  it.each([MODELS.canonicalExpressions, MODELS.canonicalFer].map((m) => [m.id, m] as const))('%s has the sidecar checksum', (_id, m) => {
    expect(m.sha256, `update web/src/models/manifest.ts after re-running the converter`).toBe(sidecar(m.url).sha256);
  });
  it.each(Object.entries(CANONICAL_MODELS))('%s is fed as its sidecar says', (_id, info) => {
    const side = sidecar(info.url);
    expect(info.labels).toEqual(side.labels);
    expect(info.inputName).toBe(side.input.name);
    expect(side.input.shape.slice(1)).toEqual(info.input === 'nhwc-rgb-255' ? [info.size, info.size, 3] : [info.size, info.size, 1]);
    expect(info.outputName).toBe(side.output.name);
    if (info.featuresName) expect(side.outputs?.map((o) => o.name)).toContain(info.featuresName);
  });
});
