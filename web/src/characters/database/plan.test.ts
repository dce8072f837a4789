import { describe, expect, it } from 'vitest';
import { CANONICAL_EXPRESSIONS } from '../types';
import { STYLISED_RIGS } from '../mesh/stylised/rigs';
import { JITTER, KEY_INTENSITIES, RANDOM_CONTROLS, planDatabase, planProblems } from './plan';

describe('planDatabase', () => {
  for (const rig of STYLISED_RIGS) {
    describe(rig.id, () => {
      const plan = planDatabase(rig, { count: 400, seed: 7 });

      it('is the same from the same seed, and another seed gives another plan', () => {
        expect(planDatabase(rig, { count: 400, seed: 7 })).toEqual(plan);
        const other = planDatabase(rig, { count: 400, seed: 8 });
        expect(other.map((e) => e.controls)).not.toEqual(plan.map((e) => e.controls));
        // A longer plan from the same seed starts with the same entries.
        expect(planDatabase(rig, { count: 401, seed: 7 }).slice(0, 200)).toEqual(plan.slice(0, 200));
      });

      it('holds half key poses, every expression at every intensity in equal numbers, and half unlabelled combinations', () => {
        const keys = plan.filter((e) => e.kind === 'key');
        expect(keys).toHaveLength(200);
        expect(plan.slice(0, 200).every((e) => e.kind === 'key')).toBe(true);
        for (const x of CANONICAL_EXPRESSIONS) {
          const n = keys.filter((e) => e.expression === x).length;
          expect(n, x).toBeGreaterThanOrEqual(28);
          expect(n, x).toBeLessThanOrEqual(29);
        }
        for (const k of KEY_INTENSITIES) expect(keys.some((e) => e.expression === 'joy' && e.intensity === k)).toBe(true);
        expect(plan.filter((e) => e.kind === 'random').every((e) => e.expression === null && e.intensity === null)).toBe(true);
        // Any prefix of seven holds every expression once.
        expect(new Set(plan.slice(0, 7).map((e) => e.expression)).size).toBe(7);
      });

      it('poses a key entry as its key pose times its intensity, within the variation', () => {
        for (const e of plan.filter((x) => x.kind === 'key' && x.expression !== 'neutral')) {
          const pose = rig.keyPoses[e.expression!] as Record<string, number>;
          rig.controlNames.forEach((name, c) => {
            const want = (pose[name] ?? 0) * e.intensity!;
            expect(Math.abs(e.controls[c] - want), `${e.expression} ${name}`).toBeLessThanOrEqual(want * JITTER.keyVariation + 1e-4);
          });
        }
        // Neutral entries only twitch.
        for (const e of plan.filter((x) => x.expression === 'neutral')) {
          expect(e.intensity).toBe(0);
          expect(Math.max(...e.controls)).toBeLessThanOrEqual(0.08);
        }
      });

      it('combines few controls in a random entry, and mirrors sided ones often', () => {
        const random = plan.filter((e) => e.kind === 'random');
        let mirrored = 0;
        for (const e of random) {
          const on = e.controls.filter((v) => v > 0).length;
          expect(on).toBeGreaterThanOrEqual(1);
          expect(on).toBeLessThanOrEqual(2 * RANDOM_CONTROLS.max);
          rig.controlNames.forEach((name, c) => {
            const m = /^(.*)L$/.exec(name);
            const other = m ? rig.controlNames.indexOf(`${m[1]}R`) : -1;
            if (other >= 0 && e.controls[c] > 0 && e.controls[other] > 0) mirrored++;
          });
        }
        expect(mirrored).toBeGreaterThan(random.length * 0.2);
        // Every control is used somewhere.
        rig.controlNames.forEach((name, c) => expect(random.some((e) => e.controls[c] > 0), name).toBe(true));
      });

      it('keeps every value in range: controls in [0, 1], jitter within its bounds', () => {
        for (const e of plan) {
          expect(e.controls).toHaveLength(rig.controlNames.length);
          for (const v of e.controls) expect(v >= 0 && v <= 1).toBe(true);
          for (const a of [e.head.pitchRad, e.head.yawRad, e.head.rollRad]) expect(Math.abs(a)).toBeLessThanOrEqual(JITTER.headRad);
          expect(Math.abs(e.gaze.x)).toBeLessThanOrEqual(JITTER.gaze);
          expect(Math.abs(e.camera.panX)).toBeLessThanOrEqual(JITTER.pan);
          expect(Math.abs(e.camera.zoom - 1)).toBeLessThanOrEqual(JITTER.zoom + 1e-9);
        }
        expect(plan.map((e) => e.index)).toEqual(plan.map((_, i) => i));
      });
    });
  }

  it('gives each character its own stream', () => {
    const [a, b] = STYLISED_RIGS;
    expect(planDatabase(a, { count: 20, seed: 1 }).map((e) => e.head)).not.toEqual(planDatabase(b, { count: 20, seed: 1 }).map((e) => e.head));
  });

  it('refuses bad options with a message that says what is wrong', () => {
    expect(planProblems({ count: 3, seed: 1 })[0]).toMatch(/count must be a whole number of at least 7/);
    expect(planProblems({ count: 100, seed: -1 })[0]).toMatch(/seed must be a whole number/);
    expect(planProblems({ count: 100, seed: 1, keyShare: 0 })[0]).toMatch(/keyShare/);
    expect(() => planDatabase(STYLISED_RIGS[0], { count: 2.5, seed: 1 })).toThrow(/expression database of pip: count/);
  });
});
