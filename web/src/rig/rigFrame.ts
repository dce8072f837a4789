/**
 * The contract between tracking and characters. Tracking produces one RigFrame per tracked frame
 * (rig/rig.ts: calibrated against the rest pose and smoothed); every character renders from it and
 * from nothing else, so any character can be driven live, from a take or from a test.
 *
 * Screen conventions: characters act as a mirror of the performer. "Screen-left/right" are as seen
 * on the page; the performer's own right eye appears on screen-right, as in a mirror.
 */
import type { BlendshapeName } from '../geometry/blendshapes';
import type { RetargetPose } from './retargetPose';

export interface RigFrame {
  /** Source frame time, milliseconds, strictly increasing within a session. */
  readonly timestampMs: number;
  /** False when no face was tracked in this frame: characters hold their last pose and idle. */
  readonly faceFound: boolean;
  /** Head offset from the rest pose in rest-face widths; +x = screen-right, +y = screen-up. */
  readonly headOffsetX: number;
  readonly headOffsetY: number;
  /** Apparent head size relative to the rest pose (1 = as at rest, 1.2 = 20 % closer). */
  readonly headScale: number;
  /** Head rotation relative to rest, radians. roll: + = counter-clockwise on screen; yaw: + = face turns to screen-right; pitch: + = chin up. */
  readonly headRollRad: number;
  readonly headYawRad: number;
  readonly headPitchRad: number;
  /** Eye openness per screen side: 0 = closed, 1 = open as at rest, up to 1.5 = wide. */
  readonly eyeOpenScreenLeft: number;
  readonly eyeOpenScreenRight: number;
  /** True while eye openness comes from the auto-blink generator (eyes not trackable). */
  readonly autoBlink: boolean;
  /** Gaze direction in [-1, 1]; +x = looking towards screen-right, +y = looking up. */
  readonly gazeX: number;
  readonly gazeY: number;
  /** Jaw opening in [0, 1] (0 = closed as at rest). */
  readonly jawOpen: number;
  /** Mouth shape channels in [0, 1]. */
  readonly mouthSmile: number;
  readonly mouthFrown: number;
  readonly mouthPucker: number;
  readonly mouthFunnel: number;
  readonly mouthStretch: number;
  /** Mouth shifted sideways in [-1, 1]; + = towards screen-right. */
  readonly mouthShiftX: number;
  /** Brow height per screen side in [-1, 1]: -1 = fully lowered (frown), 0 = rest, +1 = fully raised. */
  readonly browRaiseScreenLeft: number;
  readonly browRaiseScreenRight: number;
  /** All 52 blendshape scores after rest-pose calibration, clamped to [0, 1], by name. */
  readonly blendshapes: Readonly<Record<BlendshapeName, number>>;
  /**
   * The 478 tracked landmarks (x, y, z interleaved) in normalised image coordinates
   * (x, y in [0, 1] of the source frame, z in the same scale as x), already mirrored to screen
   * orientation; null when no face was tracked.
   */
  readonly landmarksScreen: Float32Array | null;
  /** Aspect ratio (width / height) of the source frame, to un-normalise landmarks. */
  readonly sourceAspect: number;
  /**
   * True when characters mirror the performer (the default). Screen-side channels already account
   * for it; characters that read the performer-sided `blendshapes` directly must swap sides with it.
   */
  readonly mirrored: boolean;
  /**
   * Perceptual retargeting's pose for one character (seed 001), when a retrieval mode is on and a
   * face was measured; absent in geometric mode. Other characters ignore it.
   */
  readonly retarget?: RetargetPose;
}
