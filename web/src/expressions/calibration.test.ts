import { describe, expect, it } from 'vitest';
import { CANONICAL_LABELS } from '../canonical/labels';
import { blendWithCanonical, CALIBRATION_MS, CALIBRATION_STEPS } from './calibration';

describe('calibration', () => {
  it('prompts all seven canonical expressions, neutral last, within 20 s', () => {
    expect(CALIBRATION_STEPS.map((s) => s.label).sort()).toEqual([...CANONICAL_LABELS].sort());
    expect(CALIBRATION_STEPS.at(-1)!.label).toBe('neutral');
    expect(CALIBRATION_MS).toBeLessThanOrEqual(20_000);
  });

  const custom = ['neutral', 'anger', 'joy'];
  const canon = (joy: number) => Float64Array.from(CANONICAL_LABELS, (l) => (l === 'joy' ? joy : (1 - joy) / 6));
  it('agreeing experts keep the label; the prior tips an undecided personal model', () => {
    expect(blendWithCanonical(custom, [0.1, 0.1, 0.8], CANONICAL_LABELS, canon(0.9)).label).toBe('joy');
    // The personal model hesitates between neutral and joy; the network is sure of joy.
    expect(blendWithCanonical(custom, [0.5, 0.02, 0.48], CANONICAL_LABELS, canon(0.98)).label).toBe('joy');
    // ...and a confident personal model is not overruled by a doubtful network.
    expect(blendWithCanonical(custom, [0.02, 0.95, 0.03], CANONICAL_LABELS, canon(0.6)).label).toBe('anger');
  });
  it('labels the network does not know keep the personal posterior; output sums to 1', () => {
    const r = blendWithCanonical(['neutral', 'wink'], [0.3, 0.7], CANONICAL_LABELS, canon(0.1));
    expect(r.posterior.reduce((a, b) => a + b, 0)).toBeCloseTo(1);
    expect(r.label).toBe('wink');
  });
});
