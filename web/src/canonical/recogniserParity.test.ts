/**
 * Value-by-value parity of the canonical recogniser with its Python reference (recognition/canonical):
 * tests/vectors/canonical_recogniser.v1.json, written by `python -m recognition.canonical.vectors`
 * (see that module for the layout): the label names, the HMM smoothing of the network's
 * probabilities, and the blend of "Teach Mimic your face". Tolerance is read from the file.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { expectClose as expectCloseTo } from '../testing/vectors';
import { blendWithCanonical } from '../classify/decision';
import { CANONICAL_LABELS, canonicalName } from '../classify/canonicalLabels';
import { initialCanonicalSmoother, smoothCanonical } from './smoothing';

const REPO_ROOT = path.resolve(import.meta.dirname, '..', '..', '..');
const VECTORS = path.join(REPO_ROOT, 'tests', 'vectors', 'canonical_recogniser.v1.json');
const REGENERATE = 'regenerate with `.venv/bin/python -m recognition.canonical.vectors` (Python is the reference)';

interface Vectors {
  format: string;
  version: number;
  tolerance: { abs: number; rel: number };
  labels: string[];
  names: { label: string; canonical: string | null }[];
  smoothing: { name: string; frames: number[][]; steps: { posterior: number[]; label: string }[] }[];
  blend: {
    name: string;
    customLabels: string[];
    customPosterior: number[];
    canonicalPosterior: number[];
    weight: number;
    threshold: number;
    posterior: number[];
    label: string;
  }[];
}

const doc = JSON.parse(readFileSync(VECTORS, 'utf8')) as Vectors;

const expectClose = (actual: ArrayLike<number>, expected: number[], where: string) => expectCloseTo(actual, expected, doc.tolerance, where, REGENERATE);

describe('canonical recogniser parity with tests/vectors/canonical_recogniser.v1.json', () => {
  it('is a version-1 file in the app label order', () => {
    expect(doc.format).toBe('mimic.canonical-recogniser-vectors');
    expect(doc.version, REGENERATE).toBe(1);
    expect(doc.labels).toEqual([...CANONICAL_LABELS]);
    expect(doc.smoothing.length).toBeGreaterThanOrEqual(3);
    expect(doc.blend.length).toBeGreaterThanOrEqual(5);
  });

  it('names labels as the reference does', () => {
    for (const { label, canonical } of doc.names) expect(canonicalName(label), JSON.stringify(label)).toBe(canonical);
  });

  for (const c of doc.smoothing) {
    it(`smooths "${c.name}" step by step`, () => {
      let s = initialCanonicalSmoother();
      c.frames.forEach((p, i) => {
        const [next, out] = smoothCanonical(s, p);
        s = next;
        expectClose(out.posterior, c.steps[i].posterior, `${c.name} step ${i} posterior`);
        expect(out.label, `${c.name} step ${i} label; ${REGENERATE}`).toBe(c.steps[i].label);
      });
    });
  }

  for (const c of doc.blend) {
    it(`blends "${c.name}"`, () => {
      const out = blendWithCanonical(c.customLabels, c.customPosterior, doc.labels, c.canonicalPosterior, c.weight, c.threshold);
      expectClose(out.posterior, c.posterior, `${c.name} posterior`);
      expect(out.label, `${c.name} label; ${REGENERATE}`).toBe(c.label);
    });
  }

  it('has cases where the weight changes the decision', () => {
    const byName = Object.fromEntries(doc.blend.map((c) => [c.name, c.label]));
    expect(byName['weight-0-is-the-set']).not.toBe(byName['weight-1-is-the-network']);
  });
});
