/**
 * Typed client of Mimic's server API. Paths and bodies come from the generated contract
 * (schema.d.ts, `npm run gen:api`), so a server change that breaks the client breaks `tsc`.
 * Every failure becomes an ApiError whose message is the server's own `detail` (it names the problem).
 */
import type { components, paths } from './schema';
import { apiFetch } from './session';

type Schemas = components['schemas'];
export type ExpressionSetSummary = Schemas['ExpressionSetSummary'];
export type ExpressionSet = Schemas['ExpressionSetPublic'];
export type Expression = Schemas['ExpressionPublic'];
export type RecordingData = Schemas['RecordingData'];
export type RecordingFrame = Schemas['Frame'];
export type Recording = Schemas['RecordingPublic'];
export type TrainingJob = Schemas['TrainingJobPublic'];
export type ModelInfo = Schemas['ModelPublic'];
export type ModelDocument = Schemas['ExpressionModelDocument'];
export type SetExport = Schemas['ExpressionSetExport'];
export type CanonicalModelList = Schemas['CanonicalModelList'];
export type CharacterLabels = Schemas['CharacterLabelsDocument'];
export type CharacterLabelsUpdate = Schemas['CharacterLabelsUpdate'];

export class ApiError extends Error {
  constructor(
    readonly status: number,
    message: string,
  ) {
    super(message);
    this.name = 'ApiError';
  }
}

type Method = 'GET' | 'POST' | 'PUT' | 'PATCH' | 'DELETE';
type ApiPath = keyof paths;

/** "/sets/{setId}" + {setId: 3} → "/api/sets/3". */
export function apiUrl(path: ApiPath, params: Record<string, string | number> = {}, query: Record<string, string | number | undefined> = {}): string {
  const filled = path.replace(/\{(\w+)\}/g, (_, name: string) => {
    if (!(name in params)) throw new Error(`missing path parameter ${name} for ${path}`);
    return encodeURIComponent(String(params[name]));
  });
  const q = Object.entries(query).filter(([, v]) => v !== undefined);
  return `/api${filled}${q.length ? `?${new URLSearchParams(q.map(([k, v]) => [k, String(v)]))}` : ''}`;
}

/** The server's words for a failed response, or a plain description when the body is not ours. */
export async function errorFrom(res: Response, what: string): Promise<ApiError> {
  let detail = `${res.status} ${res.statusText}`.trim();
  try {
    const body = (await res.json()) as { detail?: unknown };
    if (typeof body.detail === 'string') detail = body.detail;
  } catch {
    // Not JSON (a proxy page, an empty body): the status line is all there is.
  }
  return new ApiError(res.status, `${what} failed: ${detail}`);
}

/** The request never reached the server (it is not running, or the page lost the network). */
export function unreachable(what: string, err: unknown): ApiError {
  return new ApiError(0, `${what} failed: the Mimic server is not reachable (${err instanceof Error ? err.message : String(err)}); is \`npm run app\` running?`);
}

export async function call<T>(method: Method, url: string, what: string, body?: unknown): Promise<T> {
  let res: Response;
  try {
    res = await apiFetch(url, {
      method,
      headers: body === undefined ? {} : { 'content-type': 'application/json' },
      body: body === undefined ? undefined : typeof body === 'string' ? body : JSON.stringify(body),
    });
  } catch (err) {
    throw unreachable(what, err);
  }
  if (!res.ok) throw await errorFrom(res, what);
  if (res.status === 204) return undefined as T;
  return (await res.json()) as T;
}

export const api = {
  listSets: () => call<ExpressionSetSummary[]>('GET', apiUrl('/sets'), 'Listing expression sets'),
  getSet: (setId: number) => call<ExpressionSet>('GET', apiUrl('/sets/{setId}', { setId }), 'Loading the expression set'),
  createSet: (body: Schemas['ExpressionSetCreate']) => call<ExpressionSet>('POST', apiUrl('/sets'), 'Creating the set', body),
  renameSet: (setId: number, name: string) =>
    call<ExpressionSet>('PATCH', apiUrl('/sets/{setId}', { setId }), 'Renaming the set', { name } satisfies Schemas['ExpressionSetUpdate']),
  deleteSet: (setId: number) => call<void>('DELETE', apiUrl('/sets/{setId}', { setId }), 'Deleting the set'),
  addExpression: (setId: number, name: string) =>
    call<Expression>('POST', apiUrl('/sets/{setId}/expressions', { setId }), `Adding "${name}"`, { name } satisfies Schemas['ExpressionCreate']),
  renameExpression: (expressionId: number, name: string) =>
    call<Expression>('PATCH', apiUrl('/expressions/{expressionId}', { expressionId }), 'Renaming the expression', { name } satisfies Schemas['ExpressionUpdate']),
  deleteExpression: (expressionId: number) =>
    call<void>('DELETE', apiUrl('/expressions/{expressionId}', { expressionId }), 'Deleting the expression'),
  listRecordings: (expressionId: number) =>
    call<Recording[]>('GET', apiUrl('/expressions/{expressionId}/recordings', { expressionId }), 'Listing recordings'),
  addRecording: (expressionId: number, data: RecordingData) =>
    call<Recording>('POST', apiUrl('/expressions/{expressionId}/recordings', { expressionId }), 'Saving the recording', data),
  replaceRecording: (recordingId: number, data: RecordingData) =>
    call<Recording>('PUT', apiUrl('/recordings/{recordingId}', { recordingId }), 'Replacing the recording', data),
  getRecordingFrames: (recordingId: number) =>
    call<RecordingData>('GET', apiUrl('/recordings/{recordingId}/frames', { recordingId }), 'Reading the recording'),
  deleteRecording: (recordingId: number) =>
    call<void>('DELETE', apiUrl('/recordings/{recordingId}', { recordingId }), 'Deleting the recording'),
  startTraining: (setId: number, seed = 0) =>
    call<TrainingJob>('POST', apiUrl('/sets/{setId}/jobs', { setId }), 'Starting training', { seed } satisfies Schemas['TrainingJobCreate']),
  getJob: (jobId: number) => call<TrainingJob>('GET', apiUrl('/jobs/{jobId}', { jobId }), 'Reading the training job'),
  getModel: (modelId: number) => call<ModelInfo>('GET', apiUrl('/models/{modelId}', { modelId }), 'Reading the model'),
  getModelDocument: (modelId: number) =>
    call<ModelDocument>('GET', apiUrl('/models/{modelId}/document', { modelId }), 'Loading the trained model'),
  exportSet: (setId: number) => call<SetExport>('GET', apiUrl('/sets/{setId}/export', { setId }), 'Exporting the set'),
  /** The file's text goes as is: the server validates it and says what is wrong. */
  importSet: (fileText: string, name?: string) =>
    call<ExpressionSet>('POST', apiUrl('/sets/import', {}, { name }), 'Importing the set', fileText),
  jobEventsUrl: (jobId: number) => apiUrl('/jobs/{jobId}/events', { jobId }),
  /** User-trained canonical networks in the data folder, and the files that cannot be used. */
  listCanonicalModels: () => call<CanonicalModelList>('GET', apiUrl('/canonical-models'), 'Listing canonical models'),
  /** The user's relabels of a character's expression database (empty before the first save). */
  getCharacterLabels: (character: string) =>
    call<CharacterLabels>('GET', apiUrl('/characters/{character}/labels', { character }), 'Loading the stored relabels'),
  putCharacterLabels: (character: string, body: CharacterLabelsUpdate) =>
    call<CharacterLabels>('PUT', apiUrl('/characters/{character}/labels', { character }), 'Saving the relabels', body),
};

const FINAL_STATUSES: readonly TrainingJob['status'][] = ['succeeded', 'failed'];

/**
 * Follow a training job until it ends: Server-Sent Events when available (progress as it happens),
 * falling back to polling if the stream breaks. Resolves with the final job.
 */
export function followJob(job: TrainingJob, onUpdate: (j: TrainingJob) => void): Promise<TrainingJob> {
  if (FINAL_STATUSES.includes(job.status)) return Promise.resolve(job);
  return new Promise((resolve, reject) => {
    let settled = false;
    const finish = (j: TrainingJob) => {
      if (settled) return;
      settled = true;
      source?.close();
      resolve(j);
    };
    const poll = async () => {
      try {
        for (;;) {
          const j = await api.getJob(job.id);
          onUpdate(j);
          if (FINAL_STATUSES.includes(j.status)) return finish(j);
          await new Promise((r) => setTimeout(r, 500));
        }
      } catch (err) {
        if (!settled) {
          settled = true;
          reject(err);
        }
      }
    };
    const source = typeof EventSource === 'undefined' ? null : new EventSource(api.jobEventsUrl(job.id));
    if (!source) {
      void poll();
      return;
    }
    source.onmessage = (ev) => {
      const j = JSON.parse(ev.data as string) as TrainingJob;
      onUpdate(j);
      if (FINAL_STATUSES.includes(j.status)) finish(j);
    };
    // The server closes the stream after the final state; any other error → poll instead.
    source.onerror = () => {
      source.close();
      if (!settled) void poll();
    };
  });
}
