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

async function runBatch() {
  const tracker = new TrackerClient();
  // ?features=geometry|all asks for the recogniser's feature blocks in every record.
  const requested = new URLSearchParams(location.search).get('features');
  const features: FeatureMode = requested === 'geometry' || requested === 'all' ? requested : 'off';
  await tracker.init(trackerConfigFrom({ ...DEFAULT_SETTINGS, maxFaces: 2, canonicalModel: 'off' }, features));
  let n = 0;
  // Fetch frame i+1 and post result i-1 while frame i is tracked: the worker never waits on I/O.
  let next = fetchFrame();
  let posting: Promise<unknown> = Promise.resolve();
  for (;;) {
    const frame = await next;
    if (!frame) break;
    next = fetchFrame();
    const result = await tracker.process(frame.source, frame.timestampMs, 'full');
    const body = JSON.stringify(toRecord(frame.index, result));
    // Results are posted in order: each post waits for the previous one.
    posting = posting.then(() => fetch('/__batch/result', { method: 'POST', body }));
    if (++n % 30 === 0) status.textContent = `processed ${n} frames`;
  }
  await posting;
  await fetch('/__batch/done', { method: 'POST', body: JSON.stringify({ frames: n }) });
  tracker.dispose();
}

runBatch().catch(async (err) => {
  const message = err instanceof Error ? err.message : String(err);
  status.textContent = `failed: ${message}`;
  await fetch('/__batch/error', { method: 'POST', body: message });
});
