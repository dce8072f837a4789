/// <reference lib="webworker" />
/**
 * The canonical-expression worker: onnxruntime-web (WASM, one thread) on the face crops the
 * tracking worker sends, in parallel with the next frame's landmarks on the other core, so the
 * network's ~10 ms never lengthen a frame. One crop in flight; smoothing lives here.
 */
import { CanonicalStage } from './canonicalStage';
import { CANONICAL_LABELS } from './labels';
import { initialCanonicalSmoother, smoothCanonical } from './smoothing';
import type { CanonicalReply, CanonicalStatusMessage, CropMessage, ToCanonicalWorker } from './protocol';

declare const self: DedicatedWorkerGlobalScope;

let stage: CanonicalStage | null = null;
let smoother = initialCanonicalSmoother();

const message = (err: unknown) => (err instanceof Error ? err.message : String(err));

self.onmessage = async (ev: MessageEvent<ToCanonicalWorker>) => {
  const msg = ev.data;
  if (msg.type !== 'init') return;
  const port = msg.port;
  const reply = (r: CanonicalReply) => port.postMessage(r);
  port.onmessage = async (e: MessageEvent<CropMessage>) => {
    const m = e.data;
    if (m.type === 'reset') {
      smoother = initialCanonicalSmoother();
      return;
    }
    if (!stage) return reply({ type: 'error', message: 'the canonical network is not loaded' });
    try {
      const t0 = performance.now();
      const p = await stage.classifyCrop(m.rgba, m.size);
      const [next, s] = smoothCanonical(smoother, p);
      smoother = next;
      reply({ type: 'result', result: { labels: CANONICAL_LABELS, probabilities: p, posterior: s.posterior, label: s.label }, inferMs: performance.now() - t0 });
    } catch (err) {
      reply({ type: 'error', message: message(err) });
    }
  };
  try {
    await stage?.dispose();
    stage = await CanonicalStage.create(msg.info, msg.wasmBaseUrl);
    smoother = initialCanonicalSmoother();
    self.postMessage({ type: 'canonical', ok: true, message: 'Canonical expressions ready.' } satisfies CanonicalStatusMessage);
  } catch (err) {
    self.postMessage({ type: 'canonical', ok: false, message: `Canonical expressions unavailable: ${message(err)}` } satisfies CanonicalStatusMessage);
  }
};
