/**
 * Main-thread side of the tracking worker: grabs frames into transferable ImageBitmaps and keeps
 * exactly one frame in flight — a frame offered while the worker is busy is dropped, never queued,
 * so latency stays at one frame whatever the landmarker's speed.
 */
import type { FrameResult, PipelineMode } from './frameResult';
import type { FaceSelection, FromWorker, ToWorker, TrackerConfig } from './protocol';
import type { RigSettings } from '../characters/rig';

export type TrackerStatus =
  | { readonly kind: 'loading' }
  | { readonly kind: 'ready'; readonly loadMs: number }
  | { readonly kind: 'failed'; readonly message: string };

export class TrackerClient {
  private readonly worker: Worker;
  private busy = false;
  private nextFrameId = 0;
  private readyWaiters: { resolve: (loadMs: number) => void; reject: (e: Error) => void }[] = [];
  private restWaiters: ((r: { ok: boolean; message: string }) => void)[] = [];
  private resultWaiters = new Map<number, { resolve: (r: FrameResult) => void; reject: (e: Error) => void }>();
  status: TrackerStatus = { kind: 'loading' };
  /** Frames not sent because the worker was busy. */
  droppedFrames = 0;
  onResult: (r: FrameResult) => void = () => {};
  onStatus: (s: TrackerStatus) => void = () => {};
  onFrameError: (message: string) => void = () => {};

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
    return new Promise((resolve, reject) => this.readyWaiters.push({ resolve, reject }));
  }

  configure(faceSelection: FaceSelection, rig: RigSettings) {
    this.post({ type: 'configure', faceSelection, rig });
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
    if (this.busy || this.status.kind !== 'ready') {
      if (this.status.kind === 'ready') this.droppedFrames++;
      return false;
    }
    this.busy = true;
    void this.send(source, sourceTimestampMs, mode).catch((err) => {
      this.busy = false;
      this.onFrameError(err instanceof Error ? err.message : String(err));
    });
    return true;
  }

  private async send(source: ImageBitmapSource, sourceTimestampMs: number, mode: PipelineMode): Promise<number> {
    const t0 = performance.now();
    const bitmap = await createImageBitmap(source);
    const captureMs = performance.now() - t0;
    const frameId = this.nextFrameId++;
    this.post(
      { type: 'frame', frameId, bitmap, sourceTimestampMs, postedAtMs: performance.timeOrigin + performance.now(), captureMs, mode },
      [bitmap],
    );
    return frameId;
  }

  /** Batch mode: process one frame and wait for its result (no dropping; the caller paces frames). */
  async process(source: ImageBitmapSource, sourceTimestampMs: number, mode: PipelineMode): Promise<FrameResult> {
    if (this.status.kind !== 'ready') throw new Error('the tracker is not ready');
    while (this.busy) await new Promise((r) => setTimeout(r, 1));
    this.busy = true;
    const t0 = performance.now();
    const bitmap = await createImageBitmap(source);
    const frameId = this.nextFrameId++;
    const done = new Promise<FrameResult>((resolve, reject) => this.resultWaiters.set(frameId, { resolve, reject }));
    this.post(
      { type: 'frame', frameId, bitmap, sourceTimestampMs, postedAtMs: performance.timeOrigin + performance.now(), captureMs: performance.now() - t0, mode },
      [bitmap],
    );
    return done;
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
    this.worker.terminate();
  }
}
