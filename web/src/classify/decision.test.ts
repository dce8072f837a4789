/**
 * The expression decision against its Python reference (tests/vectors/decision.v1.json, written by
 * `python -m recognition.vectors_decision`: layout in that module), and the behaviours a performer
 * would notice, stated directly.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { expectClose as expectCloseTo } from '../testing/vectors';
import { CANONICAL_LABELS } from './canonicalLabels';
import {
  DEFAULT_DECISION_SETTINGS,
  blendWithCanonical,
  INITIAL_DECISION_STATE,
  decideExpression,
  forgetLastExpression,
  withRestPose,
  withoutRestPose,
  type DecisionInput,
  type DecisionSettings,
  type DecisionState,
} from './decision';

const REPO_ROOT = path.resolve(import.meta.dirname, '..', '..', '..');
const VECTORS = path.join(REPO_ROOT, 'tests', 'vectors', 'decision.v1.json');
const REGENERATE = 'regenerate with `.venv/bin/python -m recognition.vectors_decision` (Python is the reference)';

interface Answer { labels?: string[]; posterior: number[]; label: string }
type Step =
  | { event: 'setRest' | 'clearRest' | 'forget' }
  | {
      event: 'frame';
      face: boolean;
      recognition: Answer | null;
      canonical: Answer | null;
      expect: { label: string; source: string; posterior: number[] | null; held: boolean };
    };
interface Vectors {
  format: string;
  version: number;
  tolerance: { abs: number; rel: number };
  canonicalLabels: string[];
  cases: { name: string; description: string; settings: DecisionSettings; steps: Step[] }[];
}

const doc = JSON.parse(readFileSync(VECTORS, 'utf8')) as Vectors;
const EVENTS = { setRest: withRestPose, clearRest: withoutRestPose, forget: forgetLastExpression } as const;

const expectClose = (actual: ArrayLike<number>, expected: number[], where: string) => expectCloseTo(actual, expected, doc.tolerance, where, REGENERATE);

describe('expression decision parity with tests/vectors/decision.v1.json', () => {
  it('is a version-1 file in the app label order, covering every source', () => {
    expect(doc.format).toBe('mimic.decision-vectors');
    expect(doc.version, REGENERATE).toBe(1);
    expect(doc.canonicalLabels).toEqual([...CANONICAL_LABELS]);
    const sources = new Set(doc.cases.flatMap((c) => c.steps.flatMap((s) => (s.event === 'frame' ? [s.expect.source] : []))));
    expect([...sources].sort()).toEqual(['blend', 'canonical', 'custom', 'none']);
  });

  for (const c of doc.cases) {
    it(`decides "${c.name}" step by step`, () => {
      let s: DecisionState = INITIAL_DECISION_STATE;
      c.steps.forEach((step, i) => {
        if (step.event !== 'frame') {
          s = EVENTS[step.event](s);
          return;
        }
        const input: DecisionInput = {
          face: step.face,
          recognition: step.recognition as DecisionInput['recognition'],
          canonical: step.canonical ? { labels: doc.canonicalLabels, posterior: step.canonical.posterior, label: step.canonical.label } : null,
        };
        const [next, e] = decideExpression(s, input, c.settings);
        s = next;
        const where = `${c.name} step ${i}`;
        expect({ label: e.label, source: e.source, held: e.held }, `${where}; ${REGENERATE}`).toEqual({
          label: step.expect.label,
          source: step.expect.source,
          held: step.expect.held,
        });
        if (step.expect.posterior === null) expect(e.posterior, where).toBeNull();
        else expectClose(e.posterior!, step.expect.posterior, `${where} posterior`);
      });
    });
  }
});

const canonical = (label: string) => {
  const posterior = CANONICAL_LABELS.map((l) => (l === label ? 0.9 : 0.1 / 6));
  return { labels: CANONICAL_LABELS, posterior, label };
};
const custom = (label: string, labels = ['neutral', 'smile', 'jaw_open']) => ({
  labels,
  posterior: labels.map((l) => (l === label ? 0.8 : 0.2 / (labels.length - 1))),
  label,
});

describe('decideExpression', () => {
  it('counts the label the face showed at rest as neutral, until the rest pose is cleared', () => {
    let [s, e] = decideExpression(INITIAL_DECISION_STATE, { face: true, recognition: null, canonical: canonical('joy') }, DEFAULT_DECISION_SETTINGS);
    expect(e.label).toBe('joy');
    s = withRestPose(s);
    [s, e] = decideExpression(s, { face: true, recognition: null, canonical: canonical('joy') }, DEFAULT_DECISION_SETTINGS);
    expect(e).toMatchObject({ label: 'neutral', source: 'canonical' });
    [s, e] = decideExpression(s, { face: true, recognition: null, canonical: canonical('surprise') }, DEFAULT_DECISION_SETTINGS);
    expect(e.label).toBe('surprise');
    s = withoutRestPose(s);
    [, e] = decideExpression(s, { face: true, recognition: null, canonical: canonical('joy') }, DEFAULT_DECISION_SETTINGS);
    expect(e.label).toBe('joy');
  });

  it("lets a custom set's label win over the network's, and the network's weigh in only for a calibration set", () => {
    const input = { face: true, recognition: custom('smile', [...CANONICAL_LABELS].map((l) => (l === 'joy' ? 'smile' : l))), canonical: canonical('surprise') };
    const [, alone] = decideExpression(INITIAL_DECISION_STATE, input, DEFAULT_DECISION_SETTINGS);
    expect(alone).toMatchObject({ label: 'smile', source: 'custom' });
    const [, blended] = decideExpression(INITIAL_DECISION_STATE, input, { ...DEFAULT_DECISION_SETTINGS, blendCanonical: true, canonicalWeight: 0.9 });
    expect(blended).toMatchObject({ label: 'surprise', source: 'blend' });
  });

  it("holds the set's last label on a face it cannot decide, and shows nothing once the face is gone", () => {
    let [s] = decideExpression(INITIAL_DECISION_STATE, { face: true, recognition: custom('jaw_open'), canonical: null }, DEFAULT_DECISION_SETTINGS);
    let e;
    [s, e] = decideExpression(s, { face: true, recognition: null, canonical: canonical('joy') }, DEFAULT_DECISION_SETTINGS);
    expect(e).toMatchObject({ label: 'jaw_open', source: 'custom', held: true });
    [s, e] = decideExpression(s, { face: false, recognition: null, canonical: null }, DEFAULT_DECISION_SETTINGS);
    expect(e).toMatchObject({ label: 'neutral', source: 'none' });
    [, e] = decideExpression(forgetLastExpression(s), { face: true, recognition: null, canonical: canonical('joy') }, DEFAULT_DECISION_SETTINGS);
    expect(e).toMatchObject({ label: 'joy', source: 'canonical' });
  });
});

describe('blendWithCanonical', () => {
  const set = ['neutral', 'anger', 'joy'];
  const canon = (joy: number) => Float64Array.from(CANONICAL_LABELS, (l) => (l === 'joy' ? joy : (1 - joy) / 6));
  it('agreeing experts keep the label; the prior tips an undecided personal model', () => {
    expect(blendWithCanonical(set, [0.1, 0.1, 0.8], CANONICAL_LABELS, canon(0.9)).label).toBe('joy');
    // The personal model hesitates between neutral and joy; the network is sure of joy.
    expect(blendWithCanonical(set, [0.5, 0.02, 0.48], CANONICAL_LABELS, canon(0.98)).label).toBe('joy');
    // ...and a confident personal model is not overruled by a doubtful network.
    expect(blendWithCanonical(set, [0.02, 0.95, 0.03], CANONICAL_LABELS, canon(0.6)).label).toBe('anger');
  });
  it('labels the network does not know keep the personal posterior; output sums to 1', () => {
    const r = blendWithCanonical(['neutral', 'wink'], [0.3, 0.7], CANONICAL_LABELS, canon(0.1));
    expect(r.posterior.reduce((a, b) => a + b, 0)).toBeCloseTo(1);
    expect(r.label).toBe('wink');
  });
});
