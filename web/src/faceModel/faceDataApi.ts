/**
 * The server's face-data routes (server/api/face_data.py) through the typed API client: consenting
 * performers, capture sessions, frame uploads, a session's mean neutral, and deletion.
 */
import { apiUrl, call } from '../api/client';
import type { components } from '../api/schema';

type Schemas = components['schemas'];
export type FacePerformer = Schemas['FacePerformerPublic'];
export type FaceSession = Schemas['FaceSessionPublic'];
export type FaceFrame = Schemas['FaceFrame'];
export type FaceFramesResult = Schemas['FaceFramesResult'];
export type FaceNeutral = Schemas['FaceNeutral'];

/** The server takes at most this many frames per upload (server/face_data.py MAX_FRAMES_PER_UPLOAD). */
export const MAX_FRAMES_PER_UPLOAD = 600;

export const faceDataApi = {
  listPerformers: () => call<FacePerformer[]>('GET', apiUrl('/face-data/performers'), 'Listing recorded face data'),
  createPerformer: (name: string, consentText: string) =>
    call<FacePerformer>('POST', apiUrl('/face-data/performers'), 'Registering the performer', { name, consent: true, consentText } satisfies Schemas['FacePerformerCreate']),
  deletePerformer: (performerId: number) =>
    call<void>('DELETE', apiUrl('/face-data/performers/{performerId}', { performerId }), 'Deleting the performer and all their face data'),
  createSession: (performerId: number) =>
    call<FaceSession>('POST', apiUrl('/face-data/performers/{performerId}/sessions', { performerId }), 'Starting a capture session'),
  deleteSession: (sessionId: number) =>
    call<void>('DELETE', apiUrl('/face-data/sessions/{sessionId}', { sessionId }), 'Deleting the capture session'),
  /** Frames of one expression; split into uploads of at most MAX_FRAMES_PER_UPLOAD. */
  async uploadFrames(sessionId: number, expression: string, frames: readonly FaceFrame[]): Promise<FaceFramesResult | null> {
    let last: FaceFramesResult | null = null;
    for (let i = 0; i < frames.length; i += MAX_FRAMES_PER_UPLOAD) {
      const body: Schemas['FaceFramesUpload'] = { expression, frames: frames.slice(i, i + MAX_FRAMES_PER_UPLOAD) };
      last = await call<FaceFramesResult>('POST', apiUrl('/face-data/sessions/{sessionId}/frames', { sessionId }), `Uploading "${expression}"`, body);
    }
    return last;
  },
  getNeutral: (sessionId: number) =>
    call<FaceNeutral>('GET', apiUrl('/face-data/sessions/{sessionId}/neutral', { sessionId }), 'Reading the recorded neutral'),
};
