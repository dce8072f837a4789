/**
 * The timeline's pure geometry: time ↔ pixels for a view window, and what a pointer at x is over
 * (a segment boundary to drag, a segment to select, or empty ruler to scrub). Kept apart from the
 * component so the hit rules are tested without a canvas.
 */
import type { ExpressionTrack } from '../../takes/format';

export interface TimelineView {
  /** The time shown at x = 0 and x = widthPx. */
  readonly startMs: number;
  readonly endMs: number;
  readonly widthPx: number;
}

/** How close (px) the pointer must be to a boundary to grab it rather than the segment. */
export const BOUNDARY_GRAB_PX = 5;

export function msToX(view: TimelineView, tMs: number): number {
  const span = Math.max(1e-9, view.endMs - view.startMs);
  return ((tMs - view.startMs) / span) * view.widthPx;
}

export function xToMs(view: TimelineView, x: number): number {
  const span = view.endMs - view.startMs;
  return view.startMs + (Math.min(Math.max(x, 0), view.widthPx) / Math.max(1, view.widthPx)) * span;
}

export type TimelineHit =
  /** The boundary between segments[index - 1] and segments[index]. */
  | { readonly kind: 'boundary'; readonly index: number }
  | { readonly kind: 'segment'; readonly index: number }
  | { readonly kind: 'none' };

/** What the pointer at x is over on the track strip. Inner boundaries only: the ends are fixed. */
export function hitTest(view: TimelineView, track: ExpressionTrack, x: number): TimelineHit {
  const segs = track.segments;
  let best = -1;
  let bestDist = Infinity;
  for (let i = 1; i < segs.length; i++) {
    const d = Math.abs(msToX(view, segs[i].startMs) - x);
    if (d < bestDist) {
      bestDist = d;
      best = i;
    }
  }
  if (best > 0 && bestDist <= BOUNDARY_GRAB_PX) return { kind: 'boundary', index: best };
  const t = xToMs(view, x);
  const i = segs.findIndex((s) => t >= s.startMs && t < s.endMs);
  if (i >= 0) return { kind: 'segment', index: i };
  // The very end of the last segment belongs to it.
  if (segs.length && t >= segs[segs.length - 1].endMs - 1e-6) return { kind: 'segment', index: segs.length - 1 };
  return { kind: 'none' };
}

/** Zoom the view by `factor` (< 1 zooms in) around time `aroundMs`, kept inside [0, durationMs]. */
export function zoomView(view: TimelineView, factor: number, aroundMs: number, durationMs: number): TimelineView {
  const span = Math.min(durationMs, Math.max(200, (view.endMs - view.startMs) * factor));
  const frac = (aroundMs - view.startMs) / Math.max(1e-9, view.endMs - view.startMs);
  let start = aroundMs - frac * span;
  start = Math.min(Math.max(0, start), Math.max(0, durationMs - span));
  return { ...view, startMs: start, endMs: start + span };
}

/** Tick spacing (ms) that puts ticks roughly every 80 px. */
export function tickStepMs(view: TimelineView): number {
  const msPerPx = (view.endMs - view.startMs) / Math.max(1, view.widthPx);
  const target = msPerPx * 80;
  for (const s of [100, 250, 500, 1000, 2000, 5000, 10000, 15000, 30000, 60000]) if (s >= target) return s;
  return 120000;
}

/** "m:ss.t" for a ruler or a position readout. */
export function formatTime(ms: number): string {
  const t = Math.max(0, ms) / 1000;
  const m = Math.floor(t / 60);
  const s = t - m * 60;
  return `${m}:${s.toFixed(1).padStart(4, '0')}`;
}
