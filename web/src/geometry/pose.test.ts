import { describe, expect, it } from 'vitest';
import { composeFaceMatrix, decomposeFaceMatrix } from './pose';

// Seeded generator so the sweep is the same on every run.
function lcg(seed: number) {
  let s = seed >>> 0;
  return () => ((s = (s * 1664525 + 1013904223) >>> 0) / 2 ** 32);
}

describe('decomposeFaceMatrix', () => {
  it('recovers yaw, pitch, roll, translation and scale across a sweep of head poses', () => {
    const rand = lcg(42);
    for (let i = 0; i < 200; i++) {
      const pose = {
        yawRad: (rand() - 0.5) * 1.6,
        pitchRad: (rand() - 0.5) * 1.2,
        rollRad: (rand() - 0.5) * 1.6,
        translationCm: [(rand() - 0.5) * 20, (rand() - 0.5) * 20, -30 - rand() * 40] as [number, number, number],
        scale: 0.8 + rand() * 0.4,
      };
      const got = decomposeFaceMatrix(composeFaceMatrix(pose))!;
      expect(got.yawRad).toBeCloseTo(pose.yawRad, 4);
      expect(got.pitchRad).toBeCloseTo(pose.pitchRad, 4);
      expect(got.rollRad).toBeCloseTo(pose.rollRad, 4);
      expect(got.scale).toBeCloseTo(pose.scale, 4);
      expect(got.translationCm[2]).toBeCloseTo(pose.translationCm[2], 3);
    }
  });

  it('gives identity angles for the identity matrix', () => {
    const got = decomposeFaceMatrix([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -50, 1])!;
    expect(got.yawRad).toBeCloseTo(0, 9);
    expect(got.pitchRad).toBeCloseTo(0, 9);
    expect(got.rollRad).toBeCloseTo(0, 9);
    expect(got.translationCm).toEqual([0, 0, -50]);
  });

  it('reads yaw as "nose towards the image right" (positive rotation about y)', () => {
    const got = decomposeFaceMatrix(composeFaceMatrix({ yawRad: 0.3, pitchRad: 0, rollRad: 0, translationCm: [0, 0, -40] }))!;
    // The model's +z (nose) axis is column 2: its x component must be positive.
    const m = composeFaceMatrix({ yawRad: 0.3, pitchRad: 0, rollRad: 0, translationCm: [0, 0, -40] });
    expect(m[8]).toBeGreaterThan(0);
    expect(got.yawRad).toBeCloseTo(0.3, 5);
  });

  it('survives gimbal lock without NaN', () => {
    const got = decomposeFaceMatrix(composeFaceMatrix({ yawRad: 0.2, pitchRad: Math.PI / 2, rollRad: 0, translationCm: [0, 0, -40] }))!;
    expect(Number.isFinite(got.yawRad)).toBe(true);
    expect(got.pitchRad).toBeCloseTo(Math.PI / 2, 3);
  });

  it('rejects degenerate and short matrices instead of returning NaN', () => {
    expect(decomposeFaceMatrix(new Float32Array(16))).toBeNull();
    expect(decomposeFaceMatrix([1, 2, 3])).toBeNull();
    expect(decomposeFaceMatrix(new Array(16).fill(Number.NaN))).toBeNull();
  });
});
