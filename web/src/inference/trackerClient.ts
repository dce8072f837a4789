/**
 * Main-thread side of the tracking worker: grabs frames into transferable images and keeps exactly
 * one frame in flight. Frames offered while the worker is busy are not queued: only the newest is
 * remembered, and it is sent the moment the worker frees up — so the worker never idles waiting
 * for the camera's next frame, and every older frame is dropped.
 */
import type { FeatureMode, FrameResult, PipelineMode } from './frameResult';
import type { FaceSelection, FromWorker, RetargetStatus, ToWorker, TrackerConfig } from './protocol';
import type { RetargetMode } from '../rig/retarget';
import type { RigSettings } from '../rig/rig';
import type { CanonicalStatusMessage, ToCanonicalWorker } from '../canonical/protocol';
import { givesCnnFeatures } from '../canonical/modelInfo';

export type TrackerStatus =
  | { readonly kind: 'loading' }
  | { readonly kind: 'ready'; readonly loadMs: number }
  | { readonly kind: 'failed'; readonly message: string };

/**
 * Take the current frame as a transferable image. From a <video>, a WebCodecs VideoFrame wraps the
 * decoded frame without a copy (≈ 0.1 ms instead of 2–3 ms for createImageBitmap on the main thread).
 */
async function grabFrame(source: ImageBitmapSource): Promise<ImageBitmap | VideoFrame> {
  if (typeof VideoFrame !== 'undefined' && source instanceof HTMLVideoElement) {
    try {
      return new VideoFrame(source);
    } catch {
      // No decoded frame yet, or a browser that refuses: fall back to a copy.
    }
  }
  return createImageBitmap(source);
}

export class TrackerClient {
  private readonly worker: Worker;
  private canonicalWorker: Worker | null = null;
  private busy = false;
  /** The newest frame offered while busy (replaced by each newer one). */
  private pending: { source: ImageBitmapSource; sourceTimestampMs: number; mode: PipelineMode } | null = null;
  private nextFrameId = 0;
  private readyWaiters: { resolve: (loadMs: number) => void; reject: (e: Error) => void }[] = [];
  private restWaiters: ((r: { ok: boolean; message: string }) => void)[] = [];
  private modelWaiters: ((r: { ok: boolean; message: string; labels: readonly string[] }) => void)[] = [];
  private resultWaiters = new Map<number, { resolve: (r: FrameResult) => void; reject: (e: Error) => void }>();
  status: TrackerStatus = { kind: 'loading' };
  /** Frames not sent because the worker was busy. */
  droppedFrames = 0;
  onResult: (r: FrameResult) => void = () => {};
  onStatus: (s: TrackerStatus) => void = () => {};
  onFrameError: (message: string) => void = () => {};
  /** Whether the canonical-expression network loaded (null until the worker says). */
  canonicalStatus: { ok: boolean; message: string } | null = null;
  canonicalPaused = false;
  /** The canonical network now wired (its id), or null. */
  canonicalModelId: string | null = null;
  onCanonicalStatus: (s: { ok: boolean; message: string }) => void = () => {};
  /** Whether the shared expression network (seed 001's expression feature) loaded, null until said. */
  sharedExpressionStatus: { ok: boolean; message: string } | null = null;
  onSharedExpressionStatus: (s: { ok: boolean; message: string }) => void = () => {};
  /** The last answer to setRetarget. */
  retargetStatus: RetargetStatus | null = null;
  onRetargetStatus: (s: RetargetStatus) => void = () => {};

  constructor() {
    this.worker = new Worker(new URL('./tracker.worker.ts', import.meta.url), { type: 'module', name: 'mimic-tracker' });
    this.worker.onmessage = (ev: MessageEvent<FromWorker>) => this.handle(ev.data);
    this.worker.onerror = (ev) => this.fail(`the tracking worker crashed: ${ev.message || 'unknown error'}`);
  }

  private fail(message: string) {
    this.status = { kind: 'failed', message };
    this.onStatus(this.status);
    for (const w of this.readyWaiters) w.reject(new Error(message));
    this.readyWaiters = [];
  }

  private handle(msg: FromWorker) {
    switch (msg.type) {
      case 'ready':
        this.status = { kind: 'ready', loadMs: msg.loadMs };
        this.onStatus(this.status);
        for (const w of this.readyWaiters) w.resolve(msg.loadMs);
        this.readyWaiters = [];
        return;
      case 'loadError':
        this.fail(msg.message);
        return;
      case 'result': {
        this.busy = false;
        this.sendPending();
        const waiter = this.resultWaiters.get(msg.result.frameId);
        if (waiter) {
          this.resultWaiters.delete(msg.result.frameId);
          waiter.resolve(msg.result);
        }
        this.onResult(msg.result);
        return;
      }
      case 'frameError': {
        this.busy = false;
        this.sendPending();
        const waiter = this.resultWaiters.get(msg.frameId);
        if (waiter) {
          this.resultWaiters.delete(msg.frameId);
          waiter.reject(new Error(msg.message));
        }
        this.onFrameError(msg.message);
        return;
      }
      case 'rest':
        this.restWaiters.shift()?.({ ok: msg.ok, message: msg.message });
        return;
      case 'model':
        this.modelWaiters.shift()?.({ ok: msg.ok, message: msg.message, labels: msg.labels });
        return;
      case 'retarget':
        this.retargetStatus = msg.status;
        this.onRetargetStatus(msg.status);
        return;
    }
  }

  private post(msg: ToWorker, transfer: Transferable[] = []) {
    this.worker.postMessage(msg, transfer);
  }

  /** Load (or reload, e.g. after a delegate change) the landmarker. Resolves with the load time. */
  init(config: TrackerConfig): Promise<number> {
    this.status = { kind: 'loading' };
    this.onStatus(this.status);
    this.busy = false;
    this.post({ type: 'init', config });
    this.setCanonical(config.canonical, config.ortWasmBaseUrl, config.sharedExpressionUrl ?? null);
    return new Promise((resolve, reject) => this.readyWaiters.push({ resolve, reject }));
  }

  configure(faceSelection: FaceSelection, rig: RigSettings, features: FeatureMode = 'off') {
    this.post({ type: 'configure', faceSelection, rig, features });
  }

  /**
   * Start (or stop, with null) the canonical network in a worker of its own, wired to the tracking
   * worker by a channel so crops never pass through this thread. Switching it needs no landmarker reload.
   */
  setCanonical(info: TrackerConfig['canonical'], ortWasmBaseUrl: string, sharedExpressionUrl: string | null = null) {
    this.canonicalWorker?.terminate();
    this.canonicalWorker = null;
    this.canonicalStatus = null;
    this.sharedExpressionStatus = null;
    this.canonicalModelId = info?.id ?? null;
    if (!info) {
      this.post({ type: 'setCanonical', port: null, crop: null, cnn: false });
      return;
    }
    const channel = new MessageChannel();
    const worker = new Worker(new URL('../canonical/canonical.worker.ts', import.meta.url), { type: 'module', name: 'mimic-canonical' });
    worker.onmessage = (ev: MessageEvent<CanonicalStatusMessage>) => {
      if (ev.data.type === 'sharedExpression') {
        this.sharedExpressionStatus = { ok: ev.data.ok, message: ev.data.message };
        this.onSharedExpressionStatus(this.sharedExpressionStatus);
        return;
      }
      this.canonicalStatus = { ok: ev.data.ok, message: ev.data.message };
      this.onCanonicalStatus(this.canonicalStatus);
    };
    worker.onerror = (ev) => {
      this.canonicalStatus = { ok: false, message: `Canonical expressions unavailable: ${ev.message || 'the worker failed to start'}` };
      this.onCanonicalStatus(this.canonicalStatus);
    };
    const shared = givesCnnFeatures(info) ? sharedExpressionUrl : null;
    worker.postMessage({ type: 'init', info, wasmBaseUrl: ortWasmBaseUrl, port: channel.port2, sharedExpressionUrl: shared } satisfies ToCanonicalWorker, [channel.port2]);
    this.canonicalWorker = worker;
    this.post({ type: 'setCanonical', port: channel.port1, crop: { size: info.size, boxScale: info.boxScale, crop: info.crop }, cnn: givesCnnFeatures(info) }, [channel.port1]);
  }

  /** Stop (true) or resume sending faces to the canonical network, keeping it loaded. */
  pauseCanonical(paused: boolean) {
    if (paused === this.canonicalPaused) return;
    this.canonicalPaused = paused;
    this.post({ type: 'pauseCanonical', paused });
  }

  newSource() {
    this.post({ type: 'newSource' });
  }

  get isBusy() {
    return this.busy;
  }

  /**
   * Offer a frame. Returns false (and counts a drop) when a frame is still in flight or the tracker
   * is not ready. `source` is anything createImageBitmap takes: a <video>, an <img>, ImageData.
   */
  offer(source: ImageBitmapSource, sourceTimestampMs: number, mode: PipelineMode): boolean {
    if (this.status.kind !== 'ready') return false;
    if (this.busy) {
      if (this.pending) this.droppedFrames++;
      this.pending = { source, sourceTimestampMs, mode };
      return false;
    }
    this.busy = true;
    void this.send(source, sourceTimestampMs, mode).catch((err) => {
      this.busy = false;
      this.onFrameError(err instanceof Error ? err.message : String(err));
    });
    return true;
  }

  /** Send the remembered newest frame, if any; for a <video> this grabs what it shows now. */
  private sendPending() {
    const p = this.pending;
    if (!p || this.resultWaiters.size > 0) return;
    this.pending = null;
    this.offer(p.source, p.sourceTimestampMs, p.mode);
  }

  /** Forget a remembered frame (the source changed). */
  clearPending() {
    if (this.pending) this.droppedFrames++;
    this.pending = null;
  }

  private async send(source: ImageBitmapSource, sourceTimestampMs: number, mode: PipelineMode): Promise<number> {
    const t0 = performance.now();
    const image = await grabFrame(source);
    const captureMs = performance.now() - t0;
    const frameId = this.nextFrameId++;
    this.post(
      { type: 'frame', frameId, image, sourceTimestampMs, postedAtMs: performance.timeOrigin + performance.now(), captureMs, mode },
      [image],
    );
    return frameId;
  }

  /** Batch mode: process one frame and wait for its result (no dropping; the caller paces frames). */
  async process(source: ImageBitmapSource, sourceTimestampMs: number, mode: PipelineMode): Promise<FrameResult> {
    if (this.status.kind !== 'ready') throw new Error('the tracker is not ready');
    while (this.busy) await new Promise((r) => setTimeout(r, 1));
    this.busy = true;
    const t0 = performance.now();
    let image: ImageBitmap | VideoFrame;
    try {
      image = await grabFrame(source);
    } catch (err) {
      // Nothing was posted: the next call may try again (a frame the browser had not decoded yet).
      this.busy = false;
      throw err;
    }
    const frameId = this.nextFrameId++;
    const done = new Promise<FrameResult>((resolve, reject) => this.resultWaiters.set(frameId, { resolve, reject }));
    this.post(
      { type: 'frame', frameId, image, sourceTimestampMs, postedAtMs: performance.timeOrigin + performance.now(), captureMs: performance.now() - t0, mode },
      [image],
    );
    return done;
  }

  /**
   * Activate a trained expression model (its JSON document), or none with null; `blendCanonical`:
   * a calibration set, whose decisions blend with the canonical network's.
   */
  setModel(model: unknown | null, blendCanonical = false): Promise<{ ok: boolean; message: string; labels: readonly string[] }> {
    this.post({ type: 'setModel', model, blendCanonical });
    return new Promise((r) => this.modelWaiters.push(r));
  }

  /**
   * Retarget onto `characterId` in `mode` (seed 001): the worker loads the character's retarget
   * pack from `packBaseUrl` (once) and answers with a RetargetStatus; null: no retargeting.
   */
  setRetarget(characterId: string | null, mode: RetargetMode, packBaseUrl: string, controlNames: readonly string[] | null = null) {
    this.post({ type: 'setRetarget', characterId, mode, packBaseUrl, controlNames });
  }

  /** Take the performer's last frames as the rest pose. */
  setRest(): Promise<{ ok: boolean; message: string }> {
    this.post({ type: 'setRest' });
    return new Promise((r) => this.restWaiters.push(r));
  }

  resetRest(): Promise<{ ok: boolean; message: string }> {
    this.post({ type: 'resetRest' });
    return new Promise((r) => this.restWaiters.push(r));
  }

  dispose() {
    this.canonicalWorker?.terminate();
    this.worker.terminate();
  }
}
