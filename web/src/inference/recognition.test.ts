import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { DEFAULT_RIG_SETTINGS } from '../characters/rig';
import { composeFaceMatrix } from '../geometry/pose';
import { INITIAL_PIPELINE_STATE, processFrame, setRecognizerModel, startNewSource, type LandmarkSource } from './pipeline';
import { parseFeatureSchema } from './recognition';

const rec = JSON.parse(fs.readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/astronaut_landmarks.json'), 'utf8')) as {
  image_width_px: number;
  image_height_px: number;
  landmarks_normalized: number[][];
  blendshapes: number[];
};
const lm = Float32Array.from(rec.landmarks_normalized.flat());
const bs = Float32Array.from(rec.blendshapes);
const matrix = composeFaceMatrix({ yawRad: 0, pitchRad: 0, rollRad: 0, translationCm: [0, 0, -50] });
const withFace: LandmarkSource = { detect: () => ({ landmarks: [lm], blendshapes: [bs], matrices: [matrix] }) };
const noFace: LandmarkSource = { detect: () => ({ landmarks: [], blendshapes: [], matrices: [] }) };
const image = { width: rec.image_width_px, height: rec.image_height_px } as ImageData;
const frame = (i: number) => ({ frameId: i, image, sourceTimestampMs: i * 33, mode: 'full' as const, faceSelection: 'largest' as const, rigSettings: DEFAULT_RIG_SETTINGS });

/** A model on the eq5 block whose biases favour "smile" whatever the face: easy to predict. */
function eq5Model(schema = 'v1:eq5') {
  const zero = new Array(10).fill(0);
  return {
    format: 'mimic.expression-model',
    version: 1,
    labels: ['neutral', 'smile'],
    featureSchema: schema,
    featureCount: 10,
    standardisation: { mean: zero, std: new Array(10).fill(1) },
    ensembles: { neutral: { svms: [{ w: zero, b: -2 }], weights: [1] }, smile: { svms: [{ w: zero, b: 2 }], weights: [1] } },
    hmm: { params: { neutralStay: 0.8, neutralLeave: 0.2, expressionStay: 1, expressionSwitch: 0 }, thresholds: { smile: 0.5 }, temperature: 1 },
    beta: 0.01,
    trainedWith: {},
  };
}

describe('recognition stage', () => {
  it('runs the model on the blocks its schema names and settles on the favoured label', () => {
    let s = setRecognizerModel(INITIAL_PIPELINE_STATE, eq5Model());
    let r;
    for (let i = 0; i < 10; i++) [s, r] = processFrame(s, frame(i), { landmarker: withFace });
    expect(r!.recognition!.labels).toEqual(['neutral', 'smile']);
    expect(r!.recognition!.label).toBe('smile');
    const total = Array.from(r!.recognition!.posterior).reduce((a, b) => a + b, 0);
    expect(total).toBeCloseTo(1, 9);
    // The model needed features, so they were computed although none were asked for.
    expect(r!.features?.ok).toBe(true);
    expect(r!.timings.classifyMs).toBeGreaterThanOrEqual(0);
  });

  it('the HMM starts in neutral: the first frame is not yet the expression', () => {
    const s = setRecognizerModel(INITIAL_PIPELINE_STATE, eq5Model());
    const [, r] = processFrame(s, frame(0), { landmarker: withFace });
    expect(r.recognition!.posterior[0]).toBeGreaterThan(0);
  });

  it('keeps its state through a frame without a face, and resets for a new source', () => {
    let s = setRecognizerModel(INITIAL_PIPELINE_STATE, eq5Model());
    for (let i = 0; i < 5; i++) [s] = processFrame(s, frame(i), { landmarker: withFace });
    const before = s.recognizer!.state;
    let r;
    [s, r] = processFrame(s, frame(6), { landmarker: noFace });
    expect(r.recognition).toBeNull();
    expect(s.recognizer!.state).toBe(before);
    s = startNewSource(s);
    expect(s.recognizer!.state.hmm.posterior[0]).toBe(1);
  });

  it('rejects a model for another feature schema or with the wrong length, with a message', () => {
    expect(() => setRecognizerModel(INITIAL_PIPELINE_STATE, eq5Model('v2:eq5'))).toThrow(/retrain/);
    expect(() => setRecognizerModel(INITIAL_PIPELINE_STATE, eq5Model('v1:eq5+nose'))).toThrow(/unknown feature block "nose"/);
    const wrong = setRecognizerModel(INITIAL_PIPELINE_STATE, eq5Model('v1:mesh'));
    expect(() => processFrame(wrong, frame(0), { landmarker: withFace })).toThrow(/expects 10 features/);
  });

  it('parses feature schemas', () => {
    expect(parseFeatureSchema('v1:eq5+mesh+blendshapes')).toEqual(['eq5', 'mesh', 'blendshapes']);
    expect(() => parseFeatureSchema(7)).toThrow(/not of the form/);
  });
});
