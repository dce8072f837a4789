import { describe, expect, it } from 'vitest';
import { coach, confusionOf } from './coaching';

describe('coaching', () => {
  const labels = ['neutral', 'smile', 'smirk'];
  it('reads the cross-validated confusion stored with a model and rejects malformed ones', () => {
    expect(confusionOf({ labels, trainedWith: { cvConfusion: [[9, 1, 0], [0, 10, 0], [1, 6, 3]] } })?.counts[2]).toEqual([1, 6, 3]);
    expect(confusionOf({ labels, trainedWith: { cvConfusion: [[1, 2]] } })).toBeNull();
    expect(confusionOf({ labels, trainedWith: {} })).toBeNull();
    expect(confusionOf({ labels })).toBeNull();
  });
  it('names the weak expression and what it is taken for', () => {
    const advice = coach({ labels, counts: [[9, 1, 0], [0, 10, 0], [1, 6, 3]] });
    expect(advice.map((a) => a.weak)).toEqual([false, false, true]);
    const smirk = advice[2];
    expect(smirk.recall).toBeCloseTo(0.3);
    expect(smirk.confusedWith).toEqual({ label: 'smile', share: 0.6 });
    expect(smirk.message).toMatch(/taken for "smile" 60%/);
  });
  it('an expression without held-out frames is weak', () => {
    expect(coach({ labels: ['neutral', 'x'], counts: [[5, 0], [0, 0]] })[1].weak).toBe(true);
  });
});
