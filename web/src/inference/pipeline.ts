/**
 * The per-frame pipeline: `processFrame(state, input, models) → [nextState, FrameResult]`, in two
 * halves: `trackFrame` (landmarks, pose, rig, features) and `decideFrame` (the canonical network's
 * answer and embedding join, the custom set recognises, `decideExpression` picks the expression).
 * The tracking worker runs the halves apart when a frame must wait for its own canonical answer
 * (the network needs the tracked face to crop). Each stage is a typed function that does not mutate
 * its input; the landmarker sits behind the LandmarkSource seam so tests can replay recorded
 * landmarks instead of running MediaPipe.
 */
import { INITIAL_RIG_STATE, calibrateRest, deriveRig, resetRest, type RigSettings, type RigState } from '../rig/rig';
import { BLENDSHAPE_COUNT } from '../geometry/blendshapes';
import { LANDMARK_COUNT } from '../geometry/landmarkGroups';
import { decomposeFaceMatrix } from '../geometry/pose';
import { landmarkBox, selectFace } from './faceSelection';
import type { CanonicalResult } from '../canonical/result';
import type { FeatureMode, FrameResult, PipelineMode, StageTimings } from './frameResult';
import { loadRecognizer, recognitionStep, resetRecognizer, type LoadedRecognizer } from './recognition';
import {
  DEFAULT_DECISION_SETTINGS,
  INITIAL_DECISION_STATE,
  decideExpression,
  forgetLastExpression,
  withRestPose,
  withoutRestPose,
  type DecisionSettings,
  type DecisionState,
  type Expression,
} from '../classify/decision';
import { extractFeatures, needsNoCrop, normalizeFlatFace, type AffinePxToCrop, type AppearanceNeeds, type FeatureBlocks, type FeatureFailure, type FeatureSuccess, type GreyCrop } from '../features';
import type { FaceSelection } from './protocol';
import {
  INITIAL_RETARGET_STATE,
  calibrateRetargetNeutral,
  resetRetargetNeutral,
  retargetNewSource,
  retargetStep,
  type RetargetMode,
  type RetargetState,
  type Retriever,
} from '../rig/retarget';
import { canonicalDistribution } from '../rig/retrieval';
import type { RigRegressor } from '../rig/regressor';

/** What the landmarker reports for one frame, every face. */
export interface RawFaces {
  /** Per face: 478 × (x, y, z), normalised image coordinates. */
  readonly landmarks: readonly Float32Array[];
  /** Per face: 52 scores (may be empty when blendshapes are off). */
  readonly blendshapes: readonly Float32Array[];
  /** Per face: 16 values, column-major. */
  readonly matrices: readonly Float32Array[];
}

/** Anything that turns an image into faces: MediaPipe in production, recorded JSON in tests. */
/** Frame images the pipeline accepts (all transferable to a worker or built inside it). */
export type FrameImage = ImageBitmap | ImageData | VideoFrame;

/** Pixel size of a frame image (VideoFrame reports displayWidth, the others width). */
export function imageSize(image: FrameImage): { width: number; height: number } {
  return 'displayWidth' in image ? { width: image.displayWidth, height: image.displayHeight } : { width: image.width, height: image.height };
}

export interface LandmarkSource {
  detect(image: FrameImage, timestampMs: number): RawFaces;
}

/** Makes the 100×100 grey face crop (a canvas in the worker; absent in Node tests). */
export type CropMaker = (image: FrameImage, matrixPxToCrop: AffinePxToCrop) => GreyCrop;

export interface PipelineModels {
  readonly landmarker: LandmarkSource;
  readonly makeCrop?: CropMaker;
}

export interface PipelineState {
  /** Last timestamp handed to the landmarker; the next must be greater (VIDEO mode requires it). */
  readonly lastTimestampMs: number;
  /** Added to source timestamps so that a looping file or a new source never goes back in time. */
  readonly timestampOffsetMs: number;
  readonly rig: RigState;
  /** The active custom-expression model and its session state, or null. */
  readonly recognizer: LoadedRecognizer | null;
  /** The expression decision's state (rest-pose label, the last answer) and settings (the blend). */
  readonly decision: DecisionState;
  readonly decisionSettings: DecisionSettings;
  /** Perceptual retargeting (seed 001): the performer's neutral geometry and the smoothed pose. */
  readonly retarget: RetargetState;
  /** The character retargeted onto, its mode, and its pack's retriever (null until loaded); null: none. */
  readonly retargetTarget: {
    readonly characterId: string;
    readonly mode: RetargetMode;
    readonly retriever: Retriever | null;
    /** The character's rig regressor (regressed mode), or none: regressed mode then shows retrieval. */
    readonly regressor?: RigRegressor | null;
  } | null;
}

export const INITIAL_PIPELINE_STATE: PipelineState = {
  lastTimestampMs: -Infinity,
  timestampOffsetMs: 0,
  rig: INITIAL_RIG_STATE,
  recognizer: null,
  decision: INITIAL_DECISION_STATE,
  decisionSettings: DEFAULT_DECISION_SETTINGS,
  retarget: INITIAL_RETARGET_STATE,
  retargetTarget: null,
};

/**
 * The performer's expression as the pack compares it: for a 'decision' pack, the frame's one
 * expression (the canonical network's, or a calibration set blended with it) over the seven
 * canonical expressions — null when nothing decided it or no label is canonical, so retrieval falls
 * back to geometry; for an 'fc6' pack, the shared network's FC6 from the canonical worker.
 */
function retargetExpression(retriever: Retriever | null, expression: Expression, fc6: ArrayLike<number> | null): ArrayLike<number> | null {
  if (!retriever) return null;
  if (retriever.pack.meta.expressionFeature === 'fc6') return fc6;
  if (!expression.posterior) return null;
  const p = canonicalDistribution(expression.labels, expression.posterior);
  return p.some((v) => v > 0) ? p : null;
}

/** Retarget onto a character (its retriever once its pack loaded), or none with null. */
export function setRetargetTarget(state: PipelineState, target: PipelineState['retargetTarget']): PipelineState {
  const same = state.retargetTarget?.characterId === target?.characterId;
  return { ...state, retargetTarget: target, retarget: same ? state.retarget : { ...state.retarget, controls: null } };
}

/**
 * Activate a trained model (its JSON document), or none with null; `blendCanonical`: it is a
 * calibration set, whose decisions blend with the canonical network's. Throws with a readable
 * message (the state is then unchanged).
 */
export function setRecognizerModel(state: PipelineState, modelJson: unknown | null, blendCanonical = false): PipelineState {
  const recognizer = modelJson === null ? null : loadRecognizer(modelJson);
  return {
    ...state,
    recognizer,
    decision: forgetLastExpression(state.decision),
    decisionSettings: { ...state.decisionSettings, blendCanonical: recognizer !== null && blendCanonical },
  };
}

/** Another canonical network: the label the face showed at rest under the old one no longer applies. */
export function canonicalSwitched(state: PipelineState): PipelineState {
  return { ...state, decision: withoutRestPose(state.decision) };
}

const FEATURE_RANK: Record<FeatureMode, number> = { off: 0, geometry: 1, all: 2 };

export interface FrameInput {
  readonly frameId: number;
  readonly image: FrameImage;
  readonly sourceTimestampMs: number;
  readonly mode: PipelineMode;
  readonly faceSelection: FaceSelection;
  readonly rigSettings: RigSettings;
  /** Recogniser features to compute (default off). */
  readonly features?: FeatureMode;
  /** Timings measured before the worker got the frame (capture, queue). */
  readonly timings?: StageTimings;
}

/**
 * The canonical network's answer for this face (computed elsewhere, in the canonical worker, and
 * carried between its runs like the HMM carries probabilities): its smoothed result, and its
 * embedding (the `cnn` block), each null when there is none.
 */
export interface CanonicalInput {
  readonly result: CanonicalResult | null;
  readonly cnn: Float32Array | null;
  /** The shared expression network's FC6 of the face (seed 001), or null. */
  readonly expression?: Float32Array | null;
}

export const NO_CANONICAL: CanonicalInput = { result: null, cnn: null, expression: null };

/** A frame tracked but not yet decided (trackFrame's output, decideFrame's input). */
export interface TrackedFrame {
  /** Everything but the recognisers' answers and the expression. */
  readonly result: Omit<FrameResult, 'recognition' | 'canonical' | 'expression'>;
  /** What the recogniser reads: `features`, plus crop blocks only the model wants. */
  readonly modelFeatures: FeatureSuccess | FeatureFailure | null;
  /** Whether `features` left out partial crop blocks (so the `cnn` block must join both). */
  readonly partialCrop: boolean;
}

/** A monotonic clock for the landmarker: strictly increasing whatever the source does. */
export function nextTimestamp(state: PipelineState, sourceTimestampMs: number): { timestampMs: number; offsetMs: number } {
  let offsetMs = state.timestampOffsetMs;
  let t = sourceTimestampMs + offsetMs;
  if (!(t > state.lastTimestampMs)) {
    // Looped or restarted source: shift the clock so time still moves forward by a millisecond.
    offsetMs += state.lastTimestampMs - t + 1;
    t = sourceTimestampMs + offsetMs;
  }
  return { timestampMs: t, offsetMs };
}

const now = () => performance.now();

/**
 * The recogniser's feature blocks for one face (see features/): geometry always, appearance on request.
 * @param needs optional: only these crop regions (the others 0; see extractFeatures), and no crop
 *   at all when they read none.
 */
export function faceFeatures(
  image: FrameImage,
  landmarks: Float32Array,
  blendshapes: Float32Array | null,
  widthPx: number,
  heightPx: number,
  mode: Exclude<FeatureMode, 'off'>,
  makeCrop: CropMaker | undefined,
  needs: AppearanceNeeds | null = null,
): FeatureSuccess | FeatureFailure {
  const frame = normalizeFlatFace(landmarks, widthPx, heightPx);
  if (!frame.ok) return frame;
  if (mode !== 'all') return extractFeatures(frame, blendshapes, null);
  const crop = makeCrop && !needsNoCrop(needs) ? makeCrop(image, frame.matrixPxToCrop) : null;
  return extractFeatures(frame, blendshapes, crop, needs);
}

/** The success with the `cnn` block added (a copy; float64 like every other block). */
export function withCnnBlock(f: FeatureSuccess, cnn: ArrayLike<number>): FeatureSuccess {
  return { ok: true, blocks: { ...f.blocks, cnn: Float64Array.from(cnn) } };
}

/** The same success without `hog` and `lbp` (partial blocks that are the model's business only). */
function withoutCropBlocks(f: FeatureSuccess): FeatureSuccess {
  const { hog: _hog, lbp: _lbp, ...rest } = f.blocks;
  return { ok: true, blocks: rest as FeatureBlocks };
}

/** Landmarks, pose, rig and features of one frame (the first half of processFrame). */
export function trackFrame(state: PipelineState, input: FrameInput, models: PipelineModels): [PipelineState, TrackedFrame] {
  const { timestampMs, offsetMs } = nextTimestamp(state, input.sourceTimestampMs);
  const { width, height } = imageSize(input.image);
  const aspect = height > 0 ? width / height : 1;

  const t0 = now();
  const faces = models.landmarker.detect(input.image, timestampMs);
  const t1 = now();

  const valid = faces.landmarks.map((l) => l.length >= LANDMARK_COUNT * 3);
  const boxes = faces.landmarks.filter((_, i) => valid[i]).map(landmarkBox);
  const chosen = selectFace(boxes, input.faceSelection, aspect, input.rigSettings.mirror);
  const validIdx = faces.landmarks.map((_, i) => i).filter((i) => valid[i]);
  const raw = chosen < 0 ? -1 : validIdx[chosen];
  const faceIndex = chosen;
  const landmarks = raw >= 0 ? faces.landmarks[raw] : null;
  const bs = raw >= 0 ? faces.blendshapes[raw] : undefined;
  const blendshapes = bs && bs.length >= BLENDSHAPE_COUNT ? bs : null;
  const matrix = raw >= 0 ? faces.matrices[raw] ?? null : null;
  const headPose = matrix ? decomposeFaceMatrix(matrix) : null;
  const t2 = now();

  let rigState = state.rig;
  let rig = null;
  if (input.mode === 'full') {
    [rigState, rig] = deriveRig(
      state.rig,
      landmarks && blendshapes ? { landmarks, blendshapes, pose: headPose } : null,
      timestampMs,
      aspect,
      input.rigSettings,
    );
  }
  const t3 = now();

  // The active model may need more features than were asked for.
  const asked = input.features ?? 'off';
  const needed = state.recognizer?.featureMode ?? 'off';
  const featureMode = FEATURE_RANK[needed] > FEATURE_RANK[asked] ? needed : asked;
  // Crop blocks that only the model wants (nobody asked for 'all', e.g. to record them): compute
  // just the regions it reads. Those partial blocks go to the model, not into the result.
  const needs = featureMode === 'all' && asked !== 'all' ? (state.recognizer?.needs ?? null) : null;
  const modelFeatures =
    input.mode === 'full' && featureMode !== 'off' && landmarks
      ? faceFeatures(input.image, landmarks, blendshapes, width, height, featureMode, models.makeCrop, needs)
      : null;
  const partialCrop = needs !== null && modelFeatures?.ok === true;
  const features = partialCrop && modelFeatures?.ok ? withoutCropBlocks(modelFeatures) : modelFeatures;
  const t4 = now();

  const timings: StageTimings = {
    ...input.timings,
    landmarksMs: t1 - t0,
    poseMs: t2 - t1,
    ...(input.mode === 'full' ? { rigMs: t3 - t2 } : {}),
    ...(features ? { featuresMs: t4 - t3 } : {}),
  };
  const result = {
    frameId: input.frameId,
    timestampMs,
    sourceTimestampMs: input.sourceTimestampMs,
    sourceWidthPx: width,
    sourceHeightPx: height,
    mode: input.mode,
    faceCount: boxes.length,
    faceIndex,
    landmarks,
    blendshapes,
    transformMatrix: matrix,
    headPose,
    faceBoxes: boxes,
    features,
    rig,
    timings,
  };
  return [{ ...state, lastTimestampMs: timestampMs, timestampOffsetMs: offsetMs, rig: rigState }, { result, modelFeatures, partialCrop }];
}

/**
 * The second half: the canonical network's answer joins the frame (its embedding as the `cnn`
 * block), the custom set recognises, and the decision picks the one expression. The state is the
 * pipeline's current one (the worker may have switched the model between the halves).
 */
export function decideFrame(state: PipelineState, tracked: TrackedFrame, canonical: CanonicalInput): [PipelineState, FrameResult] {
  const t0 = now();
  const face = tracked.result.landmarks !== null;
  const full = tracked.result.mode === 'full';
  const cnn = face && canonical.cnn ? canonical.cnn : null;
  const join = (f: FeatureSuccess | FeatureFailure | null) => (f?.ok && cnn ? withCnnBlock(f, cnn) : f);
  const modelFeatures = join(tracked.modelFeatures);
  const features = tracked.partialCrop ? join(tracked.result.features) : modelFeatures;

  let recognizer = state.recognizer;
  let recognition = null;
  if (recognizer && full) {
    [recognizer, recognition] = recognitionStep(recognizer, modelFeatures?.ok ? modelFeatures.blocks : null);
  }
  // Without a face there is no canonical answer for it (the worker's last one is of an earlier face).
  const canonicalResult = face && full ? canonical.result : null;
  const [decision, expression] = decideExpression(state.decision, { face: face && full, recognition, canonical: canonicalResult }, state.decisionSettings);
  const t1 = now();

  // Retargeting reads the raw face (as the database's renders were measured), not the smoothed rig.
  const target = state.retargetTarget;
  let retargetState = state.retarget;
  let rig = tracked.result.rig;
  if (target && full && rig) {
    const r = tracked.result;
    let pose;
    [retargetState, pose] = retargetStep(
      state.retarget,
      {
        timestampMs: r.timestampMs,
        landmarks: r.landmarks,
        widthPx: r.sourceWidthPx,
        heightPx: r.sourceHeightPx,
        eq5: features?.ok ? features.blocks.eq5 : null,
        expression: face ? retargetExpression(target.retriever, expression, canonical.expression ?? null) : null,
      },
      target.retriever,
      { characterId: target.characterId, mode: target.mode, mirror: rig.mirrored },
      target.regressor ?? null,
    );
    if (pose) rig = { ...rig, retarget: pose };
  }
  const t2 = now();
  const result: FrameResult = {
    ...tracked.result,
    rig,
    features,
    recognition,
    canonical: canonicalResult,
    expression,
    timings: { ...tracked.result.timings, ...(recognition ? { classifyMs: t1 - t0 } : {}), ...(target && full ? { retargetMs: t2 - t1 } : {}) },
  };
  return [{ ...state, recognizer, decision, retarget: retargetState }, result];
}

/** One frame, both halves, with the canonical answer the worker holds now (lagged by its own worker). */
export function processFrame(state: PipelineState, input: FrameInput, models: PipelineModels, canonical: CanonicalInput = NO_CANONICAL): [PipelineState, FrameResult] {
  const [afterTracking, tracked] = trackFrame(state, input, models);
  return decideFrame(afterTracking, tracked, canonical);
}

/** A new source (camera switched, file opened): keep the clock, forget smoothing history. */
export function startNewSource(state: PipelineState): PipelineState {
  return {
    ...state,
    rig: { ...state.rig, channels: null, landmarks: null, recent: [], last: null },
    recognizer: state.recognizer ? resetRecognizer(state.recognizer) : null,
    decision: forgetLastExpression(state.decision),
    retarget: retargetNewSource(state.retarget),
  };
}

/** "Set rest pose" from the last frames; throws with a user-facing message when no face was seen. */
export function setRestPose(state: PipelineState, aspect: number): PipelineState {
  const rig = calibrateRest(state.rig, aspect);
  // The retargeting neutral follows when it has measured the same frames (it only measures while a character is retargeted).
  const retarget = state.retarget.recent.length ? calibrateRetargetNeutral(state.retarget) : state.retarget;
  return { ...state, rig, decision: withRestPose(state.decision), retarget };
}

export function clearRestPose(state: PipelineState): PipelineState {
  return { ...state, rig: resetRest(state.rig), decision: withoutRestPose(state.decision), retarget: resetRetargetNeutral(state.retarget) };
}
