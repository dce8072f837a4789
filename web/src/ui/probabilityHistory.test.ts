import { describe, expect, it } from 'vitest';
import { labelColour, ProbabilityHistory } from './probabilityHistory';

describe('ProbabilityHistory', () => {
  it('keeps only the last window of frames', () => {
    const h = new ProbabilityHistory(1000);
    for (let t = 0; t <= 3000; t += 100) h.push(t, ['neutral', 'smile'], [0.5, 0.5], 'neutral');
    expect(h.all[0].tMs).toBe(2000);
    expect(h.all[h.all.length - 1].tMs).toBe(3000);
  });
  it('starts afresh when the labels change (another model) or time goes back (another source)', () => {
    const h = new ProbabilityHistory();
    h.push(0, ['neutral', 'smile'], [1, 0], 'neutral');
    h.push(10, ['neutral', 'wink'], [1, 0], 'neutral');
    expect(h.all).toHaveLength(1);
    expect(h.labels).toEqual(['neutral', 'wink']);
    h.push(5, ['neutral', 'wink'], [1, 0], 'neutral');
    expect(h.all).toHaveLength(1);
  });
  it('groups the decided labels into segments', () => {
    const h = new ProbabilityHistory();
    ['neutral', 'neutral', 'smile', 'smile', 'neutral'].forEach((l, i) => h.push(i * 10, ['neutral', 'smile'], [0, 1], l));
    expect(h.segments()).toEqual([
      { label: 'neutral', startMs: 0, endMs: 10 },
      { label: 'smile', startMs: 20, endMs: 30 },
      { label: 'neutral', startMs: 40, endMs: 40 },
    ]);
  });
  it('copies the posterior (the worker reuses nothing, but callers may)', () => {
    const h = new ProbabilityHistory();
    const p = new Float64Array([0.2, 0.8]);
    h.push(0, ['neutral', 'smile'], p, 'smile');
    p[0] = 9;
    expect(h.all[0].posterior[0]).toBe(0.2);
  });
});

it('labelColour gives neutral grey and distinct colours to the first expressions', () => {
  expect(labelColour(0)).toBe('#8a8f98');
  const cs = new Set(Array.from({ length: 12 }, (_, i) => labelColour(i + 1)));
  expect(cs.size).toBe(12);
});
