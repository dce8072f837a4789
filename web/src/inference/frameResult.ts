/**
 * One frame's results: a plain, read-only record produced by the tracking worker (processFrame)
 * and consumed by renderers, the UI, batch mode and benchmarks.
 */
import type { HeadPoseCamera } from '../geometry/pose';
import type { RigFrame } from '../rig/rigFrame';
import type { FeatureFailure, FeatureSuccess } from '../features';
import type { RecognitionResult } from './recognition';
import type { Expression } from '../classify/decision';
import type { CanonicalResult } from '../canonical/result';

/** Per-stage wall time, milliseconds. Stages that did not run are absent. */
export interface StageTimings {
  /** Main thread: grabbing the frame into a transferable ImageBitmap. */
  captureMs?: number;
  /** From posting the frame to the worker picking it up. */
  queueMs?: number;
  /** FaceLandmarker.detectForVideo. */
  landmarksMs?: number;
  /** Matrix decomposition and face selection. */
  poseMs?: number;
  /** Calibration, smoothing and rig channels. */
  rigMs?: number;
  /** Normalisation, geometric features and (mode 'all') the crop with HoG/LBP. */
  featuresMs?: number;
  /** Ensemble scores, online decay, HMM step and threshold. */
  classifyMs?: number;
  /** Cutting the canonical network's face crop (in the tracking worker, per frame sent). */
  canonicalCropMs?: number;
  /** The canonical network's inference + smoothing whose answer this result is the first to carry (in its own worker, off this frame's path). */
  canonicalMs?: number;
  /** Perceptual retargeting (seed 001): the performer's geometry and the database retrieval. */
  retargetMs?: number;
  /** The shared expression network on the canonical network's embedding (in the canonical worker, within canonicalMs). */
  expressionMs?: number;
  /** Everything the worker did for this frame. */
  workerMs?: number;
}

/** Pipeline variant: everything, or the landmarker alone (the benchmark's baseline). */
export type PipelineMode = 'full' | 'landmarksOnly';

export type { FeatureMode } from '../features';

export interface FrameResult {
  readonly frameId: number;
  /** Timestamp given to the landmarker (strictly increasing), ms. */
  readonly timestampMs: number;
  /** Timestamp of the source (video time for files), ms; may repeat or go back when a file loops. */
  readonly sourceTimestampMs: number;
  readonly sourceWidthPx: number;
  readonly sourceHeightPx: number;
  readonly mode: PipelineMode;
  /** Faces the landmarker found (up to the configured maximum). */
  readonly faceCount: number;
  /** Index into faceBoxes of the face chosen for driving characters, or -1. */
  readonly faceIndex: number;
  /** Chosen face: 478 × (x, y, z), normalised image coordinates, unmirrored. */
  readonly landmarks: Float32Array | null;
  /** Chosen face: 52 blendshape scores, BLENDSHAPE_NAMES order. */
  readonly blendshapes: Float32Array | null;
  /** Chosen face: 4×4 column-major facial transformation matrix (canonical face cm → camera cm). */
  readonly transformMatrix: Float32Array | null;
  readonly headPose: HeadPoseCamera | null;
  /** Normalised bounding boxes [x0, y0, x1, y1] of every face found, for the overlay. */
  readonly faceBoxes: readonly (readonly [number, number, number, number])[];
  /** Recogniser features of the chosen face (null when off, in landmarksOnly mode, or with no face). */
  readonly features: FeatureSuccess | FeatureFailure | null;
  /** The active custom-expression model's result (null without a model or without a face). */
  readonly recognition: RecognitionResult | null;
  /** The canonical network's seven expressions (null when it is off, not loaded, or no face). */
  readonly canonical: CanonicalResult | null;
  /**
   * The one expression of this frame (classify/decision.ts), from the set, the network or both:
   * what the characters show, takes record, the plot draws and the eval scores.
   */
  readonly expression: Expression;
  /** Calibrated, smoothed character channels (absent in landmarksOnly mode). */
  readonly rig: RigFrame | null;
  readonly timings: StageTimings;
}
