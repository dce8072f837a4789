/// <reference lib="webworker" />
/**
 * The tracking worker: owns the landmarker and the pipeline state; one frame in flight (the main
 * thread sends the next frame only after this one's result). Every frame image is closed on every path.
 */
import { makeCrop } from '../features/crop';
import { createMediaPipeLandmarker } from './landmarker';
import { INITIAL_PIPELINE_STATE, clearRestPose, imageSize, processFrame, setRecognizerModel, setRestPose, startNewSource, type CropMaker, type LandmarkSource, type PipelineState } from './pipeline';
import type { FromWorker, ToWorker, TrackerConfig } from './protocol';
import { CanonicalCropper } from '../canonical/cropper';
import type { CanonicalReply, CropMessage } from '../canonical/protocol';
import type { CanonicalResult, FrameResult } from './frameResult';

declare const self: DedicatedWorkerGlobalScope;

// MediaPipe's WASM writes its informational log lines (glog "I…", "INFO: …") to stderr, which
// Emscripten maps to console.error. Route them to their real level so that real errors stand out.
const consoleError = console.error.bind(console);
console.error = (...args: unknown[]) => {
  const first = typeof args[0] === 'string' ? args[0] : '';
  if (/^(INFO:|I\d{4} )/.test(first)) console.debug(...args);
  else if (/^(WARNING:|W\d{4} )/.test(first)) console.warn(...args);
  else consoleError(...args);
};

/**
 * Frames reach the worker as ImageBitmap or VideoFrame, both drawable on the crop canvas (a
 * VideoFrame through a window around the face: see makeCrop).
 */
const cropFromFrame: CropMaker = (image, matrix) => {
  if (image instanceof ImageData) throw new Error('the worker receives frames as ImageBitmap or VideoFrame');
  return makeCrop(image, matrix);
};

let landmarker: (LandmarkSource & { close(): void }) | null = null;
let config: TrackerConfig | null = null;
let state: PipelineState = INITIAL_PIPELINE_STATE;
let lastAspect = 4 / 3;
// The canonical network runs in its own worker; this one only cuts the crop and sends it over
// `canonicalPort`, one in flight, and attaches the newest reply to the next frame's result.
let canonicalPort: MessagePort | null = null;
let cropper: CanonicalCropper | null = null;
let canonicalBusy = false;
let latestCanonical: CanonicalResult | null = null;
let canonicalInferMs: number | undefined;
/** Frames tracked since the last crop was sent: the network sees every third frame at most (the issue allows every second or third), the HMM carries the rest. */
let framesSinceCrop = 0;
let canonicalPaused = false;
const CANONICAL_EVERY = 3;

function wireCanonical(port: MessagePort | null, info: { size: number; boxScale: number } | null) {
  canonicalPort?.close();
  canonicalPort = null;
  cropper = null;
  canonicalBusy = false;
  latestCanonical = null;
  if (!port || !info) return;
  canonicalPort = port;
  cropper = new CanonicalCropper(info);
  port.onmessage = (e: MessageEvent<CanonicalReply>) => {
    canonicalBusy = false;
    if (e.data.type === 'result') {
      latestCanonical = e.data.result;
      canonicalInferMs = e.data.inferMs;
    }
  };
}

/** Send this frame's face to the canonical worker if it is free; returns the crop time. */
function offerCanonicalCrop(image: ImageBitmap | VideoFrame, result: FrameResult): number | undefined {
  framesSinceCrop++;
  if (canonicalPaused || !cropper || !canonicalPort || canonicalBusy || framesSinceCrop < CANONICAL_EVERY || !result.landmarks || result.mode !== 'full') return undefined;
  framesSinceCrop = 0;
  const t0 = performance.now();
  const rgba = cropper.crop(image, result.landmarks, result.sourceWidthPx, result.sourceHeightPx);
  if (!rgba) return undefined;
  canonicalBusy = true;
  canonicalPort.postMessage({ type: 'crop', rgba, size: (cropper as CanonicalCropper).size } satisfies CropMessage, [rgba.buffer]);
  return performance.now() - t0;
}

function send(msg: FromWorker, transfer: Transferable[] = []) {
  self.postMessage(msg, transfer);
}

function message(err: unknown): string {
  return err instanceof Error ? err.message : String(err);
}

self.onmessage = async (ev: MessageEvent<ToWorker>) => {
  const msg = ev.data;
  switch (msg.type) {
    case 'init': {
      const t0 = performance.now();
      try {
        landmarker?.close();
        landmarker = null;
        config = msg.config;
        landmarker = await createMediaPipeLandmarker(msg.config);
        send({ type: 'ready', loadMs: performance.now() - t0, delegate: msg.config.delegate });
      } catch (err) {
        send({ type: 'loadError', message: message(err) });
      }
      return;
    }
    case 'configure':
      if (config) config = { ...config, faceSelection: msg.faceSelection, rig: msg.rig, features: msg.features };
      return;
    case 'pauseCanonical':
      canonicalPaused = msg.paused;
      if (canonicalPaused) latestCanonical = null;
      return;
    case 'setCanonical':
      wireCanonical(msg.port, msg.port ? { size: msg.size, boxScale: msg.boxScale } : null);
      return;
    case 'newSource':
      state = startNewSource(state);
      latestCanonical = null;
      canonicalPort?.postMessage({ type: 'reset' } satisfies CropMessage);
      return;
    case 'setRest':
      try {
        state = setRestPose(state, lastAspect);
        send({ type: 'rest', ok: true, message: 'Rest pose set.' });
      } catch (err) {
        send({ type: 'rest', ok: false, message: message(err) });
      }
      return;
    case 'setModel':
      try {
        state = setRecognizerModel(state, msg.model);
        const labels = state.recognizer?.model.labels ?? [];
        send({ type: 'model', ok: true, message: labels.length ? `Recognising ${labels.length - 1} expressions.` : 'No expression model.', labels });
      } catch (err) {
        // The previous model (if any) stays active.
        send({ type: 'model', ok: false, message: `The expression model could not be used: ${message(err)}`, labels: state.recognizer?.model.labels ?? [] });
      }
      return;
    case 'resetRest':
      state = clearRestPose(state);
      send({ type: 'rest', ok: true, message: 'Rest pose cleared.' });
      return;
    case 'frame': {
      const startMs = performance.now();
      // Worker and page clocks have different origins: compare absolute times.
      const queueMs = Math.max(0, performance.timeOrigin + startMs - msg.postedAtMs);
      const { image } = msg;
      try {
        if (!landmarker || !config) throw new Error('the tracker is not ready yet');
        const size = imageSize(image);
        lastAspect = size.height > 0 ? size.width / size.height : lastAspect;
        const [next, result] = processFrame(
          state,
          {
            frameId: msg.frameId,
            image,
            sourceTimestampMs: msg.sourceTimestampMs,
            mode: msg.mode,
            faceSelection: config.faceSelection,
            rigSettings: config.rig,
            features: config.features,
            timings: { captureMs: msg.captureMs, queueMs },
          },
          { landmarker, makeCrop: cropFromFrame },
        );
        state = next;
        const cropMs = offerCanonicalCrop(image, result);
        const canonicalTimings = cropMs === undefined ? {} : { canonicalCropMs: cropMs, canonicalMs: canonicalInferMs };
        const timings = { ...result.timings, ...canonicalTimings, workerMs: performance.now() - startMs };
        // The canonical result lags by the frames its worker needs; without a face there is none.
        const canonical = result.landmarks ? latestCanonical : null;
        send({ type: 'result', result: { ...result, canonical, timings } });
      } catch (err) {
        send({ type: 'frameError', frameId: msg.frameId, message: message(err) });
      } finally {
        image.close();
      }
      return;
    }
  }
};
