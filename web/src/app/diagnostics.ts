/**
 * `window.mimic`: a read-only window into the live session for the browser console, the benchmark
 * and end-to-end tests — the same numbers the stats panel shows, in machine-readable form.
 */
import type { LiveSession } from './liveSession';
import type { PipelineMode } from '../inference/frameResult';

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
  /** ms since navigation when the first face was tracked, or null. */
  firstFaceMs(): number | null;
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
  window.mimic = {
    stats: () => ({
      fps: session.stats.fps(),
      framesProcessed,
      droppedFrames: session.tracker.droppedFrames,
      stages: session.stats.summary(),
    }),
    resetStats: () => session.stats.clear(),
    setPipelineMode: (mode) => session.setPipelineMode(mode),
    trackerStatus: () => session.tracker.status,
    lastResult: () => {
      const r = session.latestResult;
      return r ? JSON.parse(JSON.stringify(r, (_k, v) => (ArrayBuffer.isView(v) ? Array.from(v as Float32Array) : v))) : null;
    },
    firstFaceMs: () => firstFaceMs,
  };
  return () => {
    delete window.mimic;
  };
}
