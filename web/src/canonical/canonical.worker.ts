/// <reference lib="webworker" />
/**
 * The canonical-expression worker: onnxruntime-web (WASM, one thread) on the face crops the
 * tracking worker sends, in parallel with the next frame's landmarks on the other core, so the
 * network's run never lengthens a frame. One crop in flight; smoothing lives here. A crop that
 * arrives while the model loads waits for it (batch mode sends its first crop at once).
 */
import { CanonicalStage } from './canonicalStage';
import { SharedExpressionStage } from './sharedExpression';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { initialCanonicalSmoother, smoothCanonical } from './smoothing';
import type { CanonicalReply, CanonicalStatusMessage, CropMessage, ToCanonicalWorker } from './protocol';

declare const self: DedicatedWorkerGlobalScope;

let smoother = initialCanonicalSmoother();

const message = (err: unknown) => (err instanceof Error ? err.message : String(err));

self.onmessage = async (ev: MessageEvent<ToCanonicalWorker>) => {
  const msg = ev.data;
  if (msg.type !== 'init') return;
  const port = msg.port;
  let loadError = '';
  const ready: Promise<CanonicalStage | null> = CanonicalStage.create(msg.info, msg.wasmBaseUrl).then(
    (stage) => {
      smoother = initialCanonicalSmoother();
      self.postMessage({ type: 'canonical', ok: true, message: 'Canonical expressions ready.' } satisfies CanonicalStatusMessage);
      return stage;
    },
    (err) => {
      loadError = message(err);
      self.postMessage({ type: 'canonical', ok: false, message: `Canonical expressions unavailable: ${loadError}` } satisfies CanonicalStatusMessage);
      return null;
    },
  );
  // The shared expression network loads after the canonical one (it needs ort set up) and is optional.
  const shared: Promise<SharedExpressionStage | null> = ready.then((stage) => {
    if (!stage || !msg.sharedExpressionUrl) return null;
    return SharedExpressionStage.create(msg.sharedExpressionUrl).then(
      (s) => {
        self.postMessage({ type: 'sharedExpression', ok: true, message: 'Shared expression network ready.' } satisfies CanonicalStatusMessage);
        return s;
      },
      (err) => {
        self.postMessage({ type: 'sharedExpression', ok: false, message: `Perceptual retargeting uses geometry only: ${message(err)}` } satisfies CanonicalStatusMessage);
        return null;
      },
    );
  });
  port.onmessage = async (e: MessageEvent<CropMessage>) => {
    const m = e.data;
    if (m.type === 'reset') {
      smoother = initialCanonicalSmoother();
      return;
    }
    const stage = await ready;
    if (!stage) return port.postMessage({ type: 'error', message: `the canonical network is not loaded (${loadError})` } satisfies CanonicalReply);
    try {
      const t0 = performance.now();
      const { probabilities: p, features } = await stage.classifyCrop({ data: m.pixels, size: m.size, channels: m.channels });
      const [next, s] = smoothCanonical(smoother, p);
      smoother = next;
      const result = { labels: CANONICAL_LABELS, probabilities: p, posterior: s.posterior, label: s.label };
      const head = features && m.expression ? await shared : null;
      const t1 = performance.now();
      const expression = head && features ? await head.fc6(features) : null;
      const expressionMs = expression ? performance.now() - t1 : undefined;
      const transfer = [features?.buffer, expression?.buffer].filter((b): b is ArrayBuffer => b instanceof ArrayBuffer);
      port.postMessage({ type: 'result', result, features, expression, inferMs: performance.now() - t0, ...(expressionMs === undefined ? {} : { expressionMs }) } satisfies CanonicalReply, transfer);
    } catch (err) {
      port.postMessage({ type: 'error', message: message(err) } satisfies CanonicalReply);
    }
  };
};
