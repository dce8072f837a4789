/**
 * Re-decoding a take with a trained model: stored features or landmarks recomputed, the same labels
 * the model gives live, a clear refusal for HoG/LBP models, progress and yields on the way.
 */
import { describe, expect, it } from 'vitest';
import { DEFAULT_DECISION_SETTINGS, INITIAL_DECISION_STATE, decideExpression } from '../classify/decision';
import { loadRecognizer, recognitionStep } from '../inference/recognition';
import { TakeBuilder } from './builder';
import type { Take } from './format';
import { RedecodeError, redecodeTake } from './redecode';
import { fakeFrame, faceBlocks, jawModelDocument } from './testFrames';
import { validateTrack } from './validate';

/** jawOpen per frame: closed, open, closed, with a face lost in the middle. */
const JAW = [0, 0, 0, 0.9, 0.9, 0.9, 0.9, 0, 0, 0];
const NO_FACE = 5;

function recordTake(withFeatures: boolean): Take {
  const b = new TakeBuilder({ name: 't', source: { kind: 'file', label: 'clip.mp4' }, character: { kind: 'cutout', id: 'fox' }, recognizer: null });
  JAW.forEach((jaw, i) => b.push(fakeFrame(i * 40, { face: i !== NO_FACE, jawOpen: jaw, features: withFeatures })));
  return b.toTake();
}

/** What the live worker decides on the same frames with the same model (the reference). */
function liveLabels(): (string | null)[] {
  let r = loadRecognizer(jawModelDocument());
  return JAW.map((jaw, i) => {
    let out;
    [r, out] = recognitionStep(r, i === NO_FACE ? null : faceBlocks(jaw));
    return out ? out.label : null;
  });
}

describe('redecodeTake', () => {
  it('gives the labels the model gives live, from stored features, as a redecoded track covering the take', async () => {
    const take = recordTake(true);
    const res = await redecodeTake(take, jawModelDocument(), { modelId: 12 });
    expect(res.frameLabels).toEqual(liveLabels());
    expect(res.frameLabels.slice(0, 3)).toEqual(['neutral', 'neutral', 'neutral']);
    expect(res.frameLabels[4]).toBe('open');
    expect(res.frameLabels[NO_FACE]).toBeNull();
    expect(res.recomputedFrames).toBe(0);
    expect(res.track.origin).toBe('redecoded');
    expect(res.track.modelId).toBe(12);
    expect(res.track.labels).toEqual(['neutral', 'open']);
    expect(validateTrack(res.track, take.durationMs)).toEqual(res.track);
    expect(res.posteriors[4]![1]).toBeGreaterThan(0.5);
    expect(res.posteriors[NO_FACE]).toBeNull();
    // The take itself is untouched: the old track stays until the user accepts the new one.
    expect(take.track.origin).toBe('live');
  });

  it('recomputes the geometric blocks from landmarks when a frame has none stored', async () => {
    const withFeatures = await redecodeTake(recordTake(true), jawModelDocument('v1:eq5+mesh+blendshapes'));
    const fromLandmarks = await redecodeTake(recordTake(false), jawModelDocument('v1:eq5+mesh+blendshapes'));
    expect(fromLandmarks.recomputedFrames).toBe(JAW.length - 1);
    expect(fromLandmarks.frameLabels).toEqual(withFeatures.frameLabels);
    for (let i = 0; i < JAW.length; i++) {
      if (i === NO_FACE) continue;
      fromLandmarks.posteriors[i]!.forEach((p, k) => expect(p).toBeCloseTo(withFeatures.posteriors[i]![k], 3));
    }
  });

  it('refuses a model that reads HoG / LBP, saying the video is needed', async () => {
    const err = await redecodeTake(recordTake(true), jawModelDocument('v1:eq5+hog')).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(RedecodeError);
    expect((err as Error).message).toMatch(/appearance features \(hog\).*needs the take's video/);
  });

  it('refuses a broken model document and a take without faces, with reasons', async () => {
    await expect(redecodeTake(recordTake(true), { format: 'nope' })).rejects.toThrow(/the trained model cannot be loaded/);
    const b = new TakeBuilder({ name: 't', source: { kind: 'file', label: 'x' }, character: { kind: 'cutout', id: 'fox' }, recognizer: null });
    b.push(fakeFrame(0, { face: false }));
    b.push(fakeFrame(40, { face: false }));
    await expect(redecodeTake(b.toTake(), jawModelDocument())).rejects.toThrow(/no frame of this take could be decoded/);
  });

  it('yields to the event loop between slices and reports progress', async () => {
    const b = new TakeBuilder({ name: 'long', source: { kind: 'file', label: 'x' }, character: { kind: 'cutout', id: 'fox' }, recognizer: null });
    for (let i = 0; i < 400; i++) b.push(fakeFrame(i * 33, { jawOpen: (i >> 5) % 2 ? 0.9 : 0 }));
    const progress: number[] = [];
    let ticks = 0;
    const timer = setInterval(() => ticks++, 0);
    // sliceMs 0: a yield after every frame, so the timer must get to run in between.
    const res = await redecodeTake(b.toTake(), jawModelDocument('v1:eq5+mesh+blendshapes'), { sliceMs: 0, onProgress: (done) => progress.push(done) });
    clearInterval(timer);
    expect(ticks).toBeGreaterThan(10);
    expect(progress[progress.length - 1]).toBe(400);
    expect(progress).toEqual([...progress].sort((x, y) => x - y));
    expect(res.track.segments.length).toBeGreaterThan(10);
    const controller = new AbortController();
    controller.abort();
    await expect(redecodeTake(b.toTake(), jawModelDocument(), { sliceMs: 0, signal: controller.signal })).rejects.toThrow(/cancelled/);
  });

  describe('a calibration set (canonical labels only)', () => {
    // "open" renamed "surprise": every label is a canonical one, so the set runs blended with the network.
    const calibrationModel = () => ({ ...jawModelDocument(), labels: ['neutral', 'surprise'], ensembles: renamed(), hmm: { ...(jawModelDocument().hmm as object), thresholds: { surprise: 0.5 } } });
    const renamed = () => {
      const e = jawModelDocument().ensembles as Record<string, unknown>;
      return { neutral: e.neutral, surprise: e.open };
    };
    // Half-open frames the set alone finds ambiguous; the network sees surprise on them.
    const HALF = [0, 0.45, 0.45, 0.9, 0.9, 0.9, 0.45, 0.45, 0, 0];
    const NETWORK = ['neutral', 'surprise', 'surprise', 'surprise', 'surprise', null, 'surprise', 'surprise', 'neutral', 'neutral'];

    /** Recorded as the live worker decides it: the set's step, blended with the network's answer. */
    function recordLive(): { take: Take; labels: string[]; posteriors: (number[] | null)[] } {
      let r = loadRecognizer(calibrationModel());
      let state = INITIAL_DECISION_STATE;
      const settings = { ...DEFAULT_DECISION_SETTINGS, blendCanonical: true };
      const labels: string[] = [];
      const posteriors: (number[] | null)[] = [];
      const b = new TakeBuilder({ name: 'calibration', source: { kind: 'file', label: 'x' }, character: { kind: 'cutout', id: 'fox' }, recognizer: null });
      HALF.forEach((jaw, i) => {
        const frame = fakeFrame(i * 40, { face: i !== NO_FACE, jawOpen: jaw, features: true, canonicalLabel: NETWORK[i] });
        let rec;
        [r, rec] = recognitionStep(r, frame.features?.ok ? frame.features.blocks : null);
        let e;
        [state, e] = decideExpression(state, { face: frame.faceCount > 0, recognition: rec, canonical: frame.canonical }, settings);
        b.push({ ...frame, recognition: rec, expression: e });
        labels.push(e.label);
        posteriors.push(e.posterior ? Array.from(e.posterior) : null);
      });
      return { take: b.toTake(), labels, posteriors };
    }

    it('is re-decoded blended with the network, as it ran live', async () => {
      const live = recordLive();
      const res = await redecodeTake(live.take, calibrationModel());
      expect(res.blendedFrames).toBe(HALF.length - 1);
      res.frameLabels.forEach((l, i) => expect(l, `frame ${i}`).toBe(i === NO_FACE ? null : live.labels[i]));
      res.posteriors.forEach((p, i) => p?.forEach((v, k) => expect(v).toBeCloseTo(live.posteriors[i]![k], 4)));
      // The blend is not a no-op: alone, the set puts less weight on surprise where the network saw it.
      const withoutNetwork = { ...live.take, frames: live.take.frames.map((f) => ({ ...f, canonical: f.canonical && { label: f.canonical.label, probabilities: f.canonical.probabilities } })) };
      const setAlone = await redecodeTake(withoutNetwork, calibrationModel());
      expect(setAlone.blendedFrames).toBe(0);
      // The half-open frames: surprise blended (as the performer saw it live), neutral by the set alone.
      expect([1, 2, 6, 7].map((i) => res.frameLabels[i])).toEqual(['surprise', 'surprise', 'surprise', 'surprise']);
      expect([1, 2, 6, 7].map((i) => setAlone.frameLabels[i])).toEqual(['neutral', 'neutral', 'neutral', 'neutral']);
    });
  });
});