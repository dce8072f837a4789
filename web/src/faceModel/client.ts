/**
 * Main-thread side of the face-model worker: one worker for the page, shared by the semantic face
 * character, the identity panel and the demos. Live frames keep at most one request in flight —
 * a frame offered while one runs replaces the waiting one, older ones are dropped — so the decoded
 * face is never more than one frame behind and never queues up. Other requests are promises.
 *
 * A worker rather than the main thread: the same compute, more frames shown (the price is a round
 * trip of latency); docs/benchmarks.md has the measurement, and `window.mimicFaceModel.setThread`
 * keeps the comparison runnable.
 */
import { StageStats } from '../inference/stageStats';
import { MODELS, ORT_WASM_BASE } from '../models/manifest';
import type { ExpressionSource, FaceModelInfo, FaceModelTimings, FromFaceModelWorker, ToFaceModelWorker } from './protocol';

/** vae.json as the manifest lists it (setup copies models/face/ to public/models/face/). */
export const FACE_MODEL_URL = MODELS.semanticFace.url;

export type FaceModelStatus =
  | { readonly kind: 'loading' }
  | { readonly kind: 'ready'; readonly info: FaceModelInfo }
  | { readonly kind: 'unavailable'; readonly message: string };

export interface DecodedFace {
  /** nVertices × 3 cm, canonical frame (x performer's left, y up, z out of the face). */
  readonly vertices: Float32Array;
  readonly zExp: Float32Array;
  readonly timings: FaceModelTimings;
}

/** A request without its id (distributed over the union, so each variant keeps its fields). */
type Request = ToFaceModelWorker extends infer T ? (T extends { id: number } ? Omit<T, 'id'> : never) : never;

type Pending = { resolve: (v: FromFaceModelWorker) => void; reject: (e: Error) => void };

/** Where the face model runs: its own worker (the default), or the main thread (the benchmark's comparison). */
export type FaceModelThread = 'worker' | 'main';

export class FaceModelClient {
  private worker: Worker | null = null;
  private started = false;
  private send: (m: ToFaceModelWorker, transfer: Transferable[]) => void = () => {};
  private nextId = 1;
  private readonly pending = new Map<number, Pending>();
  private liveBusy = false;
  private liveNext: { source: ExpressionSource; onFace: (f: DecodedFace) => void } | null = null;
  private listeners = new Set<(s: FaceModelStatus) => void>();
  private ready: Promise<FaceModelInfo>;
  private settle!: { resolve: (i: FaceModelInfo) => void; reject: (e: Error) => void };
  status: FaceModelStatus = { kind: 'loading' };
  /** Live frames dropped because a newer one arrived while the worker was busy. */
  droppedFrames = 0;
  /**
   * Per live frame, ms: `expression` (landmark model or expression encoder), `decode`, `model`
   * (the two, as the worker timed them), `roundTrip` (post to reply, main thread's view).
   */
  readonly stats = new StageStats(900);

  constructor(
    private readonly vaeUrl: string = FACE_MODEL_URL,
    /** sha256 of vae.json (it lists every graph's); null: not checked. */
    private readonly vaeSha256: string | null = MODELS.semanticFace.sha256,
    private readonly wasmBaseUrl = ORT_WASM_BASE,
    readonly thread: FaceModelThread = 'worker',
    private readonly createWorker: () => Worker = () =>
      new Worker(new URL('./faceModel.worker.ts', import.meta.url), { type: 'module', name: 'mimic-face-model' }),
  ) {
    this.ready = this.newReady();
  }

  private newReady(): Promise<FaceModelInfo> {
    const p = new Promise<FaceModelInfo>((resolve, reject) => (this.settle = { resolve, reject }));
    p.catch(() => {}); // callers that never await must not see an unhandled rejection
    return p;
  }

  /** Start the worker and load the model (once; later calls return the same promise). */
  start(): Promise<FaceModelInfo> {
    if (this.started) return this.ready;
    this.started = true;
    const init: ToFaceModelWorker = { type: 'init', vaeUrl: this.vaeUrl, vaeSha256: this.vaeSha256, wasmBaseUrl: this.wasmBaseUrl };
    if (this.thread === 'main') {
      // Same messages, same handler, no thread: replies arrive as tasks, like a worker's would.
      void import('./host').then(({ createFaceModelHost }) => {
        const handle = createFaceModelHost((m) => setTimeout(() => this.onMessage(m), 0));
        this.send = (m) => handle(m);
        this.send(init, []);
      }, (err: unknown) => this.fail(`Semantic face model unavailable: ${err instanceof Error ? err.message : String(err)}`));
      return this.ready;
    }
    let worker: Worker;
    try {
      worker = this.createWorker();
    } catch (err) {
      this.fail(`Semantic face model unavailable: the worker did not start (${err instanceof Error ? err.message : String(err)})`);
      return this.ready;
    }
    this.worker = worker;
    this.send = (m, transfer) => worker.postMessage(m, transfer);
    worker.onmessage = (ev: MessageEvent<FromFaceModelWorker>) => this.onMessage(ev.data);
    worker.onerror = (ev) => {
      ev.preventDefault();
      this.fail(`Semantic face model unavailable: the worker failed (${ev.message || 'no details'})`);
    };
    this.send(init, []);
    return this.ready;
  }

  /** The loaded model's description; rejects with the reason when it cannot load. */
  whenReady(): Promise<FaceModelInfo> {
    return this.start();
  }

  onStatus(listener: (s: FaceModelStatus) => void): () => void {
    this.listeners.add(listener);
    listener(this.status);
    return () => this.listeners.delete(listener);
  }

  private setStatus(s: FaceModelStatus) {
    this.status = s;
    for (const l of this.listeners) l(s);
  }

  private fail(message: string) {
    this.setStatus({ kind: 'unavailable', message });
    this.settle.reject(new Error(message));
    for (const p of this.pending.values()) p.reject(new Error(message));
    this.pending.clear();
    this.liveBusy = false;
    this.liveNext = null;
  }

  private post(m: ToFaceModelWorker, transfer: Transferable[] = []) {
    this.send(m, this.thread === 'main' ? [] : transfer);
  }

  private onMessage(m: FromFaceModelWorker) {
    if (!this.started) return; // a late reply to a client that was disposed
    if (m.type === 'ready') {
      this.setStatus({ kind: 'ready', info: m.info });
      this.settle.resolve(m.info);
      return;
    }
    if (m.type === 'unavailable') return this.fail(m.message);
    const p = this.pending.get(m.id);
    if (!p) return;
    this.pending.delete(m.id);
    if (m.type === 'error') p.reject(new Error(m.message));
    else p.resolve(m);
  }

  private request(m: Request, transfer: Transferable[] = []): Promise<FromFaceModelWorker> {
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      if (this.status.kind === 'unavailable') return reject(new Error(this.status.message));
      this.pending.set(id, { resolve, reject });
      this.post({ ...m, id } as ToFaceModelWorker, transfer);
    });
  }

  /** Identity code every later decode without its own uses (null: the mean face). Copied. */
  setIdentity(zId: Float32Array | null): void {
    this.post({ type: 'setIdentity', zId: zId ? zId.slice() : null });
  }

  /** Decode one face (or a batch: weights B × 52, zId B × nId or one row for all). */
  async decode(expression: ExpressionSource, zId?: Float32Array): Promise<DecodedFace> {
    await this.start();
    const r = await this.request({ type: 'decode', expression, zId });
    if (r.type !== 'vertices') throw new Error(`unexpected reply ${r.type}`);
    return r;
  }

  /** A captured neutral (nVertices × 3 cm, canonical frame) → its identity code. */
  async encodeIdentity(neutral: Float32Array): Promise<Float32Array> {
    await this.start();
    const r = await this.request({ type: 'encodeIdentity', neutral: neutral.slice() });
    if (r.type !== 'identityCode') throw new Error(`unexpected reply ${r.type}`);
    return r.zId;
  }

  /**
   * Offer a live frame's expression; `onFace` hears its decoded face. While a frame is being
   * decoded only the newest offer waits (the one it replaces is counted in droppedFrames).
   */
  offerLive(source: ExpressionSource, onFace: (f: DecodedFace) => void): void {
    if (this.status.kind !== 'ready') return;
    if (this.liveBusy) {
      if (this.liveNext) this.droppedFrames++;
      this.liveNext = { source, onFace };
      return;
    }
    this.liveBusy = true;
    const run = (s: ExpressionSource, cb: (f: DecodedFace) => void) => {
      const t0 = performance.now();
      this.request({ type: 'decode', expression: s }, s.kind === 'landmarks' ? [s.landmarks.buffer] : [])
        .then((r) => {
          if (r.type !== 'vertices') return;
          this.stats.record('roundTrip', performance.now() - t0);
          this.stats.record('expression', r.timings.expressionMs);
          this.stats.record('decode', r.timings.decodeMs);
          this.stats.record('model', r.timings.expressionMs + r.timings.decodeMs);
          this.stats.record('normalize', r.timings.normalizeMs);
          cb(r);
        })
        .catch(() => {
          // The status (and so the character) says when the model is gone; a failed frame is skipped.
        })
        .finally(() => {
          const next = this.liveNext;
          this.liveNext = null;
          if (next && this.status.kind === 'ready') run(next.source, next.onFace);
          else this.liveBusy = false;
        });
    };
    run(source, onFace);
  }

  dispose(): void {
    this.worker?.terminate();
    this.worker = null;
    this.started = false;
    this.send = () => {};
    this.fail('the face model was closed');
    this.ready = this.newReady();
    this.status = { kind: 'loading' };
  }
}

let shared: FaceModelClient | null = null;
let sharedThread: FaceModelThread | null = null;

/** The page's one face-model worker (started on first use). */
export function sharedFaceModel(): FaceModelClient {
  // `?faceModelThread=main` runs the model on the main thread: the benchmark's worker-or-not comparison.
  const main = typeof location !== 'undefined' && new URLSearchParams(location.search).get('faceModelThread') === 'main';
  shared ??= new FaceModelClient(FACE_MODEL_URL, MODELS.semanticFace.sha256, ORT_WASM_BASE, sharedThread ?? (main ? 'main' : 'worker'));
  return shared;
}

/**
 * Run the page's face model in `thread` from the next user on (the benchmark switches between
 * phases; characters made before keep the old one until they are made again).
 */
export function setSharedFaceModelThread(thread: FaceModelThread): void {
  sharedThread = thread;
  if (shared && shared.thread !== thread) {
    shared.dispose();
    shared = null;
  }
}

declare global {
  interface Window {
    /** The semantic face's per-frame timings, for the console and `npm run bench -- --face-model`. */
    mimicFaceModel?: {
      stats(): ReturnType<StageStats['summary']>;
      resetStats(): void;
      droppedFrames(): number;
      /** Where the model runs ('main' with ?faceModelThread=main). */
      thread(): FaceModelThread;
      /** Move it for characters created from now on (select another mesh character and back). */
      setThread(thread: FaceModelThread): void;
    };
  }
}

if (typeof window !== 'undefined') {
  window.mimicFaceModel = {
    stats: () => sharedFaceModel().stats.summary(),
    resetStats: () => sharedFaceModel().stats.clear(),
    droppedFrames: () => sharedFaceModel().droppedFrames,
    thread: () => sharedFaceModel().thread,
    setThread: setSharedFaceModelThread,
  };
}
