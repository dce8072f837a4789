/// <reference lib="webworker" />
/**
 * The tracking worker: owns the landmarker and the pipeline state; one frame in flight (the main
 * thread sends the next frame only after this one's result). Every frame image is closed on every path.
 */
import { makeCrop } from './crop';
import { createMediaPipeLandmarker } from './landmarker';
import {
  INITIAL_PIPELINE_STATE,
  NO_CANONICAL,
  canonicalSwitched,
  clearRestPose,
  decideFrame,
  imageSize,
  setRecognizerModel,
  setRestPose,
  setRetargetTarget,
  startNewSource,
  trackFrame,
  type CanonicalInput,
  type CropMaker,
  type LandmarkSource,
  type PipelineState,
  type TrackedFrame,
} from './pipeline';

type TrackedResult = TrackedFrame['result'];
import type { FromWorker, ToWorker, TrackerConfig } from './protocol';
import { CanonicalCropper } from './canonicalCropper';
import type { CanonicalReply, CropMessage } from '../canonical/protocol';
import type { CanonicalResult } from '../canonical/result';
import { createRetriever, type RetargetMode, type Retriever } from '../rig/retarget';
import { fetchRetargetPack } from '../rig/retargetPack';
import { fetchRigRegressor } from '../rig/regressorFetch';
import type { RigRegressor } from '../rig/regressor';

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
let canonicalExpressionMs: number | undefined;
/**
 * Frames tracked since the last crop was sent: the network sees every fourth frame at most, the HMM
 * (and, for the cnn block, the last embedding) carries the rest. Every 4th rather than every 3rd
 * leaves the landmarker more of a loaded machine (docs/benchmarks.md).
 */
let framesSinceCrop = 0;
let canonicalPaused = false;
const CANONICAL_EVERY = 4;
/** The latest `cnn` block (face-api's embedding of the face), carried between network runs; null when the network gives none. */
let latestCnn: Float32Array | null = null;
let canonicalGivesCnn = false;
/** canonicalEveryFrame (batch mode): the frame being processed waits for this reply. */
let replyWaiter: ((r: CanonicalReply) => void) | null = null;

/** The shared expression network's FC6 of the latest face (seed 001), carried like latestCnn. */
let latestExpression: Float32Array | null = null;

function forgetCanonical() {
  latestCanonical = null;
  latestCnn = null;
  latestExpression = null;
}

/** Retarget packs loaded so far, by character (a few MB each; a character switched back to is instant). */
const retrievers = new Map<string, Promise<Retriever>>();
/** Rig regressors (regressed mode) by character; null: the app ships none for it. */
const regressors = new Map<string, Promise<RigRegressor | null>>();

function loadRegressor(characterId: string, baseUrl: string, controlNames: readonly string[] | null, retriever: Retriever): Promise<RigRegressor | null> {
  let p = regressors.get(characterId);
  if (!p) {
    p = fetchRigRegressor(baseUrl, characterId, controlNames ?? undefined, retriever.pack.meta.binary.sha256);
    p.catch(() => regressors.delete(characterId));
    regressors.set(characterId, p);
  }
  return p;
}
/** Bumped by every setRetarget, so a pack that finishes loading late never overrides a newer choice. */
let retargetRequest = 0;

function loadRetriever(characterId: string, packBaseUrl: string, controlNames: readonly string[] | null): Promise<Retriever> {
  let p = retrievers.get(characterId);
  if (!p) {
    // Checked against the character's rig: a pack made before its controls changed is refused, not mis-applied.
    p = fetchRetargetPack(packBaseUrl, characterId, controlNames ?? undefined).then(createRetriever);
    // A failure is not remembered: the next attempt fetches again.
    p.catch(() => retrievers.delete(characterId));
    retrievers.set(characterId, p);
  }
  return p;
}

async function setRetarget(characterId: string | null, mode: RetargetMode, packBaseUrl: string, controlNames: readonly string[] | null) {
  const request = ++retargetRequest;
  if (!characterId) {
    state = setRetargetTarget(state, null);
    send({ type: 'retarget', status: { characterId: null, mode, state: 'off', message: 'No perceptual retargeting.' } });
    return;
  }
  // Geometric mode still measures the performer's neutral, so a switch to a retrieval mode is immediate.
  const same = state.retargetTarget?.characterId === characterId ? state.retargetTarget : null;
  const known = same?.retriever ?? null;
  state = setRetargetTarget(state, { characterId, mode, retriever: known, regressor: same?.regressor ?? null });
  if (mode === 'geometric' && !known) {
    send({ type: 'retarget', status: { characterId, mode, state: 'off', message: 'Geometric mapping: blendshapes drive the rig.' } });
    return;
  }
  if (!known) send({ type: 'retarget', status: { characterId, mode, state: 'loading', message: `Loading ${characterId}'s expression database…` } });
  try {
    const retriever = await loadRetriever(characterId, packBaseUrl, controlNames);
    if (request !== retargetRequest) return;
    // The regressor only for regressed mode; its failure leaves retrieval working, and says so.
    let regressor: RigRegressor | null = same?.regressor ?? null;
    let regressorNote = '';
    if (mode === 'regressed' && !regressor) {
      try {
        regressor = await loadRegressor(characterId, packBaseUrl, controlNames, retriever);
        if (!regressor) regressorNote = ` ${characterId} has no rig regressor (make one with npm run rig:train): showing the retrieved pose.`;
      } catch (err) {
        regressorNote = ` The rig regressor is unavailable, showing the retrieved pose: ${message(err)}`;
      }
      if (request !== retargetRequest) return;
    }
    state = setRetargetTarget(state, { characterId, mode, retriever, regressor });
    const m = retriever.pack.meta;
    const how = m.alpha > 0 ? `α ${m.alpha}, β ${m.beta}` : 'geometry only (α 0: the expression term did not help on the other characters)';
    const what = mode === 'geometric' ? 'Geometric mapping' : mode === 'regressed' && regressor ? `Rig regressor (${regressor.meta.controlNames.length} controls) over ${retriever.pack.count} database entries` : `Retrieving from ${retriever.pack.count} database entries`;
    send({ type: 'retarget', status: { characterId, mode, state: 'ready', message: `${what}, ${how}.${regressorNote}`, entries: retriever.pack.count, alpha: m.alpha, beta: m.beta } });
  } catch (err) {
    if (request !== retargetRequest) return;
    state = setRetargetTarget(state, { characterId, mode: 'geometric', retriever: null });
    send({ type: 'retarget', status: { characterId, mode, state: 'failed', message: `Perceptual retargeting unavailable, showing the geometric mapping: ${message(err)}` } });
  }
}

function wireCanonical(port: MessagePort | null, info: ToWorker & { type: 'setCanonical' }) {
  canonicalPort?.close();
  canonicalPort = null;
  cropper = null;
  canonicalBusy = false;
  forgetCanonical();
  replyWaiter?.({ type: 'error', message: 'the canonical network was switched' });
  replyWaiter = null;
  canonicalGivesCnn = info.cnn;
  if (!port || !info.crop) return;
  canonicalPort = port;
  cropper = new CanonicalCropper(info.crop);
  port.onmessage = (e: MessageEvent<CanonicalReply>) => {
    canonicalBusy = false;
    if (e.data.type === 'result') {
      latestCanonical = e.data.result;
      latestCnn = canonicalGivesCnn ? e.data.features : null;
      latestExpression = canonicalGivesCnn ? e.data.expression : null;
      canonicalInferMs = e.data.inferMs;
      canonicalExpressionMs = e.data.expressionMs;
    }
    const w = replyWaiter;
    replyWaiter = null;
    w?.(e.data);
  };
}

/** Send this frame's face to the canonical worker if it is free; returns the crop time. */
function offerCanonicalCrop(image: ImageBitmap | VideoFrame, tracked: TrackedResult, everyFrame: boolean): number | undefined {
  framesSinceCrop++;
  if (canonicalPaused || !cropper || !canonicalPort || canonicalBusy || !tracked.landmarks || tracked.mode !== 'full') return undefined;
  if (!everyFrame && framesSinceCrop < CANONICAL_EVERY) return undefined;
  framesSinceCrop = 0;
  const t0 = performance.now();
  const px = cropper.crop(image, tracked.landmarks, tracked.sourceWidthPx, tracked.sourceHeightPx);
  if (!px) return undefined;
  canonicalBusy = true;
  // The shared network's FC6 costs a run per crop; a 'decision' pack compares the decided expression instead.
  const target = state.retargetTarget;
  const expression = target !== null && target.mode !== 'geometric' && target.retriever?.pack.meta.expressionFeature === 'fc6';
  canonicalPort.postMessage({ type: 'crop', pixels: px.data, size: px.size, channels: px.channels, expression } satisfies CropMessage, [px.data.buffer]);
  return performance.now() - t0;
}

/**
 * The canonical answer this frame's decision reads: live, the newest reply (a few frames old);
 * in every-frame mode (batch) this frame's own, awaited (none when no crop was sent).
 */
async function canonicalFor(everyFrame: boolean, sent: boolean): Promise<CanonicalInput> {
  if (!everyFrame) return { result: latestCanonical, cnn: latestCnn, expression: latestExpression };
  if (!sent) return NO_CANONICAL;
  const reply = await new Promise<CanonicalReply>((resolve) => (replyWaiter = resolve));
  if (reply.type !== 'result') throw new Error(`the canonical network failed on this frame: ${reply.message}`);
  return { result: reply.result, cnn: canonicalGivesCnn ? reply.features : null, expression: canonicalGivesCnn ? reply.expression : null };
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
      if (canonicalPaused) forgetCanonical();
      return;
    case 'setCanonical':
      wireCanonical(msg.port, msg);
      state = canonicalSwitched(state);
      return;
    case 'newSource':
      state = startNewSource(state);
      forgetCanonical();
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
        state = setRecognizerModel(state, msg.model, msg.blendCanonical);
        const labels = state.recognizer?.model.labels ?? [];
        send({ type: 'model', ok: true, message: labels.length ? `Recognising ${labels.length - 1} expressions.` : 'No expression model.', labels });
      } catch (err) {
        // The previous model (if any) stays active.
        send({ type: 'model', ok: false, message: `The expression model could not be used: ${message(err)}`, labels: state.recognizer?.model.labels ?? [] });
      }
      return;
    case 'setRetarget':
      void setRetarget(msg.characterId, msg.mode, msg.packBaseUrl, msg.controlNames);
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
        const everyFrame = config.canonicalEveryFrame === true;
        const size = imageSize(image);
        lastAspect = size.height > 0 ? size.width / size.height : lastAspect;
        const [next, tracked] = trackFrame(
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
        const cropMs = offerCanonicalCrop(image, tracked.result, everyFrame);
        const canonical = await canonicalFor(everyFrame, cropMs !== undefined);
        // The current state: a message handled during the wait (another model) has its say.
        const [decided, result] = decideFrame(state, tracked, canonical);
        state = decided;
        // Each inference is counted once, on the first result that carries its answer.
        const inferMs = canonicalInferMs;
        const expressionMs = canonicalExpressionMs;
        canonicalInferMs = undefined;
        canonicalExpressionMs = undefined;
        const canonicalTimings = {
          ...(cropMs === undefined ? {} : { canonicalCropMs: cropMs }),
          ...(inferMs === undefined ? {} : { canonicalMs: inferMs }),
          ...(expressionMs === undefined ? {} : { expressionMs }),
        };
        const timings = { ...result.timings, ...canonicalTimings, workerMs: performance.now() - startMs };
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
