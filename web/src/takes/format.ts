/**
 * The take: a recorded performance as per-frame results (not a screen recording), so it can be
 * replayed on any character, re-recognised with a newer model and exported. This file is the one
 * definition of the format (schema version 1); server/takes.py validates the same shape and
 * tests/vectors/take_*.json pin it between the two.
 *
 * Conventions
 * - Times are milliseconds from the take's first frame (`tMs`, first frame 0, strictly increasing).
 * - Per-frame arrays are plain JSON number arrays, rounded (see TAKE_DECIMALS) to keep files small.
 * - `rig` is the RigFrame characters render from, minus its two bulky fields: characters get
 *   `landmarksScreen` back from `landmarks` (mirrored as the rig says) and `blendshapes` from the
 *   calibrated 52 in `rigBlendshapes`.
 * - The expression track is a list of non-overlapping segments that covers [0, durationMs]; the
 *   per-frame `label` is what the recogniser decided live, the track is what the user kept/edited.
 */

import type { RigFrame } from '../rig/rigFrame';

export const TAKE_FORMAT = 'mimic-take';
export const TAKE_SCHEMA_VERSION = 1;
/** Decimal places kept for per-frame numbers in the JSON (landmarks are normalised image coordinates). */
export const TAKE_DECIMALS = 5;

export type TakeSourceKind = 'camera' | 'file';

export interface TakeSource {
  readonly kind: TakeSourceKind;
  /** Camera label or file name, for the list. */
  readonly label: string;
  readonly widthPx: number;
  readonly heightPx: number;
}

/** The character the take was recorded with (replay may use any other). */
export interface TakeCharacterRef {
  readonly kind: 'cutout' | 'mesh';
  readonly id: string;
}

/** The custom-expression set and model that produced the live labels, when one was active. */
export interface TakeRecognizerRef {
  readonly setId: number | null;
  readonly modelId: number | null;
  readonly setName: string | null;
  /** The model's labels, neutral first; `frames[i].posterior` is in this order. */
  readonly labels: readonly string[];
  /** Feature blocks the model read, e.g. ["eq5", "mesh", "blendshapes"]. */
  readonly blocks: readonly string[];
}

/** RigFrame's scalar channels (see characters/types.ts), without its time, landmarksScreen and blendshapes. */
export type TakeRig = Omit<RigFrame, 'timestampMs' | 'landmarksScreen' | 'blendshapes'>;

export interface TakeHeadPose {
  readonly yawRad: number;
  readonly pitchRad: number;
  readonly rollRad: number;
  readonly translationCm: readonly [number, number, number];
}

export interface TakeFrame {
  /** ms from the take's first frame. */
  readonly tMs: number;
  /** A face was tracked; when false every per-face field below is null. */
  readonly face: boolean;
  /** 478 × (x, y, z) normalised image coordinates, unmirrored (FrameResult.landmarks). */
  readonly landmarks: readonly number[] | null;
  /** 52 raw blendshape scores, BLENDSHAPE_NAMES order (FrameResult.blendshapes). */
  readonly blendshapes: readonly number[] | null;
  /** 52 rest-calibrated blendshapes the characters used (RigFrame.blendshapes), same order. */
  readonly rigBlendshapes: readonly number[] | null;
  /** 4×4 column-major facial transformation matrix. */
  readonly matrix: readonly number[] | null;
  readonly headPose: TakeHeadPose | null;
  readonly rig: TakeRig | null;
  /**
   * Geometric feature blocks by name (eq5, mesh, blendshapes) when they were computed; HoG/LBP are
   * not kept (too large): re-decoding a model that reads them needs the take's video.
   */
  readonly features: Readonly<Record<string, readonly number[]>> | null;
  /**
   * The posterior the live expression was decided from (classify/decision.ts: the set's, or its
   * blend with the network for a calibration set), in `recognizer.labels` order; null without a
   * model or a face.
   */
  readonly posterior: readonly number[] | null;
  /** The live expression the set decided (held on a frame it could not decide), or null. */
  readonly label: string | null;
  /**
   * The canonical network's smoothed label and 7 probabilities (CANONICAL_LABELS order), when it
   * ran; while the network decided the expression, the label as decided (the label the face showed
   * at "Set rest pose" is recorded as neutral).
   */
  readonly canonical: { readonly label: string; readonly probabilities: readonly number[] } | null;
}

export interface TrackSegment {
  readonly startMs: number;
  readonly endMs: number;
  readonly label: string;
}

/** The expression track: segments covering [0, durationMs] without gaps or overlaps, in time order. */
export interface ExpressionTrack {
  readonly labels: readonly string[];
  readonly segments: readonly TrackSegment[];
  /** 'live' = as recognised while recording, 'edited' = changed by hand, 'redecoded' = from a newer model. */
  readonly origin: 'live' | 'edited' | 'redecoded';
  /** The model that produced it (null for live takes without a model, or edits of such). */
  readonly modelId: number | null;
}

export interface TakeVideoRef {
  /** MIME type of the kept source video (e.g. "video/webm"). */
  readonly mime: string;
  readonly sizeBytes: number;
}

export interface Take {
  readonly format: typeof TAKE_FORMAT;
  readonly schemaVersion: typeof TAKE_SCHEMA_VERSION;
  /** Server id once stored (null for an unsaved or imported-but-not-stored take). */
  readonly id: number | null;
  readonly name: string;
  /** ISO 8601. */
  readonly createdAt: string;
  readonly source: TakeSource;
  /** Median frame rate of the recording (frames / s). */
  readonly fps: number;
  readonly durationMs: number;
  readonly character: TakeCharacterRef;
  readonly recognizer: TakeRecognizerRef | null;
  readonly frames: readonly TakeFrame[];
  readonly track: ExpressionTrack;
  /** Present when the source video was kept alongside (stored separately, not inside the JSON). */
  readonly video: TakeVideoRef | null;
}
