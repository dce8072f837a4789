/**
 * Re-decode: run a take's frames through a (newer) trained model — the same document the live
 * session loads, tuning applied — and get a new expression track with per-frame posteriors. The
 * take itself is not changed: the caller keeps the old track until the user accepts the new one.
 *
 * Each frame's stored geometric feature blocks are used as they are; a frame recorded without them
 * but with landmarks (and blendshapes, when the model reads them) gets them recomputed with the
 * features module. Appearance blocks (HoG / LBP) are not kept in takes, so a model that reads them
 * cannot be re-decoded without the video. Each frame's label is the expression decision's
 * (classify/decision.ts), as while recording: a face the model cannot decide holds the last label.
 * A calibration set is re-decoded blended with the canonical network, as it ran live, from the
 * network's smoothed posterior the take kept on each frame (takes recorded before it was kept have
 * none: their frames are decoded by the set alone; `blendedFrames` says how many were blended).
 * Works in chunks, yielding to the event loop every ~30 ms.
 */
import { extractFeatures, normalizeFlatFace, type BlockName, type FeatureBlocks } from '../features';
import { loadRecognizer, recognitionStep, type LoadedRecognizer } from '../inference/recognition';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { DEFAULT_DECISION_SETTINGS, INITIAL_DECISION_STATE, blendsWithCanonical, decideExpression, type RecogniserAnswer } from '../classify/decision';
import type { ExpressionTrack, Take, TakeFrame } from './format';
import { roundTake } from './builder';
import { trackFromLabels } from './track';

/** Work done between two yields to the event loop, ms. */
export const REDECODE_SLICE_MS = 30;

/** Re-decoding is impossible with this model or take; the message says why and what to do. */
export class RedecodeError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'RedecodeError';
  }
}

export interface RedecodeOptions {
  /** Server id of the model, written into the track (null when unknown). */
  readonly modelId?: number | null;
  /** Called after each slice and at the end with frames done and total. */
  readonly onProgress?: (done: number, total: number) => void;
  /** Abort to stop between slices (the promise rejects with a RedecodeError). */
  readonly signal?: AbortSignal;
  /** Work per slice, ms (default REDECODE_SLICE_MS). */
  readonly sliceMs?: number;
}

export interface RedecodeResult {
  /** The new track: origin 'redecoded', the model's labels. */
  readonly track: ExpressionTrack;
  /** Per frame, the HMM posterior in `track.labels` order (rounded as takes store it), or null without a face. */
  readonly posteriors: readonly (readonly number[] | null)[];
  /** Per frame, the decided label (held on a face the model could not decide), or null before the model decided anything or without a face. */
  readonly frameLabels: readonly (string | null)[];
  /** Frames whose features were recomputed from their landmarks. */
  readonly recomputedFrames: number;
  /** Frames with a face but neither stored features nor what is needed to compute them. */
  readonly skippedFrames: number;
  /** Frames decided by a calibration set blended with the network's kept posterior (0 for other sets). */
  readonly blendedFrames: number;
}

const NEUTRAL = 'neutral';
const GEOMETRY_BLOCKS: readonly BlockName[] = ['eq5', 'mesh', 'blendshapes'];

/** The network's answer as the decision read it live, when the take kept its smoothed posterior. */
function canonicalAnswer(frame: TakeFrame): RecogniserAnswer | null {
  const c = frame.canonical;
  return c?.posterior ? { labels: CANONICAL_LABELS, posterior: c.posterior, label: c.label } : null;
}

const macrotask = () => new Promise<void>((resolve) => setTimeout(resolve, 0));

/** The model, loaded, or a RedecodeError saying why it cannot re-decode a take. */
export function recognizerForTakes(modelDocument: unknown): LoadedRecognizer {
  let r: LoadedRecognizer;
  try {
    r = loadRecognizer(modelDocument);
  } catch (err) {
    throw new RedecodeError(`the trained model cannot be loaded: ${err instanceof Error ? err.message : String(err)}`);
  }
  const appearance = r.blocks.filter((b) => !GEOMETRY_BLOCKS.includes(b));
  if (appearance.length) {
    throw new RedecodeError(
      `this model reads appearance features (${appearance.join(', ')}), which a take does not keep: re-decoding it needs the ` +
        `take's video. Analyse the video again, or train the set with geometric features only (${GEOMETRY_BLOCKS.join(', ')}).`,
    );
  }
  return r;
}

/** The blocks the model reads for one frame: stored, recomputed from landmarks, or null. */
function frameBlocks(frame: TakeFrame, blocks: readonly BlockName[], widthPx: number, heightPx: number): { blocks: FeatureBlocks; recomputed: boolean } | null {
  if (!frame.face) return null;
  // A take keeps geometric blocks only; an appearance block reads as absent (and was refused above).
  const stored: Readonly<Partial<Record<BlockName, readonly number[]>>> | null = frame.features;
  if (stored && blocks.every((b) => stored[b] !== undefined)) {
    const out: Record<string, Float64Array> = {};
    for (const b of blocks) out[b] = Float64Array.from(stored[b]!);
    return { blocks: out as unknown as FeatureBlocks, recomputed: false };
  }
  if (!frame.landmarks || (blocks.includes('blendshapes') && !frame.blendshapes)) return null;
  const face = normalizeFlatFace(frame.landmarks, widthPx, heightPx);
  if (!face.ok) return null;
  const f = extractFeatures(face, blocks.includes('blendshapes') ? frame.blendshapes : null, null);
  return f.ok ? { blocks: f.blocks, recomputed: true } : null;
}

/**
 * Re-recognise `take` with `modelDocument` (a trained expression model JSON). Rejects with a
 * RedecodeError when the model cannot run on a take or the take has nothing to decode.
 */
export async function redecodeTake(take: Take, modelDocument: unknown, options: RedecodeOptions = {}): Promise<RedecodeResult> {
  let r = recognizerForTakes(modelDocument);
  const labels = r.model.labels;
  const frames = take.frames;
  if (frames.length === 0) throw new RedecodeError('the take has no frames: there is nothing to re-decode');
  const { widthPx, heightPx } = take.source;
  const sliceMs = options.sliceMs ?? REDECODE_SLICE_MS;
  const fallback = labels.includes(NEUTRAL) ? NEUTRAL : labels[0];
  const posteriors: (number[] | null)[] = [];
  const frameLabels: (string | null)[] = [];
  let recomputed = 0;
  let skipped = 0;
  let decided = 0;
  let decision = INITIAL_DECISION_STATE;
  let blended = 0;
  const settings = { ...DEFAULT_DECISION_SETTINGS, blendCanonical: blendsWithCanonical(labels) };
  let sliceStart = performance.now();
  for (let i = 0; i < frames.length; i++) {
    const input = frameBlocks(frames[i], r.blocks, widthPx, heightPx);
    if (frames[i].face && !input) skipped++;
    if (input?.recomputed) recomputed++;
    let result;
    try {
      [r, result] = recognitionStep(r, input ? input.blocks : null);
    } catch (err) {
      throw new RedecodeError(`frame ${i}: ${err instanceof Error ? err.message : String(err)} — this model does not fit this take`);
    }
    if (result) decided++;
    let e;
    const canonical = settings.blendCanonical ? canonicalAnswer(frames[i]) : null;
    [decision, e] = decideExpression(decision, { face: frames[i].face, recognition: result, canonical }, settings);
    if (e.source === 'blend' && !e.held) blended++;
    const fromSet = (e.source === 'custom' || e.source === 'blend') && e.posterior !== null;
    posteriors.push(fromSet ? Array.from(e.posterior!, roundTake) : null);
    frameLabels.push(fromSet ? e.label : null);
    if (performance.now() - sliceStart > sliceMs) {
      options.onProgress?.(i + 1, frames.length);
      await macrotask();
      if (options.signal?.aborted) throw new RedecodeError('re-decoding was cancelled; the take keeps its track');
      sliceStart = performance.now();
    }
  }
  if (decided === 0) {
    throw new RedecodeError(
      'no frame of this take could be decoded: it holds no face with features or landmarks' +
        (widthPx > 0 && heightPx > 0 ? '' : ' (its source size is unknown, so landmarks cannot be used)'),
    );
  }
  options.onProgress?.(frames.length, frames.length);
  // Frames without a decision count as neutral, as they do while recording.
  const track = trackFromLabels(
    frames.map((f) => f.tMs),
    frameLabels.map((l) => l ?? fallback),
    take.durationMs,
    { labels, origin: 'redecoded', modelId: options.modelId ?? null },
  );
  return { track, posteriors, frameLabels, recomputedFrames: recomputed, skippedFrames: skipped, blendedFrames: blended };
}
