/**
 * Recording a take from the live session: every tracked frame goes into a TakeBuilder, and once a
 * second the new frames are appended on the server, so a crash (of the tab or the machine) loses
 * at most the last second. Rehearsing runs the same clock and counters without storing anything.
 * The source video can be kept alongside (camera: MediaRecorder on its stream; file: the file).
 */
import type { SessionPort } from '../session/port';
import { parseFeatureSchema } from '../inference/recognition';
import { TakeBuilder } from './builder';
import type { Take, TakeCharacterRef, TakeRecognizerRef } from './format';
import { takesApi } from './api';

export const FLUSH_INTERVAL_MS = 1000;

export type RecorderMode = 'idle' | 'recording' | 'rehearsing' | 'saving';

export interface RecorderStatus {
  readonly mode: RecorderMode;
  readonly frames: number;
  readonly elapsedMs: number;
  /** The last upload failed (frames are kept and sent again with the next flush). */
  readonly uploadError: string | null;
}

export interface StartOptions {
  readonly name: string;
  readonly character: TakeCharacterRef;
  readonly rehearse: boolean;
  readonly keepVideo: boolean;
}

/** What a take records about the custom-expression model the session runs. */
export function recognizerRef(session: Pick<SessionPort, 'activeModel'>): TakeRecognizerRef | null {
  const m = session.activeModel;
  if (!m) return null;
  const doc = m.doc as { labels?: unknown; featureSchema?: unknown };
  if (!Array.isArray(doc.labels)) return null;
  let blocks: string[] = [];
  try {
    blocks = parseFeatureSchema(doc.featureSchema as string);
  } catch {
    // A model the session runs has a schema it could parse; an odd one records no blocks.
  }
  return { setId: m.setId, modelId: m.modelId, setName: m.setName, labels: doc.labels as string[], blocks };
}

export class LiveTakeRecorder {
  private builder: TakeBuilder | null = null;
  private takeId: number | null = null;
  private unsubscribe: (() => void) | null = null;
  private timer: ReturnType<typeof setInterval> | null = null;
  private startedAt = 0;
  private mode: RecorderMode = 'idle';
  private uploadError: string | null = null;
  private flushing: Promise<void> = Promise.resolve();
  private videoRecorder: MediaRecorder | null = null;
  private videoChunks: Blob[] = [];
  private keepFileVideo: string | null = null;
  onChange: (s: RecorderStatus) => void = () => {};

  constructor(private readonly session: Pick<SessionPort, 'currentSource' | 'activeModel' | 'addResultListener'>) {}

  get status(): RecorderStatus {
    return {
      mode: this.mode,
      frames: this.builder?.frameCount ?? 0,
      elapsedMs: this.mode === 'recording' || this.mode === 'rehearsing' ? performance.now() - this.startedAt : 0,
      uploadError: this.uploadError,
    };
  }

  async start(options: StartOptions): Promise<void> {
    if (this.mode !== 'idle') throw new Error('A take is already being recorded: stop it first.');
    const src = this.session.currentSource;
    if (!src) throw new Error('Nothing to record: start the camera or open a video first.');
    if (src.kind === 'image') throw new Error('A still image has no performance to record: start the camera or open a video.');
    const source = { kind: src.kind === 'camera' ? ('camera' as const) : ('file' as const), label: src.label };
    const recognizer = recognizerRef(this.session);
    this.builder = new TakeBuilder({ name: options.name, source, character: options.character, recognizer });
    this.uploadError = null;
    if (!options.rehearse) {
      const summary = await takesApi.create({
        name: options.name,
        source: { ...source, widthPx: src.widthPx, heightPx: src.heightPx },
        character: options.character,
        recognizer,
      });
      this.takeId = summary.id;
    }
    this.mode = options.rehearse ? 'rehearsing' : 'recording';
    this.startedAt = performance.now();
    this.unsubscribe = this.session.addResultListener((r) => this.builder?.push(r));
    if (!options.rehearse) {
      this.timer = setInterval(() => {
        this.flushing = this.flushing.then(() => this.flush());
      }, FLUSH_INTERVAL_MS);
      if (options.keepVideo) this.startVideo(src.kind, src.element);
    }
    this.onChange(this.status);
  }

  /** Stop. Recording: the rest is flushed and the take finished and returned. Rehearsal: null. */
  async stop(): Promise<Take | null> {
    if (this.mode === 'idle' || this.mode === 'saving') return null;
    this.unsubscribe?.();
    this.unsubscribe = null;
    if (this.timer) clearInterval(this.timer);
    this.timer = null;
    const builder = this.builder!;
    if (this.mode === 'rehearsing') {
      this.reset();
      return null;
    }
    this.mode = 'saving';
    this.onChange(this.status);
    const id = this.takeId!;
    try {
      await this.flushing;
      if (builder.frameCount === 0) {
        await takesApi.remove(id).catch(() => {});
        throw new Error('Nothing was recorded: no frame reached the tracker. Check that a face is in view and try again.');
      }
      await this.flush();
      if (builder.pendingCount > 0) throw new Error(`The last frames could not be saved (${this.uploadError ?? 'the server did not answer'}); the take keeps what was saved before.`);
      await takesApi.finish(id, { track: builder.track(), durationMs: builder.durationMs, fps: builder.fps });
      const video = await this.stopVideo();
      if (video) {
        await takesApi.putVideo(id, video).catch((err: unknown) => {
          this.uploadError = `the source video was not kept: ${err instanceof Error ? err.message : String(err)}`;
        });
      }
      return await takesApi.get(id);
    } finally {
      this.reset();
    }
  }

  private async flush(): Promise<void> {
    const b = this.builder;
    if (!b || this.takeId === null) return;
    const chunk = b.drainChunk();
    if (!chunk.length) return;
    try {
      await takesApi.appendFrames(this.takeId, chunk);
      this.uploadError = null;
    } catch (err) {
      b.requeue(chunk.length);
      this.uploadError = err instanceof Error ? err.message : String(err);
    }
    this.onChange(this.status);
  }

  private startVideo(kind: string, element: HTMLVideoElement | HTMLImageElement) {
    this.videoChunks = [];
    this.keepFileVideo = null;
    if (kind === 'video' && element instanceof HTMLVideoElement) {
      // A file source: the file itself is the video (its blob: URL is still alive).
      this.keepFileVideo = element.currentSrc || element.src;
      return;
    }
    const stream = element instanceof HTMLVideoElement ? (element.srcObject as MediaStream | null) : null;
    if (!stream || typeof MediaRecorder === 'undefined') return;
    const mime = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm'].find((m) => MediaRecorder.isTypeSupported(m));
    if (!mime) return;
    this.videoRecorder = new MediaRecorder(stream, { mimeType: mime });
    this.videoRecorder.ondataavailable = (e) => e.data.size && this.videoChunks.push(e.data);
    this.videoRecorder.start(1000);
  }

  private async stopVideo(): Promise<Blob | null> {
    if (this.keepFileVideo) {
      const res = await fetch(this.keepFileVideo).catch(() => null);
      return res?.ok ? res.blob() : null;
    }
    const rec = this.videoRecorder;
    if (!rec) return null;
    await new Promise<void>((resolve) => {
      rec.onstop = () => resolve();
      rec.stop();
    });
    return this.videoChunks.length ? new Blob(this.videoChunks, { type: rec.mimeType.split(';')[0] }) : null;
  }

  private reset() {
    this.builder = null;
    this.takeId = null;
    this.mode = 'idle';
    this.videoRecorder = null;
    this.videoChunks = [];
    this.keepFileVideo = null;
    this.onChange(this.status);
  }
}
