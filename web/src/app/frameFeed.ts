/**
 * The input side of the live session: one frame source feeding the tracking worker, and the
 * worker's answers counted, timed and fanned out. The render loop reads only `latest`; recording
 * takes hear every result, so a frame the screen skips is still in the take.
 */
import type { FrameSource } from '../capture/frameSource';
import type { FrameResult, PipelineMode } from '../inference/frameResult';
import { StageStats } from '../inference/stageStats';
import { TrackerClient } from '../inference/trackerClient';

/** The worker's stage timings the stats keep (recorded without the `Ms`). */
const STAGES = ['captureMs', 'queueMs', 'landmarksMs', 'poseMs', 'rigMs', 'featuresMs', 'classifyMs', 'retargetMs', 'canonicalCropMs', 'canonicalMs', 'expressionMs', 'workerMs'] as const;
/** Each stage with its stats name, made once (not a string per stage per frame). */
const STAGE_NAMES = STAGES.map((k) => [k, k.replace(/Ms$/, '')] as const);

/** A failure stays in the snapshot this long, so the panel shows it however briefly it happened. */
const FRAME_ERROR_SHOWN_MS = 2000;

export class FrameFeed {
  readonly tracker = new TrackerClient();
  readonly stats = new StageStats(900);
  private src: FrameSource | null = null;
  private last: FrameResult | null = null;
  private processed = 0;
  private firstFaceMs: number | null = null;
  private faceSeenMs = -Infinity;
  private lastFrameError: { message: string; atMs: number } | null = null;
  private resultListeners = new Set<(r: FrameResult) => void>();

  /**
   * `mode` is read per frame, so a switch applies from the next one; `changed` hears the worker's
   * status changes (the snapshot goes out at once rather than at the next 4 Hz tick).
   */
  constructor(private readonly mode: () => PipelineMode, changed: () => void) {
    // Assigned on the client itself: diagnostics.ts wraps `tracker.onResult` to add its own stats.
    this.tracker.onResult = (r) => this.received(r);
    this.tracker.onStatus = changed;
    this.tracker.onCanonicalStatus = changed;
    this.tracker.onRetargetStatus = changed;
    this.tracker.onSharedExpressionStatus = changed;
    this.tracker.onFrameError = (message) => {
      this.lastFrameError = { message, atMs: performance.now() };
    };
  }

  private received(r: FrameResult) {
    this.last = r;
    this.processed++;
    this.stats.frameDone(performance.now());
    for (const [k, name] of STAGE_NAMES) this.stats.record(name, r.timings[k]);
    for (const l of this.resultListeners) l(r);
    if (r.faceCount > 0) {
      this.faceSeenMs = performance.now();
      if (this.firstFaceMs === null) this.firstFaceMs = performance.now();
    }
  }

  /** Hear every result the worker produces, rendered or not; returns the unsubscribe. */
  addResultListener(listener: (r: FrameResult) => void): () => void {
    this.resultListeners.add(listener);
    return () => this.resultListeners.delete(listener);
  }

  /** Switch input. The previous source is stopped; timestamps keep increasing across sources. */
  setSource(source: FrameSource | null) {
    this.src?.stop();
    // A frame of the old source still waiting would otherwise be tracked as the new one's.
    this.tracker.clearPending();
    this.src = source;
    this.last = null;
    this.faceSeenMs = -Infinity;
    this.tracker.newSource();
    source?.start((image, ts) => {
      this.tracker.offer(image, ts, this.mode());
    });
  }

  get source(): FrameSource | null {
    return this.src;
  }

  /** The newest result (null before the first, and after a source switch). */
  get latest(): FrameResult | null {
    return this.last;
  }

  get framesProcessed(): number {
    return this.processed;
  }

  /** performance.now() when the first face was tracked, or null. */
  get firstFrameMs(): number | null {
    return this.firstFaceMs;
  }

  /** When a face was last seen (-Infinity: not since the source started). */
  get lastFaceMs(): number {
    return this.faceSeenMs;
  }

  /** The worker's last per-frame failure if it is recent enough to show at `nowMs`, else null. */
  frameError(nowMs: number): string | null {
    const e = this.lastFrameError;
    return e && nowMs - e.atMs < FRAME_ERROR_SHOWN_MS ? e.message : null;
  }

  dispose() {
    this.src?.stop();
    this.tracker.dispose();
  }
}
