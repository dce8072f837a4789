/** The TypeScript PnP port agrees with the Python reference (and, within its stated margin, OpenCV) on tests/vectors/pnp.v1.json. */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { MIN_POINTS, MIN_POINTS_NON_PLANAR, PnpSolver, headAnglesDeg, rodriguesToRotation, rotationFromHeadAngles, rotationToRodrigues, solveEpnp, solvePnp } from './pnp';

interface Pose {
  rvec: number[];
  tvec: number[];
}
interface Case {
  name: string;
  noisePx: number;
  camera: number[];
  objectPoints: number[][];
  imagePoints: number[][];
  truth: Pose & { headAnglesDeg: number[] };
  opencv: { iterative: Pose; epnp: Pose };
  expect: Pose & { rotation: number[]; reprojectionRmsPx: number; iterations: number; planar: boolean; headAnglesDeg: number[]; epnp: Pose & { reprojectionRmsPx: number } };
}
interface Bound {
  rotationDeg: number;
  translationCm: number;
}
const VECTORS = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/pnp.v1.json'), 'utf8')) as {
  format: string;
  version: number;
  tolerance: { port: Bound & { rmsPx: number; headAnglesDeg: number }; truth: Bound; opencvIterative: Bound; opencvEpnpPerPx: Bound };
  cases: Case[];
};
const TOL = VECTORS.tolerance;

/** Angle in degrees of Aᵀ B (rotations compare this way: a Rodrigues vector near 180° can flip). */
function rotationDifferenceDeg(a: ArrayLike<number>, b: ArrayLike<number>): number {
  const m = new Float64Array(9);
  for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) m[r * 3 + c] = a[r] * b[c] + a[3 + r] * b[3 + c] + a[6 + r] * b[6 + c];
  const w = rotationToRodrigues(m);
  return (Math.hypot(w[0], w[1], w[2]) * 180) / Math.PI;
}
const distance = (a: ArrayLike<number>, b: ArrayLike<number>) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
function expectPose(actual: { rotation: ArrayLike<number>; tvec: ArrayLike<number> }, pose: Pose, bound: Bound, what: string) {
  expect(rotationDifferenceDeg(actual.rotation, rodriguesToRotation(pose.rvec)), `${what}: rotation (deg)`).toBeLessThanOrEqual(bound.rotationDeg);
  expect(distance(actual.tvec, pose.tvec), `${what}: translation (cm)`).toBeLessThanOrEqual(bound.translationCm);
}
const inputs = (c: Case) => [c.objectPoints.flat(), c.imagePoints.flat(), c.camera] as const;

describe('pnp vectors (tests/vectors/pnp.v1.json)', () => {
  it('is the version this port reads', () => {
    expect(VECTORS.format).toBe('mimic.pnp-vectors');
    expect(VECTORS.version).toBe(1);
    expect(VECTORS.cases.length).toBeGreaterThanOrEqual(20);
    expect(VECTORS.cases.some((c) => c.expect.planar)).toBe(true);
  });

  for (const c of VECTORS.cases) {
    it(c.name, () => {
      const result = solvePnp(...inputs(c));
      expectPose(result, c.expect, TOL.port, 'vs the reference');
      expect(Math.abs(result.reprojectionRmsPx - c.expect.reprojectionRmsPx)).toBeLessThanOrEqual(TOL.port.rmsPx);
      expect(result.planar).toBe(c.expect.planar);
      const angles = headAnglesDeg(result.rotation);
      for (let i = 0; i < 3; i++) expect(Math.abs(angles[i] - c.expect.headAnglesDeg[i]), `head angle ${i}`).toBeLessThanOrEqual(TOL.port.headAnglesDeg);
      expectPose(result, c.opencv.iterative, TOL.opencvIterative, 'vs cv2 SOLVEPNP_ITERATIVE');

      const epnp = solveEpnp(...inputs(c));
      expect(epnp.iterations).toBe(0);
      expectPose(epnp, c.expect.epnp, TOL.port, 'EPnP vs the reference');
      expect(Math.abs(epnp.reprojectionRmsPx - c.expect.epnp.reprojectionRmsPx)).toBeLessThanOrEqual(TOL.port.rmsPx);
      if (c.noisePx === 0) {
        expectPose(result, c.truth, TOL.truth, 'vs the truth');
        expectPose(epnp, c.truth, TOL.truth, 'EPnP vs the truth');
      } else if (!c.expect.planar) {
        const bound = { rotationDeg: TOL.opencvEpnpPerPx.rotationDeg * c.noisePx, translationCm: TOL.opencvEpnpPerPx.translationCm * c.noisePx };
        expectPose(epnp, c.opencv.epnp, bound, 'EPnP vs cv2 SOLVEPNP_EPNP');
      }
    });
  }

  it('head angles round-trip through the rotation they describe', () => {
    for (const c of VECTORS.cases) {
      const truth = rodriguesToRotation(c.truth.rvec);
      const angles = headAnglesDeg(truth);
      for (let i = 0; i < 3; i++) expect(Math.abs(angles[i] - c.truth.headAnglesDeg[i])).toBeLessThanOrEqual(1e-6);
      expect(rotationDifferenceDeg(rotationFromHeadAngles(angles[0], angles[1], angles[2]), truth)).toBeLessThanOrEqual(1e-9);
    }
  });
});

describe('rotations', () => {
  it('log inverts exp at small angles, near 90° and at 180°', () => {
    for (const r of [[1e-9, -2e-9, 3e-9], [0.1, -0.2, 0.3], [Math.PI / 2, 0, 0], [0, 0, Math.PI], [Math.PI - 1e-7, 0, 0], [1.5, -1.9, 1.2]]) {
      const back = rotationToRodrigues(rodriguesToRotation(r));
      const theta = Math.hypot(r[0], r[1], r[2]);
      const same = distance(back, r) <= 1e-9 * Math.max(1, theta);
      const flipped = Math.abs(theta - Math.PI) < 1e-6 && distance(back, [-r[0], -r[1], -r[2]]) <= 1e-6; // ±axis at π
      expect(same || flipped, `${r} -> ${Array.from(back)}`).toBe(true);
    }
  });

  it('a frontal, upright face is a half turn about x in OpenCV’s frame', () => {
    expect(Array.from(rotationFromHeadAngles(0, 0, 0)).map((v) => v + 0)).toEqual([1, 0, 0, 0, -1, 0, 0, 0, -1]);
    const [yaw, pitch, roll] = headAnglesDeg(rotationFromHeadAngles(30, -20, 10));
    expect([yaw, pitch, roll].map((v) => Math.round(v * 1e9) / 1e9)).toEqual([30, -20, 10]);
  });
});

describe('the solver', () => {
  const c = VECTORS.cases.find((k) => k.noisePx === 0 && !k.expect.planar)!;
  const [obj, img, cam] = inputs(c);

  it('one solver reused across point counts gives the answers a fresh one does', () => {
    const solver = new PnpSolver();
    const six = VECTORS.cases.find((k) => k.objectPoints.length === 6)!;
    const first = solver.solve(...inputs(six));
    const big = solver.solve(obj, img, cam);
    const again = solver.solve(...inputs(six));
    expect(Array.from(again.rvec)).toEqual(Array.from(first.rvec));
    expect(Array.from(big.tvec)).toEqual(Array.from(new PnpSolver().solve(obj, img, cam).tvec));
  });

  it('writes into a result it is given', () => {
    const out = solvePnp(obj, img, cam);
    const same = solvePnp(obj, img, cam, out);
    expect(same).toBe(out);
  });

  it('refuses what it cannot solve, saying why', () => {
    const bad = (o: ArrayLike<number>, i: ArrayLike<number>, k: ArrayLike<number>, message: RegExp) => expect(() => solvePnp(o, i, k)).toThrow(message);
    bad(obj.slice(0, 3 * (MIN_POINTS - 1)), img.slice(0, 2 * (MIN_POINTS - 1)), cam, /at least 4 points, got 3/);
    bad(obj.slice(0, 3 * (MIN_POINTS_NON_PLANAR - 1)), img.slice(0, 2 * (MIN_POINTS_NON_PLANAR - 1)), cam, /a non-planar point set needs at least 6 points, got 5/);
    bad(obj.slice(1), img, cam, /objectPoints must hold x, y, z per point/);
    bad(obj, img.slice(1), cam, /imagePoints must hold u, v per point/);
    bad(obj.slice(3), img, cam, /33 object points but 34 image points/);
    bad(obj.map((v, i) => (i === 5 ? NaN : v)), img, cam, /objectPoints contain NaN/);
    bad(obj, img.map((v, i) => (i === 7 ? Infinity : v)), cam, /imagePoints contain NaN or infinite/);
    bad(obj, img, cam.slice(0, 8), /camera must be a row-major 3x3/);
    bad(obj, img, [...cam.slice(0, 8), 2], /camera must be \[\[fx, s, cx\]/);
    bad(obj, img, [-500, 0, 320, 0, 500, 240, 0, 0, 1], /focal lengths must be positive/);
    const line = Array.from({ length: 8 }, (_, i) => [i, 2 * i, 3 * i]).flat();
    bad(line, Array.from({ length: 8 }, (_, i) => [i, i * i]).flat(), cam, /object points are collinear/);
    bad(Array(24).fill(1), Array.from({ length: 8 }, (_, i) => [i, i * i]).flat(), cam, /object points all coincide/);
    bad(obj, obj.flatMap((_, i) => (i % 3 === 0 ? [i, 2 * i + 1] : [])), cam, /image points are collinear/);
  });
});
