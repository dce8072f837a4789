/**
 * Pure edit operations on an ExpressionTrack (format.ts): find, drag a boundary, relabel, delete,
 * merge. Each returns a new track (origin 'edited', same labels and modelId) that still covers
 * [0, durationMs] without gaps or overlaps; a bad index or label throws with a message that says
 * what to do. `trackFromLabels` builds a track from per-frame labels (recording, re-decoding).
 */
import type { ExpressionTrack, TrackSegment } from './format';

/** Shortest segment an edit may leave, ms, when the caller does not give one frame's length. */
export const MIN_SEGMENT_MS = 1;

/** Index of the segment playing at `tMs` (the last segment includes the take's end), or -1 outside the take. */
export function segmentAt(track: ExpressionTrack, tMs: number): number {
  const s = track.segments;
  if (s.length === 0 || !(tMs >= 0) || tMs > s[s.length - 1].endMs) return -1;
  // Binary search: a long take has thousands of segments and the playhead asks every frame.
  let lo = 0;
  let hi = s.length - 1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (s[mid].startMs <= tMs) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

function checkIndex(track: ExpressionTrack, index: number, what: string): void {
  if (!Number.isInteger(index) || index < 0 || index >= track.segments.length) {
    throw new RangeError(`${what}: there is no segment ${index} (the track has ${track.segments.length})`);
  }
}

function edited(track: ExpressionTrack, segments: readonly TrackSegment[]): ExpressionTrack {
  return { labels: track.labels, segments, origin: 'edited', modelId: track.modelId };
}

/** Neighbouring segments with the same label joined into one. */
export function mergeEqualNeighbours(track: ExpressionTrack): ExpressionTrack {
  const out: TrackSegment[] = [];
  for (const s of track.segments) {
    const last = out[out.length - 1];
    if (last && last.label === s.label) out[out.length - 1] = { startMs: last.startMs, endMs: s.endMs, label: s.label };
    else out.push(s);
  }
  return edited(track, out);
}

/**
 * Drag the boundary at the start of segment `index` (1 … segments − 1) to `newMs`, clamped so that
 * neither segment beside it gets shorter than `minSegmentMs` (one frame, say).
 */
export function moveBoundary(track: ExpressionTrack, index: number, newMs: number, minSegmentMs = MIN_SEGMENT_MS): ExpressionTrack {
  checkIndex(track, index, 'moving a boundary');
  if (index === 0) throw new RangeError('moving a boundary: the start of the take (segment 0) cannot move; drag a boundary between two segments');
  if (!Number.isFinite(newMs)) throw new RangeError(`moving a boundary: ${newMs} is not a time`);
  const prev = track.segments[index - 1];
  const next = track.segments[index];
  // Two segments too short for the minimum: the boundary stays where it is.
  const lo = Math.min(prev.startMs + minSegmentMs, next.startMs);
  const hi = Math.max(next.endMs - minSegmentMs, next.startMs);
  const t = Math.min(hi, Math.max(lo, newMs));
  const segments = track.segments.slice();
  segments[index - 1] = { ...prev, endMs: t };
  segments[index] = { ...next, startMs: t };
  return edited(track, segments);
}

/** Give segment `index` another of the track's labels (then equal neighbours merge). */
export function relabelSegment(track: ExpressionTrack, index: number, label: string): ExpressionTrack {
  checkIndex(track, index, 'relabelling');
  if (!track.labels.includes(label)) {
    throw new RangeError(`relabelling: "${label}" is not one of this take's labels (${track.labels.join(', ')})`);
  }
  const segments = track.segments.slice();
  segments[index] = { ...segments[index], label };
  return mergeEqualNeighbours(edited(track, segments));
}

/**
 * Delete segment `index`: its time goes to the segment before it (the one after, for the first),
 * and the two neighbours merge when they carry the same label. The only segment cannot be deleted.
 */
export function deleteSegment(track: ExpressionTrack, index: number): ExpressionTrack {
  checkIndex(track, index, 'deleting');
  const s = track.segments;
  if (s.length === 1) throw new RangeError('deleting: the track has only this segment; relabel it instead');
  const segments = s.slice();
  if (index === 0) segments[1] = { ...s[1], startMs: s[0].startMs };
  else segments[index - 1] = { ...s[index - 1], endMs: s[index].endMs };
  segments.splice(index, 1);
  return mergeEqualNeighbours(edited(track, segments));
}

/** Options of trackFromLabels. */
export interface TrackFromLabelsOptions {
  /** The track's label list (default: the labels seen, "neutral" first when seen). */
  readonly labels?: readonly string[];
  readonly origin?: ExpressionTrack['origin'];
  readonly modelId?: number | null;
}

/**
 * Per-frame labels → a track. Frame i's label holds from `timesMs[i]` until the next frame's time
 * (the first from 0, the last until `durationMs`); runs of one label make one segment.
 * @param timesMs strictly increasing frame times, ms, the first 0.
 */
export function trackFromLabels(
  timesMs: readonly number[],
  labels: readonly string[],
  durationMs: number,
  options: TrackFromLabelsOptions = {},
): ExpressionTrack {
  if (timesMs.length !== labels.length) throw new RangeError(`trackFromLabels: ${timesMs.length} times but ${labels.length} labels`);
  if (timesMs.length === 0) throw new RangeError('trackFromLabels: no frames');
  if (!(durationMs > timesMs[timesMs.length - 1])) {
    throw new RangeError(`trackFromLabels: the take must end (${durationMs} ms) after its last frame (${timesMs[timesMs.length - 1]} ms)`);
  }
  const segments: TrackSegment[] = [];
  for (let i = 0; i < labels.length; i++) {
    const last = segments[segments.length - 1];
    if (last && last.label === labels[i]) continue;
    const startMs = i === 0 ? 0 : timesMs[i];
    if (last) segments[segments.length - 1] = { ...last, endMs: startMs };
    segments.push({ startMs, endMs: durationMs, label: labels[i] });
  }
  let trackLabels = options.labels;
  if (!trackLabels) {
    const seen = [...new Set(labels)];
    trackLabels = seen.includes('neutral') ? ['neutral', ...seen.filter((l) => l !== 'neutral')] : seen;
  }
  for (const s of segments) {
    if (!trackLabels.includes(s.label)) throw new RangeError(`trackFromLabels: label "${s.label}" is not in the track's labels (${trackLabels.join(', ')})`);
  }
  return { labels: [...trackLabels], segments, origin: options.origin ?? 'live', modelId: options.modelId ?? null };
}
