/**
 * Browser client of the server's take routes (server/api/takes.py). Paths come from the generated
 * contract (api/schema.d.ts, `npm run gen:api`); bodies and whole takes use format.ts's types. Every
 * failure is an ApiError whose message is the server's own `detail` (it names the problem).
 */
import { apiUrl, errorFrom, unreachable } from '../api/client';
import { apiFetch } from '../api/session';
import type { components } from '../api/schema';
import type { ExpressionTrack, Take, TakeCharacterRef, TakeFrame, TakeRecognizerRef, TakeSource } from './format';
import { parseTake } from './validate';

export type TakeSummary = components['schemas']['TakeSummary'];

/** The body of `create`. */
export interface TakeCreateBody {
  readonly name: string;
  readonly source: TakeSource;
  readonly fps?: number;
  readonly character: TakeCharacterRef;
  readonly recognizer: TakeRecognizerRef | null;
}

/** The body of `finish`: what TakeBuilder measured, and the live track. */
export interface TakeFinishBody {
  readonly track: ExpressionTrack;
  readonly durationMs: number;
  readonly fps: number;
}

type Method = 'GET' | 'POST' | 'PUT' | 'PATCH' | 'DELETE';

async function request(method: Method, url: string, what: string, body?: { json: unknown } | { raw: BodyInit; type: string }): Promise<Response> {
  const init: RequestInit = { method };
  if (body && 'json' in body) {
    init.headers = { 'content-type': 'application/json' };
    init.body = JSON.stringify(body.json);
  } else if (body) {
    init.headers = { 'content-type': body.type };
    init.body = body.raw;
  }
  let res: Response;
  try {
    res = await apiFetch(url, init);
  } catch (err) {
    throw unreachable(what, err);
  }
  if (!res.ok) throw await errorFrom(res, what);
  return res;
}

const json = async <T>(res: Promise<Response>): Promise<T> => (await (await res).json()) as T;

export const takesApi = {
  /** Every take, newest first (interrupted recordings come back as "recovered"). */
  list: () => json<TakeSummary[]>(request('GET', apiUrl('/takes'), 'Listing takes')),
  /** The whole take, checked with the same rules as an imported file. */
  get: async (takeId: number): Promise<Take> => {
    const res = await request('GET', apiUrl('/takes/{takeId}', { takeId }), 'Loading the take');
    return parseTake(await res.text());
  },
  /** Start a take (status "recording"); frames follow with appendFrames. */
  create: (body: TakeCreateBody) => json<TakeSummary>(request('POST', apiUrl('/takes'), 'Starting the take', { json: body })),
  /** Append the frames since the last append (TakeBuilder.drainChunk); durable when it resolves. */
  appendFrames: (takeId: number, frames: readonly TakeFrame[]) =>
    json<{ frameCount: number }>(request('POST', apiUrl('/takes/{takeId}/frames', { takeId }), 'Saving the recorded frames', { json: { frames } })),
  /** Close the recording with the measured fps and duration and the live track (status "ready"). */
  finish: (takeId: number, body: TakeFinishBody) =>
    json<TakeSummary>(request('POST', apiUrl('/takes/{takeId}/finish', { takeId }), 'Finishing the take', { json: body })),
  /** Rename, and/or store an edited or accepted re-decoded track. */
  update: (takeId: number, body: { readonly name?: string; readonly track?: ExpressionTrack }) =>
    json<TakeSummary>(request('PATCH', apiUrl('/takes/{takeId}', { takeId }), body.track ? 'Saving the track' : 'Renaming the take', { json: body })),
  rename: (takeId: number, name: string) => takesApi.update(takeId, { name }),
  remove: async (takeId: number): Promise<void> => {
    await request('DELETE', apiUrl('/takes/{takeId}', { takeId }), 'Deleting the take');
  },
  /** A take file's text as is: the server validates it and says what is wrong; nothing is stored then. */
  importTake: (fileText: string) =>
    json<TakeSummary>(request('POST', apiUrl('/takes/import'), 'Importing the take', { raw: fileText, type: 'application/json' })),
  /** Keep the source video alongside the take (its own MIME type, e.g. video/webm). */
  putVideo: (takeId: number, video: Blob) =>
    json<TakeSummary>(request('PUT', apiUrl('/takes/{takeId}/video', { takeId }), 'Saving the video', { raw: video, type: video.type || 'video/webm' })),
  videoUrl: (takeId: number) => apiUrl('/takes/{takeId}/video', { takeId }),
  /** The take file as a download (Content-Disposition), the same bytes the browser would export. */
  exportUrl: (takeId: number) => apiUrl('/takes/{takeId}/export.json', { takeId }),
};
