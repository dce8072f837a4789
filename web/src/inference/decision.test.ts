/**
 * The pipeline's last step: the frame's one expression (FrameResult.expression), decided in the
 * worker from the custom set and the canonical network's answer that joins the frame.
 */
import { describe, expect, it } from 'vitest';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { noFace, recordedFrame, withFace } from '../testing/recordedFace';
import type { CanonicalResult } from '../canonical/result';
import { INITIAL_PIPELINE_STATE, canonicalSwitched, clearRestPose, decideFrame, processFrame, setRecognizerModel, setRestPose, trackFrame, type CanonicalInput } from './pipeline';

const frame = recordedFrame;

function network(label: string): CanonicalInput {
  const p = Float64Array.from(CANONICAL_LABELS, (l) => (l === label ? 0.94 : 0.01));
  const result: CanonicalResult = { labels: CANONICAL_LABELS, probabilities: Float32Array.from(p), posterior: p, label };
  return { result, cnn: null };
}

/** A model on `schema` whose biases favour `favoured` whatever the face; labels are canonical names, so it can blend. */
function biasModel(schema: string, count: number, favoured: 'joy' | 'neutral' = 'joy') {
  const zero = new Array(count).fill(0);
  return {
    format: 'mimic.expression-model',
    version: 1,
    labels: ['neutral', 'joy'],
    featureSchema: schema,
    featureCount: count,
    standardisation: { mean: zero, std: new Array(count).fill(1) },
    ensembles: {
      neutral: { svms: [{ w: zero, b: favoured === 'neutral' ? 2 : -2 }], weights: [1] },
      joy: { svms: [{ w: zero, b: favoured === 'joy' ? 2 : -2 }], weights: [1] },
    },
    hmm: { params: { neutralStay: 0.8, neutralLeave: 0.2, expressionStay: 1, expressionSwitch: 0 }, thresholds: { joy: 0.5 }, temperature: 1 },
    beta: 0.01,
    trainedWith: {},
  };
}

describe('FrameResult.expression', () => {
  it("is the network's label without a set, the rest-pose label counting as neutral until cleared or the network switches", () => {
    let s = INITIAL_PIPELINE_STATE;
    let r;
    [s, r] = processFrame(s, frame(0), { landmarker: withFace }, network('joy'));
    expect(r.expression).toMatchObject({ label: 'joy', source: 'canonical' });
    s = setRestPose(s, 4 / 3);
    [s, r] = processFrame(s, frame(1), { landmarker: withFace }, network('joy'));
    expect(r.expression.label).toBe('neutral');
    expect(r.canonical?.label, 'the network still says what it sees').toBe('joy');
    [s, r] = processFrame(s, frame(2), { landmarker: withFace }, network('surprise'));
    expect(r.expression.label).toBe('surprise');
    [, r] = processFrame(clearRestPose(s), frame(3), { landmarker: withFace }, network('joy'));
    expect(r.expression.label).toBe('joy');
    [, r] = processFrame(canonicalSwitched(s), frame(3), { landmarker: withFace }, network('joy'));
    expect(r.expression.label).toBe('joy');
  });

  it("is the set's label with a set, and the blend with the network's for a calibration set", () => {
    let plain = setRecognizerModel(INITIAL_PIPELINE_STATE, biasModel('v1:eq5', 10, 'neutral'));
    let blended = setRecognizerModel(INITIAL_PIPELINE_STATE, biasModel('v1:eq5', 10, 'neutral'), true);
    let a;
    let b;
    for (let i = 0; i < 6; i++) {
      [plain, a] = processFrame(plain, frame(i), { landmarker: withFace }, network('joy'));
      [blended, b] = processFrame(blended, frame(i), { landmarker: withFace }, network('joy'));
    }
    expect(a!.expression).toMatchObject({ label: 'neutral', source: 'custom' });
    expect(b!.expression.source).toBe('blend');
    // The set leans to neutral; the network, sure of joy, weighs in only in the blend.
    expect(b!.expression.posterior![1]).toBeGreaterThan(a!.expression.posterior![1]);
    // No face: nothing to show, whatever the network said last.
    [, a] = processFrame(plain, frame(7), { landmarker: noFace }, network('joy'));
    expect(a.expression).toMatchObject({ label: 'neutral', source: 'none' });
    expect(a.canonical).toBeNull();
  });

  it("gives a set that reads the cnn block the frame's own embedding when the halves run apart (every-frame mode)", () => {
    let s = setRecognizerModel(INITIAL_PIPELINE_STATE, biasModel('v1:eq5+cnn', 10 + 256));
    let r;
    for (let i = 0; i < 5; i++) {
      const [afterTracking, t] = trackFrame(s, frame(i), { landmarker: withFace });
      // The worker crops the tracked face and awaits the network's answer for it here.
      [s, r] = decideFrame(afterTracking, t, { ...network('joy'), cnn: new Float32Array(256) });
    }
    expect(r!.recognition, 'the set decided on this frame, with its own embedding').not.toBeNull();
    expect(r!.features?.ok && r!.features.blocks.cnn?.length).toBe(256);
    expect(r!.expression).toMatchObject({ label: 'joy', source: 'custom' });
  });

  it("holds the set's last label while its cnn input is missing on a face", () => {
    let s = setRecognizerModel(INITIAL_PIPELINE_STATE, biasModel('v1:eq5+cnn', 10 + 256));
    let r;
    for (let i = 0; i < 5; i++) [s, r] = processFrame(s, frame(i), { landmarker: withFace }, { ...network('surprise'), cnn: new Float32Array(256) });
    expect(r!.expression.label).toBe('joy');
    [s, r] = processFrame(s, frame(5), { landmarker: withFace }, network('surprise'));
    expect(r.recognition).toBeNull();
    expect(r.expression).toMatchObject({ label: 'joy', source: 'custom', held: true });
  });
});
