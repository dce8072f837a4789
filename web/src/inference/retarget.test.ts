/**
 * The retarget stage in the pipeline (seed 001): a frame of a retargeted character carries the
 * chosen database pose on its RigFrame, the rest pose recalibrates it, and a take records and
 * replays it.
 */
import { describe, expect, it } from 'vitest';
import { EQ5_NAMES } from '../features/geometry';
import { createRetriever } from '../rig/retarget';
import { parseRetargetPack } from '../rig/retargetPack';
import { buildPack, type PackEntry } from '../testing/retargetPack';
import { recordedFrame, withFace } from '../testing/recordedFace';
import { TakeBuilder } from '../takes/builder';
import { rigFrameAt } from '../takes/playback';
import { parseTake, serializeTake } from '../takes/validate';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { INITIAL_PIPELINE_STATE, processFrame, setRestPose, setRetargetTarget, startNewSource, type CanonicalInput, type PipelineState } from './pipeline';
import type { FrameResult } from './frameResult';

const G = EQ5_NAMES.length;
const at = (k: number, v: number) => Array.from({ length: G }, (_, j) => (j === k ? v : 0));
const entries: PackEntry[] = [
  { expression: [1, 0, 0], geometry: at(0, 0.6), controls: [0.8, 0, 0, 0.2], label: 'surprise' },
  { expression: [0, 1, 0], geometry: at(0, 0), controls: [0, 0, 0, 0], label: 'neutral' },
  { expression: [0, 0, 1], geometry: at(6, 0.6), controls: [0, 1, 0, 0], label: 'joy', labelSource: 'network' },
];
const { meta, binary } = buildPack('pip', entries, { alpha: 0, beta: 1 });
const retriever = createRetriever(parseRetargetPack(meta, binary));

function run(state: PipelineState, from: number, count: number): [PipelineState, FrameResult[]] {
  const out: FrameResult[] = [];
  let s = state;
  for (let i = from; i < from + count; i++) {
    let r: FrameResult;
    [s, r] = processFrame(s, recordedFrame(i), { landmarker: withFace });
    out.push(r);
  }
  return [s, out];
}

describe('the pipeline’s retarget stage', () => {
  it('puts the retrieved pose on the rig once the performer’s neutral is known, timed as its own stage', () => {
    const start = setRetargetTarget(INITIAL_PIPELINE_STATE, { characterId: 'pip', mode: 'blend', retriever });
    const [, results] = run(start, 0, 12);
    expect(results.slice(0, 9).every((r) => r.rig?.retarget === undefined)).toBe(true);
    const last = results[11];
    // The same face every frame: its geometry relative to its own neutral is zero, the neutral entry.
    expect(last.rig?.retarget).toMatchObject({ characterId: 'pip', mode: 'blend', entry: 2, label: 'neutral', labelSource: 'construction', expressionUsed: false });
    expect(last.timings.retargetMs).toBeGreaterThanOrEqual(0);
  });

  it('adds nothing in geometric mode or without a target, and keeps measuring the neutral in geometric mode', () => {
    const [, none] = run(INITIAL_PIPELINE_STATE, 0, 12);
    expect(none.some((r) => r.rig?.retarget !== undefined || r.timings.retargetMs !== undefined)).toBe(false);
    const [s] = run(setRetargetTarget(INITIAL_PIPELINE_STATE, { characterId: 'pip', mode: 'geometric', retriever }), 0, 12);
    expect(s.retarget.neutral).not.toBeNull();
    // Switching to perceptual is immediate: the first frame already has a pose.
    const [, after] = run(setRetargetTarget(s, { characterId: 'pip', mode: 'perceptual', retriever }), 12, 1);
    expect(after[0].rig?.retarget?.mode).toBe('perceptual');
  });

  it('"Set rest pose" calibrates the retargeting neutral too; a new source keeps it', () => {
    const [s] = run(setRetargetTarget(INITIAL_PIPELINE_STATE, { characterId: 'pip', mode: 'perceptual', retriever }), 0, 12);
    const rested = setRestPose(s, 4 / 3);
    expect(rested.retarget.calibrated).toBe(true);
    const fresh = startNewSource(rested);
    expect(fresh.retarget.neutral).toEqual(rested.retarget.neutral);
    expect(fresh.retarget.controls).toBeNull();
  });

  it('is recorded in a take, survives its file, and replays on the character it was chosen for', () => {
    const [, results] = run(setRetargetTarget(INITIAL_PIPELINE_STATE, { characterId: 'pip', mode: 'perceptual', retriever }), 0, 14);
    const builder = new TakeBuilder({ name: 'retarget', source: { kind: 'file', label: 'face.png' }, character: { kind: 'mesh', id: 'pip' }, recognizer: null, createdAt: '2026-12-18T00:00:00Z' });
    for (const r of results) builder.push(r);
    const take = parseTake(serializeTake(builder.toTake()));
    expect(take.frames[3].rig?.retarget).toBeUndefined();
    const replayed = rigFrameAt(take, 13);
    expect(replayed.retarget).toEqual({ ...results[13].rig!.retarget!, controls: results[13].rig!.retarget!.controls.map((v) => Math.round(v * 1e5) / 1e5) });
    expect(() => parseTake(serializeTake(take).replace('"labelSource":"construction"', '"labelSource":"guess"'))).toThrow(/labelSource must be one of construction, network, user/);
  });

  it('a decision pack retrieves by the expression the frame decided (the canonical network’s), and falls back to geometry without one', () => {
    // Two entries with the same geometry as the performer's neutral: only the expression tells them apart.
    const one = (k: number) => Array.from({ length: 7 }, (_, j) => (j === k ? 1 : 0));
    const JOY = CANONICAL_LABELS.indexOf('joy');
    const decisionEntries: PackEntry[] = [
      { expression: one(0), geometry: at(0, 0), controls: [0, 0, 0, 0], label: 'neutral' },
      { expression: one(JOY), geometry: at(0, 0), controls: [0, 1, 0, 0], label: 'joy' },
    ];
    const built = buildPack('pip', decisionEntries, { alpha: 0.5, beta: 0.5 });
    const decision = createRetriever(parseRetargetPack(built.meta, built.binary));
    expect(decision.pack.meta.expressionFeature).toBe('decision');
    const joy = Float64Array.from(one(JOY), (v) => (v ? 0.9 : 0.1 / 6));
    const canonical: CanonicalInput = {
      result: { labels: [...CANONICAL_LABELS], probabilities: Float32Array.from(joy), posterior: joy, label: 'joy' },
      cnn: null,
      expression: Float32Array.from({ length: 64 }, () => 1),
    };
    let s = setRetargetTarget(INITIAL_PIPELINE_STATE, { characterId: 'pip', mode: 'perceptual', retriever: decision });
    let r!: FrameResult;
    for (let i = 0; i < 12; i++) [s, r] = processFrame(s, recordedFrame(i), { landmarker: withFace }, canonical);
    expect(r.expression.label).toBe('joy');
    expect(r.rig?.retarget).toMatchObject({ label: 'joy', expressionUsed: true });
    // No canonical answer: nothing decided an expression, geometry alone picks (the first of equals).
    let t = setRetargetTarget(INITIAL_PIPELINE_STATE, { characterId: 'pip', mode: 'perceptual', retriever: decision });
    for (let i = 0; i < 12; i++) [t, r] = processFrame(t, recordedFrame(i), { landmarker: withFace });
    expect(r.rig?.retarget).toMatchObject({ label: 'neutral', expressionUsed: false });
  });
});
