import { describe, expect, it } from 'vitest';
import { StageStats, percentile } from './stageStats';

describe('percentile', () => {
  it('uses nearest rank and leaves the input alone', () => {
    const v = [5, 1, 4, 2, 3];
    expect(percentile(v, 50)).toBe(3);
    expect(percentile(v, 95)).toBe(5);
    expect(v).toEqual([5, 1, 4, 2, 3]);
    expect(percentile([], 50)).toBeNaN();
  });
});

describe('StageStats', () => {
  it('summarises each stage and keeps only the last window', () => {
    const s = new StageStats(4);
    for (const v of [100, 100, 1, 2, 3, 4]) s.record('landmarks', v);
    s.record('render', Number.NaN);
    const [lm] = s.summary();
    expect(lm).toEqual({ stage: 'landmarks', count: 4, medianMs: 2, p95Ms: 4 });
    expect(s.summary()).toHaveLength(1);
  });

  it('computes frames per second from arrival times', () => {
    const s = new StageStats();
    for (let i = 0; i <= 30; i++) s.frameDone(i * 40);
    expect(s.fps()).toBeCloseTo(25, 6);
  });
});
