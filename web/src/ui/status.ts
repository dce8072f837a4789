/**
 * What the page tells the performer, derived from tracker, capture and tracking state. Pure, so
 * every state a person can meet is covered by a unit test.
 */
import type { CaptureErrorKind } from '../capture/camera';
import type { TrackerStatus } from '../inference/trackerClient';

export type PageState =
  | 'loading-model'
  | 'model-failed'
  | 'permission-denied'
  | 'no-camera'
  | 'capture-error'
  | 'idle'
  | 'no-face'
  | 'multiple-faces'
  | 'tracking';

export interface PageStatus {
  readonly state: PageState;
  readonly tone: 'info' | 'ok' | 'warn' | 'error';
  readonly message: string;
}

export interface StatusInputs {
  readonly tracker: TrackerStatus;
  readonly captureError: { kind: CaptureErrorKind; message: string } | null;
  readonly hasSource: boolean;
  readonly faceCount: number;
  readonly msSinceFace: number;
  readonly framesProcessed: number;
}

/** A face missing for this long (ms) is reported: shorter gaps are blinks of the tracker. */
export const NO_FACE_AFTER_MS = 700;

export function pageStatus(i: StatusInputs): PageStatus {
  if (i.tracker.kind === 'failed') {
    return { state: 'model-failed', tone: 'error', message: `The face tracker could not start: ${i.tracker.message}. Reload the page; if it persists, run npm run app again to reinstall the model files.` };
  }
  if (i.captureError) {
    const state: PageState = i.captureError.kind === 'permission-denied' ? 'permission-denied' : i.captureError.kind === 'no-camera' ? 'no-camera' : 'capture-error';
    return { state, tone: 'error', message: i.captureError.message };
  }
  if (i.tracker.kind === 'loading') return { state: 'loading-model', tone: 'info', message: 'Loading the face tracker…' };
  if (!i.hasSource) return { state: 'idle', tone: 'info', message: 'Press Start camera, or drop a video or image onto the page.' };
  if (i.faceCount > 1) {
    return { state: 'multiple-faces', tone: 'warn', message: `${i.faceCount} faces in view: tracking the one chosen in Settings → Face to track.` };
  }
  if (i.faceCount === 0 && (i.framesProcessed > 0 && i.msSinceFace > NO_FACE_AFTER_MS)) {
    return { state: 'no-face', tone: 'warn', message: 'No face in view. Face the camera in good light, about an arm\'s length away.' };
  }
  if (i.framesProcessed === 0) return { state: 'loading-model', tone: 'info', message: 'Waiting for the first frame…' };
  return { state: 'tracking', tone: 'ok', message: 'Tracking.' };
}
