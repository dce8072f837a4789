/** Perceptual retargeting: the pack reader, the exact fast retrieval, and the per-frame step. */
import { describe, expect, it } from 'vitest';
import { EQ5_NAMES } from '../features/geometry';
import { seededUniform } from '../geometry/seededRandom';
import { buildPack, randomEntries, type PackEntry } from '../testing/retargetPack';
import { DEFAULT_ONE_EURO, oneEuroVectorStep, type OneEuroVectorState } from '../smoothing/oneEuro';
import { INITIAL_RETARGET_STATE, AUTO_NEUTRAL_FRAMES, DEFAULT_TRANSITION_FRAMES, calibrateRetargetNeutral, createRetriever, retargetStep, retrieve, type RetargetInput, type RetargetPose, type RetargetState } from './retarget';
import { RetargetPackError, parseRetargetPack } from './retargetPack';
import { deepexprDistances, scaledGeometry } from './retrieval';

const G = EQ5_NAMES.length;

function packOf(entries: readonly PackEntry[], options: { alpha?: number; beta?: number; geometryScale?: number[] } = {}, character = 'pip') {
  const { meta, binary } = buildPack(character, entries, options);
  return parseRetargetPack(meta, binary);
}

describe('parseRetargetPack', () => {
  it('reads back what was packed, 4-byte aligned after the uint8 arrays', () => {
    const entries = randomEntries(7, 3, 16, 13); // 7 × 13 control bytes: not a multiple of 4
    const p = packOf(entries);
    expect(p.count).toBe(7);
    expect(Array.from(p.index)).toEqual([0, 2, 4, 6, 8, 10, 12]);
    expect(p.controls[13 * 2 + 5]).toBe(Math.round(entries[2].controls[5] * 255));
    expect(p.geometry[G * 6 + 9]).toBeCloseTo(entries[6].geometry[9], 6);
    for (let e = 0; e < 7; e++) expect(p.expression.subarray(e * 16, e * 16 + 16).reduce((s, v) => s + v, 0)).toBeCloseTo(1, 5);
  });

  it('refuses a truncated binary, a pack for other controls, and labels out of range, saying what to do', () => {
    const { meta, binary } = buildPack('pip', randomEntries(5, 1));
    expect(() => parseRetargetPack(meta, binary.slice(0, binary.byteLength - 4))).toThrow(/bytes.*npm run setup/);
    expect(() => parseRetargetPack(meta, binary, ['a', 'b'])).toThrow(/other controls.*training\.characters\.ship/);
    expect(() => parseRetargetPack({ ...meta, version: 9 }, binary)).toThrow(RetargetPackError);
    expect(() => parseRetargetPack({ ...meta, labels: ['joy'] }, binary)).toThrow(/canonical seven/);
    expect(() => parseRetargetPack({ ...meta, expressionFeature: 'fc7' }, binary)).toThrow(/expressionFeature "fc7" is not one of decision, fc6/);
    expect(() => parseRetargetPack({ ...meta, expressionFeature: 'decision' }, binary)).toThrow(/one value per canonical expression \(7\), not 16/);
    const bad = binary.slice(0);
    const labelOffset = bad.byteLength - 8; // label then labelSource, 5 bytes each, padded to 8
    new Uint8Array(bad)[labelOffset] = 42;
    expect(() => parseRetargetPack(meta, bad)).toThrow(/out of range/);
  });
});

describe('retrieve', () => {
  const trusted = (n: number, seed: number) => randomEntries(n, seed).map((e, i) => ({ ...e, labelSource: i % 5 === 0 ? ('user' as const) : ('construction' as const) }));
  const scale = Array.from({ length: G }, (_, k) => 0.05 + 0.1 * k);

  it('finds exactly the entry brute-force φ ranks first (geometry in units of the database spread), for every α', () => {
    const entries = trusted(400, 11);
    const u = seededUniform(5);
    for (const alpha of [0, 0.2, 0.5, 1]) {
      const pack = packOf(entries, { alpha, beta: 1 - alpha || 0, geometryScale: scale });
      const r = createRetriever(pack);
      const dbExpr = Array.from({ length: pack.count }, (_, e) => pack.expression.subarray(e * 16, e * 16 + 16));
      const dbGeo = Array.from({ length: pack.count }, (_, e) => scaledGeometry(pack.geometry.subarray(e * G, e * G + G), scale));
      for (let q = 0; q < 20; q++) {
        const expr = Array.from({ length: 16 }, () => (u() < 0.5 ? u() : 0));
        const sum = expr.reduce((s, v) => s + v + 1e-12, 0);
        const dist = expr.map((v) => (v + 1e-12) / sum);
        const geo = Array.from({ length: G }, () => u() - 0.5);
        const phi = deepexprDistances(dist, scaledGeometry(geo, scale), dbExpr, dbGeo, alpha, 1 - alpha);
        const want = phi.indexOf(Math.min(...phi));
        const got = retrieve(r, expr, geo, alpha, 1 - alpha);
        expect(got.entry, `α ${alpha}, query ${q}`).toBe(want);
        expect(got.phi).toBeCloseTo(phi[want], 5);
      }
    }
  });

  it('with no expression feature, ranks by geometry alone', () => {
    const pack = packOf(trusted(50, 2), { alpha: 0.7, beta: 0.3, geometryScale: scale });
    const geo = pack.geometry.subarray(17 * G, 18 * G);
    expect(retrieve(createRetriever(pack), null, geo, 0.7, 0.3).entry).toBe(17);
  });

  it('never returns an entry only the character network labelled; one the user labelled, it does', () => {
    const entries = trusted(30, 4);
    const target = Array.from(entries[9].geometry);
    const labelled = (source: 'network' | 'user') => entries.map((e, i) => (i === 9 ? { ...e, labelSource: source } : e));
    expect(retrieve(createRetriever(packOf(labelled('network'))), null, target, 0, 1).entry).not.toBe(9);
    expect(retrieve(createRetriever(packOf(labelled('user'))), null, target, 0, 1).entry).toBe(9);
  });
});

/** A face stand-in: retargetStep takes eq. 5 directly when the recogniser measured it. */
const frame = (i: number, eq5: readonly number[], expression: number[] | null = null): RetargetInput => ({
  timestampMs: i * 33,
  landmarks: new Float32Array(3),
  widthPx: 640,
  heightPx: 480,
  eq5,
  expression,
});

describe('retargetStep', () => {
  const neutral = Array.from({ length: G }, () => 10);
  // Entry 0: left brow (eq5 0) raised 50 %; entry 1: right brow (eq5 1) raised; entry 2: rest.
  const raised = (k: number) => Array.from({ length: G }, (_, j) => (j === k ? 0.5 : 0));
  const entries: PackEntry[] = [
    { expression: [1, 0], geometry: raised(0), controls: [1, 0, 0], label: 'surprise' },
    { expression: [0, 1], geometry: raised(1), controls: [0, 1, 0], label: 'anger', labelSource: 'user' },
    { expression: [1, 1], geometry: raised(-1), controls: [0, 0, 0], label: 'neutral' },
  ];
  const retriever = createRetriever(packOf(entries, { alpha: 0, beta: 1 }));
  const settings = { characterId: 'pip', mode: 'perceptual' as const, mirror: false };

  it('waits for a neutral, then shows the entry nearest the performer’s geometry relative to it', () => {
    let s = INITIAL_RETARGET_STATE;
    let pose = null;
    for (let i = 0; i < AUTO_NEUTRAL_FRAMES - 1; i++) {
      [s, pose] = retargetStep(s, frame(i, neutral), retriever, settings);
      expect(pose).toBeNull();
    }
    [s, pose] = retargetStep(s, frame(AUTO_NEUTRAL_FRAMES, neutral), retriever, settings);
    expect(pose?.label).toBe('neutral');
    const leftUp = neutral.map((v, j) => (j === 0 ? 15 : v));
    // A fresh filter (new source) so the controls are the entry's own.
    [, pose] = retargetStep({ ...s, controls: null }, frame(20, leftUp), retriever, settings);
    expect(pose).toMatchObject({ characterId: 'pip', mode: 'perceptual', entry: 0, label: 'surprise', labelSource: 'construction', controls: [1, 0, 0], expressionUsed: false });
    // Mirrored, the performer's own left brow is the character's own right.
    [, pose] = retargetStep({ ...s, controls: null }, frame(20, leftUp), retriever, { ...settings, mirror: true });
    expect(pose).toMatchObject({ entry: 2, label: 'anger', labelSource: 'user', controls: [0, 1, 0] });
  });

  it('gives nothing in geometric mode, for another character, or without a face', () => {
    let s = INITIAL_RETARGET_STATE;
    for (let i = 0; i < AUTO_NEUTRAL_FRAMES; i++) [s] = retargetStep(s, frame(i, neutral), retriever, settings);
    expect(retargetStep(s, frame(11, neutral), retriever, { ...settings, mode: 'geometric' })[1]).toBeNull();
    expect(retargetStep(s, frame(11, neutral), retriever, { ...settings, characterId: 'grumbold' })[1]).toBeNull();
    expect(retargetStep(s, { ...frame(11, neutral), landmarks: null, eq5: null }, retriever, settings)[1]).toBeNull();
    expect(retargetStep(s, frame(11, neutral), null, settings)[1]).toBeNull();
  });

  it('smooths the controls over time, so a change of entry is eased in rather than popped', () => {
    let s = INITIAL_RETARGET_STATE;
    for (let i = 0; i < AUTO_NEUTRAL_FRAMES; i++) [s] = retargetStep(s, frame(i, neutral), retriever, settings);
    const leftUp = neutral.map((v, j) => (j === 0 ? 15 : v));
    const [, pose] = retargetStep(s, frame(AUTO_NEUTRAL_FRAMES, leftUp), retriever, settings);
    expect(pose!.entry).toBe(0);
    expect(pose!.controls[0]).toBeGreaterThan(0);
    expect(pose!.controls[0]).toBeLessThan(1);
  });

  it('"Set rest pose" takes the neutral from the last 400 ms, and needs a measured face', () => {
    expect(() => calibrateRetargetNeutral(INITIAL_RETARGET_STATE)).toThrow(/No face/);
    let s = INITIAL_RETARGET_STATE;
    for (let i = 0; i < 30; i++) [s] = retargetStep(s, frame(i, neutral.map((v) => (i < 17 ? v : v + 2))), retriever, settings);
    const calibrated = calibrateRetargetNeutral(s);
    expect(calibrated.calibrated).toBe(true);
    expect(calibrated.neutral![0]).toBeCloseTo(12, 6); // frames 17-29 (the last 400 ms), not the first ten
  });
});

describe('retargetStep: a change of the retrieved label (seed 002 §4.3 key-frame transition)', () => {
  const neutral = Array.from({ length: G }, () => 10);
  const leftUp = neutral.map((v, j) => (j === 0 ? 15 : v));
  const restPose = [0.2, 0, 0.6];
  const surprisePose = [1, 0.8, 0];
  const entries: PackEntry[] = [
    { expression: [1, 1], geometry: Array.from({ length: G }, () => 0), controls: restPose, label: 'neutral' },
    { expression: [1, 0], geometry: Array.from({ length: G }, (_, j) => (j === 0 ? 0.5 : 0)), controls: surprisePose, label: 'surprise' },
  ];
  const retriever = createRetriever(packOf(entries, { alpha: 0, beta: 1 }));
  const SWAP = 25;
  const FRAMES = 40;

  /** Poses by frame (null before the neutral), and the state after each frame. */
  function play(transitionFrames?: number) {
    const settings = { characterId: 'pip', mode: 'perceptual' as const, mirror: false, ...(transitionFrames === undefined ? {} : { transitionFrames }) };
    let s = INITIAL_RETARGET_STATE;
    const poses: (RetargetPose | null)[] = [];
    const states: RetargetState[] = [];
    for (let i = 0; i < FRAMES; i++) {
      let pose;
      [s, pose] = retargetStep(s, frame(i, i < SWAP ? neutral : leftUp), retriever, settings);
      poses.push(pose);
      states.push(s);
    }
    return { poses, states };
  }

  it('spreads the jump over five frames, each at most a fifth of it, then rests on the new pose', () => {
    const { poses, states } = play();
    expect(DEFAULT_TRANSITION_FRAMES).toBe(5);
    expect(poses[SWAP - 1]).toMatchObject({ label: 'neutral', controls: restPose });
    for (let k = 1; k <= 5; k++) {
      const [prev, cur] = [poses[SWAP + k - 2]!, poses[SWAP + k - 1]!];
      expect(cur.label).toBe('surprise');
      cur.controls.forEach((v, c) => {
        const jump = Math.abs(surprisePose[c] - restPose[c]);
        expect(Math.abs(v - prev.controls[c]), `frame ${k}, control ${c}`).toBeLessThanOrEqual(jump / 5 + 1e-4);
        expect(v, `frame ${k}, control ${c}`).toBeCloseTo(restPose[c] + ((surprisePose[c] - restPose[c]) * k) / 5, 4);
      });
      expect(states[SWAP + k - 1].transition.step).toBe(k < 5 ? k : 0); // 0: handed over to One Euro
    }
    // Reached, and One Euro (seeded with it) stays there: no jump at the hand-over.
    for (let i = SWAP + 4; i < FRAMES; i++) poses[i]!.controls.forEach((v, c) => expect(v, `frame ${i}`).toBeCloseTo(surprisePose[c], 4));
    expect(play(5).poses).toEqual(poses); // absent setting = the default
  });

  it('with transitionFrames 0 is One Euro alone, as before', () => {
    const { poses } = play(0);
    let filter: OneEuroVectorState | null = null;
    for (let i = 0; i < FRAMES; i++) {
      if (!poses[i]) continue;
      filter = oneEuroVectorStep(filter, i < SWAP ? restPose.map((v) => Math.round(v * 255) / 255) : surprisePose, i * 33, DEFAULT_ONE_EURO);
      expect(poses[i]!.controls, `frame ${i}`).toEqual(Array.from(filter.values, (v) => Math.round(Math.min(1, Math.max(0, v)) * 1e4) / 1e4));
    }
    // One Euro alone moves more than a fifth of the jump on the swap frame: the pop the transition spreads.
    expect(poses[SWAP]!.controls[0] - restPose[0]).toBeGreaterThan((surprisePose[0] - restPose[0]) / 5 + 0.05);
  });
});
