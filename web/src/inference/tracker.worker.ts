/// <reference lib="webworker" />
/**
 * The tracking worker: owns the landmarker and the pipeline state; one frame in flight (the main
 * thread sends the next frame only after this one's result). Every frame image is closed on every path.
 */
import { makeCrop } from '../features/crop';
import { createMediaPipeLandmarker } from './landmarker';
import { INITIAL_PIPELINE_STATE, clearRestPose, imageSize, processFrame, setRecognizerModel, setRestPose, startNewSource, type CropMaker, type LandmarkSource, type PipelineState } from './pipeline';
import type { FromWorker, ToWorker, TrackerConfig } from './protocol';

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

/** Frames reach the worker as ImageBitmap or VideoFrame, both drawable on the crop canvas. */
const cropFromFrame: CropMaker = (image, matrix) => {
  if (image instanceof ImageData) throw new Error('the worker receives frames as ImageBitmap or VideoFrame');
  return makeCrop(image, matrix);
};

let landmarker: (LandmarkSource & { close(): void }) | null = null;
let config: TrackerConfig | null = null;
let state: PipelineState = INITIAL_PIPELINE_STATE;
let lastAspect = 4 / 3;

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
    case 'newSource':
      state = startNewSource(state);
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
        const timings = { ...result.timings, workerMs: performance.now() - startMs };
        send({ type: 'result', result: { ...result, timings } });
      } catch (err) {
        send({ type: 'frameError', frameId: msg.frameId, message: message(err) });
      } finally {
        image.close();
      }
      return;
    }
  }
};
