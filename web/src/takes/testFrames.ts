/** FrameResults and model documents for the take tests: a real recorded face, a hand-made model. */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { BLENDSHAPE_NAMES, blendshapeIndex } from '../geometry/blendshapes';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { restRigFrame } from '../rig/rig';
import { extractFeatures, normalizeFace, type FeatureBlocks } from '../features';
import type { FrameResult } from '../inference/frameResult';
import { expressionOf } from '../testing/expression';

const REC = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/astronaut_landmarks.json'), 'utf8')) as {
  image_width_px: number;
  image_height_px: number;
  landmarks_normalized: number[][];
  blendshapes: number[];
};
export const FACE_WIDTH_PX = REC.image_width_px;
export const FACE_HEIGHT_PX = REC.image_height_px;
const LANDMARKS = Float32Array.from(REC.landmarks_normalized.flat());
const JAW = blendshapeIndex('jawOpen');

export interface FakeFrameOptions {
  readonly face?: boolean;
  /** jawOpen blendshape score (the hand-made model reads it). */
  readonly jawOpen?: number;
  readonly recognition?: { labels: readonly string[]; posterior: number[]; label: string } | null;
  readonly canonicalLabel?: string | null;
  /** Compute the geometric feature blocks as the worker does ('geometry' mode). */
  readonly features?: boolean;
}

/** One FrameResult as the tracking worker would produce it for the recorded astronaut face. */
export function fakeFrame(timestampMs: number, o: FakeFrameOptions = {}): FrameResult {
  const face = o.face ?? true;
  const blendshapes = Float32Array.from(REC.blendshapes);
  blendshapes[JAW] = o.jawOpen ?? 0;
  let features: FrameResult['features'] = null;
  if (face && o.features) {
    const points = REC.landmarks_normalized.map(([x, y, z]) => ({ x, y, z }));
    const frame = normalizeFace(points, FACE_WIDTH_PX, FACE_HEIGHT_PX);
    if (!frame.ok) throw new Error('the recorded face does not normalise');
    features = extractFeatures(frame, blendshapes, null);
  }
  const rigBlend = Object.fromEntries(BLENDSHAPE_NAMES.map((n, i) => [n, blendshapes[i] / 2]));
  const canonicalLabel = o.canonicalLabel ?? null;
  const recognition = face && o.recognition ? { ...o.recognition, scores: new Float64Array(o.recognition.labels.length), posterior: Float64Array.from(o.recognition.posterior) } : null;
  const canonical =
    face && canonicalLabel
      ? {
          labels: CANONICAL_LABELS,
          probabilities: Float32Array.from(CANONICAL_LABELS, (l) => (l === canonicalLabel ? 0.8 : 0.2 / 6)),
          posterior: Float64Array.from(CANONICAL_LABELS, (l) => (l === canonicalLabel ? 0.8 : 0.2 / 6)),
          label: canonicalLabel,
        }
      : null;
  return {
    frameId: Math.round(timestampMs),
    timestampMs,
    sourceTimestampMs: timestampMs,
    sourceWidthPx: FACE_WIDTH_PX,
    sourceHeightPx: FACE_HEIGHT_PX,
    mode: 'full',
    faceCount: face ? 1 : 0,
    faceIndex: face ? 0 : -1,
    landmarks: face ? LANDMARKS : null,
    blendshapes: face ? blendshapes : null,
    transformMatrix: face ? Float32Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.123456789, -2, -40, 1) : null,
    headPose: face ? { yawRad: 0.1, pitchRad: -0.05, rollRad: 0.0000001, translationCm: [0.1, -2, -40], scale: 1 } : null,
    faceBoxes: face ? [[0.3, 0.3, 0.7, 0.7]] : [],
    features,
    recognition,
    canonical,
    expression: expressionOf(face, recognition, canonical),
    rig: restRigFrame({ timestampMs, faceFound: face, jawOpen: (o.jawOpen ?? 0) / 3, blendshapes: rigBlend as never, headYawRad: 0.1 }),
    timings: { workerMs: 12.5 },
  };
}

/** The recorded face's geometric blocks (what a 'geometry' worker computes), for expectations. */
export function faceBlocks(jawOpen = 0): FeatureBlocks {
  const f = fakeFrame(0, { features: true, jawOpen }).features;
  if (!f?.ok) throw new Error('no features');
  return f.blocks;
}

/**
 * A trained-model document (recognition.classify.model format) reading only the blendshapes block:
 * "open" when jawOpen is high, neutral otherwise. Sharp SVMs and a loose HMM, so labels follow jawOpen
 * within a frame or two.
 */
export function jawModelDocument(blocks: 'v1:blendshapes' | 'v1:eq5+mesh+blendshapes' | 'v1:eq5+hog' = 'v1:blendshapes'): Record<string, unknown> {
  const d = blocks === 'v1:blendshapes' ? 52 : blocks === 'v1:eq5+hog' ? 10 + 0 : 103;
  const offset = blocks === 'v1:blendshapes' ? 0 : 51;
  const w = (sign: number) => Array.from({ length: d }, (_, i) => (i === offset + JAW ? sign * 10 : 0));
  return {
    format: 'mimic.expression-model',
    version: 1,
    labels: ['neutral', 'open'],
    featureSchema: blocks,
    featureCount: d,
    standardisation: { mean: new Array(d).fill(0), std: new Array(d).fill(1) },
    ensembles: {
      neutral: { svms: [{ w: w(-1), b: 5 }], weights: [1] },
      open: { svms: [{ w: w(1), b: -5 }], weights: [1] },
    },
    hmm: {
      params: { neutralStay: 0.6, neutralLeave: 0.4, expressionStay: 0.6, expressionSwitch: 0 },
      thresholds: { open: 0.5 },
      temperature: 1,
    },
    beta: 0,
    trainedWith: {},
  };
}
