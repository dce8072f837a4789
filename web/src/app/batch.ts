/**
 * Headless batch mode (`npm run analyze`): the same tracking worker and pipeline as the live page,
 * fed every decoded frame of a file in order, none dropped. The analyze command serves frames at
 * /__batch/next and collects results at /__batch/result (both same-origin, on 127.0.0.1).
 */
import { DEFAULT_SETTINGS } from '../state/settings';
import { TrackerClient } from '../inference/trackerClient';
import { toRecord } from '../inference/resultRecord';
import type { FeatureMode } from '../inference/frameResult';
import { trackerConfigFrom } from './liveSession';
import { TakeBuilder } from '../takes/builder';
import { allCharacters } from '../takes/characters';
import { serializeTake } from '../takes/validate';

const status = document.getElementById('status')!;

interface FetchedFrame {
  index: number;
  timestampMs: number;
  source: ImageBitmapSource;
}

/** The next frame from the analyze command, or null at the end. */
async function fetchFrame(): Promise<FetchedFrame | null> {
  const res = await fetch('/__batch/next', { cache: 'no-store' });
  if (res.status === 204) return null;
  if (!res.ok) throw new Error(`frame server: HTTP ${res.status} ${await res.text()}`);
  const index = Number(res.headers.get('x-frame-index'));
  const timestampMs = Number(res.headers.get('x-timestamp-ms'));
  if (res.headers.get('x-frame-kind') === 'rgba') {
    const w = Number(res.headers.get('x-width'));
    const h = Number(res.headers.get('x-height'));
    return { index, timestampMs, source: new ImageData(new Uint8ClampedArray(await res.arrayBuffer()), w, h) };
  }
  return { index, timestampMs, source: await res.blob() };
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
  const config = trackerConfigFrom({ ...DEFAULT_SETTINGS, maxFaces: 2, canonicalModel: cnn ? 'face-expression' : 'off' }, features);
  await tracker.init({ ...config, canonicalEveryFrame: cnn });
  let n = 0;
  // Fetch frame i+1 and post result i-1 while frame i is tracked: the worker never waits on I/O.
  let next = fetchFrame();
  let posting: Promise<unknown> = Promise.resolve();
  for (;;) {
    const frame = await next;
    if (!frame) break;
    next = fetchFrame();
    const result = await tracker.process(frame.source, frame.timestampMs, 'full');
    take?.push(result);
    const body = records ? JSON.stringify(toRecord(frame.index, result)) : '';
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
