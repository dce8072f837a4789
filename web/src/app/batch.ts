/**
 * Headless batch mode (`npm run analyze`): the same tracking worker and pipeline as the live page,
 * fed every decoded frame of a file in order, none dropped. The analyze command serves frames at
 * /__batch/next and collects results at /__batch/result (both same-origin, on 127.0.0.1).
 */
import { DEFAULT_SETTINGS } from '../state/settings';
import { TrackerClient } from '../inference/trackerClient';
import { toRecord } from '../inference/resultRecord';
import type { FeatureMode, FrameResult } from '../inference/frameResult';
import { CANONICAL_MODELS } from '../models/manifest';
import { userModelInfo, type CanonicalModelInfo, type UserCanonicalModel } from '../canonical/modelInfo';
import { trackerConfigFrom } from '../state/trackerConfig';
import { TakeBuilder } from '../takes/builder';
import { allCharacters } from '../takes/characters';
import { serializeTake } from '../takes/validate';

const status = document.getElementById('status')!;

interface FetchedFrame {
  index: number;
  timestampMs: number;
  source: ImageBitmapSource;
  /** A frame that only makes the landmarker lose the face (between independent stills): tracked, never recorded. */
  reset: boolean;
}

/** The next frame from the analyze command, or null at the end. */
async function fetchFrame(): Promise<FetchedFrame | null> {
  const res = await fetch('/__batch/next', { cache: 'no-store' });
  if (res.status === 204) return null;
  if (!res.ok) throw new Error(`frame server: HTTP ${res.status} ${await res.text()}`);
  const index = Number(res.headers.get('x-frame-index'));
  const timestampMs = Number(res.headers.get('x-timestamp-ms'));
  const reset = res.headers.get('x-frame-role') === 'reset';
  if (res.headers.get('x-frame-kind') === 'rgba') {
    const w = Number(res.headers.get('x-width'));
    const h = Number(res.headers.get('x-height'));
    return { index, timestampMs, reset, source: new ImageData(new Uint8ClampedArray(await res.arrayBuffer()), w, h) };
  }
  return { index, timestampMs, reset, source: await res.blob() };
}

/**
 * ?canonical=face-expression|fer|user: the canonical network run on every frame, each record with
 * its own frame's probabilities. 'user' is the model the analyze command serves, described as
 * GET /api/canonical-models lists it and checked as the app checks a listed model.
 */
async function canonicalFrom(params: URLSearchParams, cnn: boolean): Promise<CanonicalModelInfo | null> {
  const wanted = params.get('canonical') ?? (cnn ? 'face-expression' : 'off');
  if (cnn && wanted !== 'face-expression') throw new Error(`the cnn block is face-api's embedding: it needs canonical=face-expression, not ${wanted}`);
  if (wanted === 'off') return null;
  if (wanted === 'face-expression' || wanted === 'fer') return CANONICAL_MODELS[wanted];
  if (wanted !== 'user') throw new Error(`unknown canonical network "${wanted}"; use face-expression, fer, user or off`);
  const res = await fetch('/__batch/canonical-model', { cache: 'no-store' });
  if (!res.ok) throw new Error(`the user model's description: HTTP ${res.status} ${await res.text()}`);
  const info = userModelInfo((await res.json()) as UserCanonicalModel);
  if ('error' in info) throw new Error(info.error);
  return info;
}

/** The record of one frame, with the canonical network's answer when one runs (null: no face, no answer). */
function recordOf(index: number, result: FrameResult, network: CanonicalModelInfo | null) {
  const record = toRecord(index, result);
  if (!network) return record;
  const c = result.canonical;
  const round = (v: number) => Number(v.toFixed(6));
  return {
    ...record,
    canonical: c
      ? { network: network.id, labels: c.labels, probabilities: Array.from(c.probabilities, round), posterior: Array.from(c.posterior, round), label: c.label }
      : null,
  };
}

/**
 * ?take=1 (`npm run analyze -- <video> --take OUT.json`): the results also go into a take, posted
 * to /__batch/take at the end. ?character=[cutout:|mesh:]id names its character (default the first
 * cutout); ?name= its name and source label.
 */
function takeBuilderFrom(params: URLSearchParams): TakeBuilder | null {
  if (params.get('take') !== '1') return null;
  const known = allCharacters();
  const wanted = params.get('character');
  let character = known.find((c) => c.kind === 'cutout') ?? known[0];
  if (wanted) {
    const [kind, id] = wanted.includes(':') ? wanted.split(':', 2) : [null, wanted];
    const found = known.find((c) => c.id === id && (kind === null || c.kind === kind));
    if (!found) throw new Error(`unknown character "${wanted}"; choose one of ${known.map((c) => `${c.kind}:${c.id}`).join(', ')}`);
    character = found;
  }
  const name = params.get('name') || 'batch take';
  return new TakeBuilder({ name, source: { kind: 'file', label: name }, character: { kind: character.kind, id: character.id }, recognizer: null });
}

async function runBatch() {
  const tracker = new TrackerClient();
  const params = new URLSearchParams(location.search);
  const take = takeBuilderFrom(params);
  // ?records=0: no per-frame records (only --take was asked for); the posts still count progress.
  const records = params.get('records') !== '0';
  // ?features=geometry|all asks for the recogniser's feature blocks in every record.
  const requested = new URLSearchParams(location.search).get('features');
  const features: FeatureMode = requested === 'geometry' || requested === 'all' ? requested : 'off';
  // ?cnn=1 adds the cnn block: face-api's network on every frame, each record with its own frame's embedding.
  const cnn = features !== 'off' && new URLSearchParams(location.search).get('cnn') === '1';
  const network = await canonicalFrom(params, cnn);
  const config = trackerConfigFrom({ ...DEFAULT_SETTINGS, maxFaces: 2, canonicalModel: 'off' }, features);
  await tracker.init({ ...config, canonical: network, canonicalEveryFrame: network !== null });
  let n = 0;
  // Fetch frame i+1 and post result i-1 while frame i is tracked: the worker never waits on I/O.
  let next = fetchFrame();
  let posting: Promise<unknown> = Promise.resolve();
  for (;;) {
    const frame = await next;
    if (!frame) break;
    next = fetchFrame();
    const result = await tracker.process(frame.source, frame.timestampMs, 'full');
    if (frame.reset) {
      // The next still starts afresh: the face was lost, and the smoothers start over.
      tracker.newSource();
      continue;
    }
    take?.push(result);
    const body = records ? JSON.stringify(recordOf(frame.index, result, network)) : '';
    // Results are posted in order: each post waits for the previous one.
    posting = posting.then(() => fetch('/__batch/result', { method: 'POST', body }));
    if (++n % 30 === 0) status.textContent = `processed ${n} frames`;
  }
  await posting;
  if (take) {
    const res = await fetch('/__batch/take', { method: 'POST', body: serializeTake(take.toTake()) });
    if (!res.ok) throw new Error(`writing the take: HTTP ${res.status} ${await res.text()}`);
  }
  await fetch('/__batch/done', { method: 'POST', body: JSON.stringify({ frames: n }) });
  tracker.dispose();
}

runBatch().catch(async (err) => {
  const message = err instanceof Error ? err.message : String(err);
  status.textContent = `failed: ${message}`;
  await fetch('/__batch/error', { method: 'POST', body: message });
});
