import { describe, expect, it, vi } from 'vitest';
import * as appearance from '../features/appearance';
import { blockSize, HOG_REGION_OFFSETS, LBP_BINS, type BlockName } from '../features';
import { noFace, recordedFrame, withFace } from '../testing/recordedFace';
import { INITIAL_PIPELINE_STATE, processFrame, setRecognizerModel, startNewSource } from './pipeline';
import { loadRecognizer, parseFeatureSchema } from './recognition';
import { seededUniform } from '../geometry/seededRandom';

// Spies around the real HoG/LBP (same values) so tests can tell which blocks were computed.
vi.mock('../features/appearance', async (importOriginal) => {
  const m = await importOriginal<typeof import('../features/appearance')>();
  return { ...m, hogFeatures: vi.fn(m.hogFeatures), lbpFeatures: vi.fn(m.lbpFeatures) };
});

const frame = recordedFrame;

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

  it('a model on the cnn block decides once an embedding arrives, keeping its state until then', () => {
    // Weights on cnn[0] only: a positive embedding value favours smile, a negative one neutral.
    const m = eq5Model('v1:eq5+cnn');
    const n = 10 + 256;
    const w = new Array(n).fill(0);
    w[10] = 3;
    const doc = { ...m, featureCount: n, standardisation: { mean: new Array(n).fill(0), std: new Array(n).fill(1) },
      ensembles: { neutral: { svms: [{ w: w.map((v) => -v), b: 0 }], weights: [1] }, smile: { svms: [{ w, b: 0 }], weights: [1] } } };
    let s = setRecognizerModel(INITIAL_PIPELINE_STATE, doc);
    expect(s.recognizer!.readsCnn).toBe(true);
    const before = s.recognizer!.state;
    let r;
    [s, r] = processFrame(s, frame(0), { landmarker: withFace });
    expect(r.recognition).toBeNull();
    expect(r.features?.ok && r.features.blocks.cnn).toBeUndefined();
    expect(s.recognizer!.state).toBe(before);
    const smile = new Float32Array(256).fill(0);
    smile[0] = 2;
    for (let i = 1; i < 8; i++) [s, r] = processFrame(s, frame(i), { landmarker: withFace }, { result: null, cnn: smile });
    expect(r!.features?.ok && Array.from(r!.features.blocks.cnn!.slice(0, 2))).toEqual([2, 0]);
    expect(r!.recognition!.label).toBe('smile');
    const frown = new Float32Array(256).fill(0);
    frown[0] = -2;
    for (let i = 8; i < 20; i++) [s, r] = processFrame(s, frame(i), { landmarker: withFace }, { result: null, cnn: frown });
    expect(r!.recognition!.label).toBe('neutral');
  });

  it('parses feature schemas', () => {
    expect(parseFeatureSchema('v1:eq5+mesh+blendshapes+cnn')).toEqual(['eq5', 'mesh', 'blendshapes', 'cnn']);
    expect(parseFeatureSchema('v1:eq5+mesh+blendshapes')).toEqual(['eq5', 'mesh', 'blendshapes']);
    expect(() => parseFeatureSchema(7)).toThrow(/not of the form/);
  });
});

const FULL: BlockName[] = ['eq5', 'mesh', 'blendshapes', 'hog', 'lbp'];
const HOG_START = blockSize('eq5') + blockSize('mesh') + blockSize('blendshapes');
const LBP_START = HOG_START + blockSize('hog');
const D_FULL = LBP_START + blockSize('lbp');

const rng = seededUniform;

/**
 * A model on every block with a region selection and a PCA, like the server's "all blocks" models:
 * random weights, a selection of some geometry and of the crop indices `crop(i, r)` keeps.
 */
function selectedModel(seed: number, keepCrop: (i: number, r: () => number) => boolean) {
  const r = rng(seed);
  const selected: number[] = [];
  for (let i = 0; i < D_FULL; i++) if (i < HOG_START ? r() < 0.5 : keepCrop(i, r)) selected.push(i);
  const n = selected.length;
  const k = 6;
  const vec = <T>(len: number, f: () => T): T[] => Array.from({ length: len }, f);
  const labels = ['neutral', 'smile', 'frown'];
  const svm = () => ({ w: vec(k, () => r() * 2 - 1), b: r() - 0.5 });
  return {
    format: 'mimic.expression-model',
    version: 1,
    labels,
    featureSchema: 'v1:eq5+mesh+blendshapes+hog+lbp',
    featureCount: D_FULL,
    standardisation: { mean: vec(n, () => r() * 0.2), std: vec(n, () => 0.5 + r()) },
    ensembles: Object.fromEntries(labels.map((l) => [l, { svms: [svm(), svm(), svm()], weights: [1, 2, 3] }])),
    hmm: { params: { neutralStay: 0.8, neutralLeave: 0.2, expressionStay: 0.9, expressionSwitch: 0.05 }, thresholds: { smile: 0.4, frown: 0.4 }, temperature: 1 },
    beta: 0.05,
    trainedWith: {},
    inputTransform: { selectedIndices: selected, projection: { mean: vec(n, () => r() * 0.1), components: vec(k, () => vec(n, () => r() * 2 - 1)) } },
  };
}

/** A crop maker whose crops change every frame, the same sequence for every run. */
function cropSequence(seed: number) {
  const r = rng(seed);
  const calls = { n: 0 };
  const make = () => {
    calls.n++;
    const c = new Uint8Array(100 * 100);
    const phase = r() * 6;
    for (let i = 0; i < c.length; i++) c[i] = Math.floor(128 + 80 * Math.sin(phase + (i % 100) * 0.21 + Math.floor(i / 100) * 0.13) + 40 * r());
    return c;
  };
  return { make, calls };
}

/** Run `frames` frames with the UI asking for `asked`; the recognition results and the crops made. */
function runFrames(modelJson: unknown, asked: 'off' | 'geometry' | 'all', frames = 12) {
  let s = setRecognizerModel(INITIAL_PIPELINE_STATE, modelJson);
  const crops = cropSequence(99);
  const out = [];
  for (let i = 0; i < frames; i++) {
    let r;
    [s, r] = processFrame(s, { ...frame(i), features: asked }, { landmarker: withFace, makeCrop: crops.make });
    out.push(r);
  }
  return { results: out, crops: crops.calls.n };
}

const hogOnly = (i: number, r: () => number) => i < LBP_START && r() < 0.02;

describe('computing only what the model reads', () => {
  it('gives identical recognition results with pruning on (UI asks off or geometry) and off (UI asks all)', () => {
    for (const [seed, keep] of [
      [1, hogOnly],
      [2, (i: number, r: () => number) => r() < 0.01],
      [3, (i: number, r: () => number) => (i < LBP_START ? r() < 0.3 : r() < 0.002)],
    ] as const) {
      const model = selectedModel(seed, keep);
      const full = runFrames(model, 'all').results.map((r) => r.recognition);
      for (const asked of ['off', 'geometry'] as const) {
        const pruned = runFrames(model, asked).results.map((r) => r.recognition);
        expect(pruned, `seed ${seed}, asked ${asked}`).toEqual(full);
        for (let i = 0; i < full.length; i++) {
          for (const key of ['scores', 'posterior'] as const) {
            full[i]![key].forEach((v, j) => expect(Object.is(v, pruned[i]![key][j])).toBe(true));
          }
        }
      }
      // The crops change frame to frame and the model reads them: the scores move.
      expect(full.every((r) => r !== null)).toBe(true);
      expect(new Set(full.map((r) => r!.scores[1])).size).toBeGreaterThan(1);
    }
  });

  it('never computes LBP for a model that selects no LBP value, and only the HoG regions it reads', () => {
    const model = selectedModel(1, hogOnly);
    const rec = loadRecognizer(model);
    expect(rec.needs?.lbp).toEqual([]);
    expect(rec.needs!.hog!.length).toBeGreaterThan(0);
    const lbp = vi.mocked(appearance.lbpFeatures);
    const hog = vi.mocked(appearance.hogFeatures);
    lbp.mockClear();
    hog.mockClear();
    const { results } = runFrames(model, 'geometry', 5);
    expect(lbp).not.toHaveBeenCalled();
    expect(hog).toHaveBeenCalledTimes(5);
    for (const call of hog.mock.calls) expect(call[1]).toEqual(rec.needs!.hog);
    // The partial crop blocks feed the model only; the result carries the fully computed blocks.
    expect(results[4].recognition).not.toBeNull();
    expect(results[4].features?.ok && Object.keys(results[4].features.blocks).sort()).toEqual(['blendshapes', 'eq5', 'mesh']);
    // The UI asking for every block (recording a take) gets them all, in full.
    lbp.mockClear();
    const [, r] = processFrame(setRecognizerModel(INITIAL_PIPELINE_STATE, model), { ...frame(0), features: 'all' }, { landmarker: withFace, makeCrop: cropSequence(1).make });
    expect(lbp).toHaveBeenCalledTimes(1);
    expect(lbp.mock.calls[0][1] ?? null).toBeNull();
    expect(r.features?.ok && r.features.blocks.lbp!.length).toBe(blockSize('lbp'));
  });

  it('makes no crop at all for a model on every block whose selection reads no crop value', () => {
    const model = selectedModel(4, () => false);
    const pruned = runFrames(model, 'off', 6);
    expect(pruned.crops).toBe(0);
    const full = runFrames(model, 'all', 6);
    expect(full.crops).toBe(6);
    expect(pruned.results.map((r) => r.recognition)).toEqual(full.results.map((r) => r.recognition));
  });

  it('reads needs from the selection in the order of the model\'s blocks', () => {
    const model = selectedModel(5, (i) => i === HOG_START + HOG_REGION_OFFSETS[10] || i === LBP_START + 3 * LBP_BINS);
    expect(loadRecognizer(model).needs).toEqual({ hog: [10], lbp: [3] });
    const { inputTransform: _t, ...plain } = model;
    void _t;
    const noSelection = { ...plain, standardisation: { mean: new Array(D_FULL).fill(0), std: new Array(D_FULL).fill(1) } };
    noSelection.ensembles = Object.fromEntries(model.labels.map((l) => [l, { svms: [{ w: new Array(D_FULL).fill(0), b: 0 }], weights: [1] }]));
    expect(loadRecognizer(noSelection).needs).toBeNull();
  });
});
