/**
 * "Record face data": the guided steps and the per-frame conversion of tracked frames into the
 * server's upload rows (canonical vertices with rigid motion removed + the 52 blendshapes).
 * Frames without a face, without the transformation matrix, or whose fit fails the capture's
 * checks (a glitch, a profile view) are counted and left out, never uploaded. No DOM.
 */
import { CaptureError, canonicalSpaceVertices } from './capture';
import type { FaceFrame } from './faceDataApi';

export interface GuidedStep {
  /** Stored expression name ('neutral' frames are the session's identity). */
  readonly expression: string;
  /** What the performer is asked to do. */
  readonly prompt: string;
  readonly seconds: number;
  /** Usable frames the step holds on for on a slow machine (up to MAX_STEP_STRETCH × seconds). */
  readonly minFrames: number;
}

/** How much longer than asked a step may run to collect its minFrames. */
export const MAX_STEP_STRETCH = 5;

/**
 * A step ends after its seconds once it has its frames, or after MAX_STEP_STRETCH × its seconds
 * whatever it has: a machine that tracks few frames a second records a little longer instead of
 * storing a thin session.
 */
export function stepDone(step: GuidedStep, elapsedMs: number, frames: number): boolean {
  if (elapsedMs < step.seconds * 1000) return false;
  return frames >= step.minFrames || elapsedMs >= MAX_STEP_STRETCH * step.seconds * 1000;
}

/** Neutral first (3 s), then the expressions (2 s each). */
export const GUIDED_STEPS: readonly GuidedStep[] = [
  { expression: 'neutral', prompt: 'Relax your face and look straight at the camera', seconds: 3, minFrames: 20 },
  { expression: 'jaw open', prompt: 'Open your jaw wide', seconds: 2, minFrames: 5 },
  { expression: 'smile', prompt: 'Smile broadly', seconds: 2, minFrames: 5 },
  { expression: 'pucker', prompt: 'Pucker your lips (a kiss)', seconds: 2, minFrames: 5 },
  { expression: 'brows up', prompt: 'Raise your eyebrows', seconds: 2, minFrames: 5 },
  { expression: 'frown', prompt: 'Frown: pull your brows down and together', seconds: 2, minFrames: 5 },
  { expression: 'mouth left', prompt: 'Push your mouth to your left', seconds: 2, minFrames: 5 },
  { expression: 'mouth right', prompt: 'Push your mouth to your right', seconds: 2, minFrames: 5 },
  { expression: 'eyes closed', prompt: 'Close your eyes gently', seconds: 2, minFrames: 5 },
];

/** Countdown before each step, seconds. */
export const COUNTDOWN_SECONDS = 2;

/** What a tracked frame carries that a capture needs (a subset of FrameResult). */
export interface TrackedFrame {
  readonly landmarks: Float32Array | null;
  readonly blendshapes: Float32Array | null;
  readonly transformMatrix: Float32Array | null;
  readonly sourceWidthPx: number;
  readonly sourceHeightPx: number;
}

/** Frames of one step, converted as they arrive. */
export class StepCollector {
  readonly frames: FaceFrame[] = [];
  /** Frames with no face in view. */
  noFace = 0;
  /** Frames whose conversion failed or whose fit was not usable, with the last reason. */
  rejected = 0;
  lastReason: string | null = null;

  constructor(private readonly canonical: ArrayLike<number>) {}

  add(f: TrackedFrame): void {
    if (!f.landmarks || !f.blendshapes) {
      this.noFace++;
      return;
    }
    if (!f.transformMatrix) {
      this.rejected++;
      this.lastReason = 'the tracker gave no facial transformation matrix';
      return;
    }
    try {
      const r = canonicalSpaceVertices({ landmarks: f.landmarks, transformMatrix: f.transformMatrix, widthPx: f.sourceWidthPx, heightPx: f.sourceHeightPx }, this.canonical);
      if (!r.usable) {
        this.rejected++;
        this.lastReason = `the face fit was off (${r.stableRmsCm.toFixed(2)} cm, ${r.matrixAngleDeg.toFixed(0)}°): face the camera`;
        return;
      }
      this.frames.push({ vertices: Array.from(r.vertices), blendshapes: Array.from(f.blendshapes) });
    } catch (err) {
      this.rejected++;
      this.lastReason = err instanceof CaptureError ? err.message : String(err);
    }
  }

  /** One line for the performer. */
  summary(): string {
    const parts = [`${this.frames.length} frames`];
    if (this.noFace) parts.push(`${this.noFace} without a face`);
    if (this.rejected) parts.push(`${this.rejected} left out (${this.lastReason})`);
    return parts.join(', ');
  }
}

/** The consent wording shown, agreed to and stored with the performer (versioned by its text). */
export const CONSENT_TEXT =
  'I agree that Mimic stores my face data on this computer\'s Mimic server (its data folder): for every recorded frame, ' +
  'the 468 points of my face mesh in a head-centred frame (no images, no video) and 52 expression scores, under the ' +
  'name I give, to train and test the semantic face model. Nothing is sent anywhere else. I can delete any session, or ' +
  'all my data and this consent record, at any time from the "Record face data" panel.';
