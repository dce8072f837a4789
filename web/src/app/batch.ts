/**
 * Headless batch mode (`npm run analyze`): the same tracking worker and pipeline as the live page,
 * fed every decoded frame of a file in order, none dropped. The analyze command serves frames at
 * /__batch/next and collects results at /__batch/result (both same-origin, on 127.0.0.1).
 */
import { DEFAULT_SETTINGS } from '../state/settings';
import { TrackerClient } from '../inference/trackerClient';
import { toRecord } from '../inference/resultRecord';
import { trackerConfigFrom } from './liveSession';

const status = document.getElementById('status')!;

async function runBatch() {
  const tracker = new TrackerClient();
  await tracker.init(trackerConfigFrom({ ...DEFAULT_SETTINGS, maxFaces: 2 }));
  let n = 0;
  for (;;) {
    const res = await fetch('/__batch/next', { cache: 'no-store' });
    if (res.status === 204) break;
    if (!res.ok) throw new Error(`frame server: HTTP ${res.status} ${await res.text()}`);
    const index = Number(res.headers.get('x-frame-index'));
    const timestampMs = Number(res.headers.get('x-timestamp-ms'));
    const kind = res.headers.get('x-frame-kind');
    let source: ImageBitmapSource;
    if (kind === 'rgba') {
      const w = Number(res.headers.get('x-width'));
      const h = Number(res.headers.get('x-height'));
      source = new ImageData(new Uint8ClampedArray(await res.arrayBuffer()), w, h);
    } else {
      source = await res.blob();
    }
    const result = await tracker.process(source, timestampMs, 'full');
    await fetch('/__batch/result', { method: 'POST', body: JSON.stringify(toRecord(index, result)) });
    status.textContent = `processed ${++n} frames`;
  }
  await fetch('/__batch/done', { method: 'POST', body: JSON.stringify({ frames: n }) });
  tracker.dispose();
}

runBatch().catch(async (err) => {
  const message = err instanceof Error ? err.message : String(err);
  status.textContent = `failed: ${message}`;
  await fetch('/__batch/error', { method: 'POST', body: message });
});
