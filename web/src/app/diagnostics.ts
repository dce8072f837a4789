/**
 * `window.mimic`: a read-only window into the live session for the browser console, the benchmark
 * and end-to-end tests — the same numbers the stats panel shows, in machine-readable form.
 */
import { isCanonicalChoice } from '../canonical/choice';
import type { LiveSession } from './liveSession';
import type { FrameResult, PipelineMode } from '../inference/frameResult';
import { StageStats } from '../inference/stageStats';

export interface MimicDiagnostics {
  /** Per-stage timings, fps, frames processed and dropped. */
  stats(): { fps: number; framesProcessed: number; droppedFrames: number; stages: ReturnType<LiveSession['stats']['summary']> };
  /** Clear the timing window (e.g. between benchmark phases). */
  resetStats(): void;
  /** Run the full pipeline or the landmarker alone. */
  setPipelineMode(mode: PipelineMode): void;
  trackerStatus(): LiveSession['tracker']['status'];
  /** The last FrameResult, with typed arrays converted to plain arrays. */
  lastResult(): unknown;
  /**
   * Hear every result the characters have just drawn (in the page: typed arrays as they are), so a
   * test can pair what the tracker saw with what the characters show, frame by frame, whatever the
   * frame rate. Returns the unsubscribe.
   */
  onRendered(listener: (r: FrameResult) => void): () => void;
  /** ms since navigation when the first face was tracked, or null. */
  firstFaceMs(): number | null;
  /**
   * Activate a trained expression model (its JSON document, or the JSON text of one), or none with
   * null — what the worker answers. The worker then computes the features the model needs.
   */
  setExpressionModel(model: unknown | string | null): Promise<{ ok: boolean; message: string; labels: readonly string[] }>;
  /** Switch the canonical network ('face-expression', 'fer', 'off', 'user:<id>') as the settings would (the benchmark's on/off phases). */
  setCanonicalModel(choice: string): boolean;
  /**
   * The recogniser's per-frame cost in the worker since the last resetStats: stages `features`
   * (featuresMs), `classify` (ensemble + HMM, classifyMs) and `recognition` (their sum per frame),
   * plus `recognisedFrames` (frames that got a recognition result).
   */
  recognitionStats(): { recognisedFrames: number; stages: ReturnType<StageStats['summary']> };
}

declare global {
  interface Window {
    mimic?: MimicDiagnostics;
  }
}

export function installDiagnostics(session: LiveSession): () => void {
  let framesProcessed = 0;
  let firstFaceMs: number | null = null;
  const prev = session.onSnapshot;
  session.onSnapshot = (s) => {
    framesProcessed = s.framesProcessed;
    firstFaceMs = s.firstFrameMs;
    prev(s);
  };
  // The session's stats record the tracking stages only; the recogniser's go here.
  const recognition = new StageStats(900);
  let recognisedFrames = 0;
  const prevResult = session.tracker.onResult;
  const onResult: typeof prevResult = (r) => {
    const { featuresMs, classifyMs } = r.timings;
    recognition.record('features', featuresMs);
    recognition.record('classify', classifyMs);
    if (featuresMs !== undefined || classifyMs !== undefined) recognition.record('recognition', (featuresMs ?? 0) + (classifyMs ?? 0));
    if (r.recognition) recognisedFrames++;
    prevResult(r);
  };
  session.tracker.onResult = onResult;
  window.mimic = {
    stats: () => ({
      fps: session.stats.fps(),
      framesProcessed,
      droppedFrames: session.tracker.droppedFrames,
      stages: session.stats.summary(),
    }),
    resetStats: () => {
      session.stats.clear();
      recognition.clear();
      recognisedFrames = 0;
    },
    setPipelineMode: (mode) => session.setPipelineMode(mode),
    trackerStatus: () => session.tracker.status,
    lastResult: () => {
      const r = session.latestResult;
      return r ? JSON.parse(JSON.stringify(r, (_k, v) => (ArrayBuffer.isView(v) ? Array.from(v as Float32Array) : v))) : null;
    },
    onRendered: (listener) => session.addFrameListener(listener),
    firstFaceMs: () => firstFaceMs,
    setExpressionModel: (model) => session.setModel(typeof model === 'string' ? JSON.parse(model) : model),
    setCanonicalModel: (choice) => {
      const settings = session.settings;
      if (!settings || !isCanonicalChoice(choice)) return false;
      session.setCanonical({ ...settings, canonicalModel: choice });
      return true;
    },
    recognitionStats: () => ({ recognisedFrames, stages: recognition.summary() }),
  };
  return () => {
    if (session.tracker.onResult === onResult) session.tracker.onResult = prevResult;
    delete window.mimic;
  };
}
