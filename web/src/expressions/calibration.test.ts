import { describe, expect, it } from 'vitest';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { CALIBRATION_MS, CALIBRATION_STEPS } from './calibration';

describe('calibration', () => {
  it('prompts all seven canonical expressions, neutral last, within 20 s', () => {
    expect(CALIBRATION_STEPS.map((s) => s.label).sort()).toEqual([...CANONICAL_LABELS].sort());
    expect(CALIBRATION_STEPS.at(-1)!.label).toBe('neutral');
    expect(CALIBRATION_MS).toBeLessThanOrEqual(20_000);
  });
});
