/**
 * TakeBuilder: FrameResults in, a Take out. Used while recording live (the server gets
 * `drainChunk()` every second, so a crash loses at most that second) and by batch mode
 * (`npm run analyze -- <video> --take OUT.json`). Pure: no DOM, no clock except `createdAt`.
 */
import { BLENDSHAPE_NAMES } from '../geometry/blendshapes';
import { CANONICAL_LABELS, isCanonicalLabel } from '../classify/canonicalLabels';
import type { FrameResult } from '../inference/frameResult';
import {
  TAKE_DECIMALS,
  TAKE_FORMAT,
  TAKE_SCHEMA_VERSION,
  type ExpressionTrack,
  type Take,
  type TakeCharacterRef,
  type TakeFrame,
  type TakeRecognizerRef,
  type TakeRig,
  type TakeSourceKind,
} from './format';
import { trackFromLabels } from './track';
import { RIG_KEYS, TAKE_FEATURE_BLOCKS, TakeFormatError } from './validate';

/** Frame rate assumed for a take of a single frame (no interval to measure). */
export const DEFAULT_TAKE_FPS = 30;
const NEUTRAL = 'neutral';
const SCALE = 10 ** TAKE_DECIMALS;

/** `v` to TAKE_DECIMALS places; -0 becomes 0 (JSON cannot tell them apart, so a round trip must not). */
export const roundTake = (v: number): number => Math.round(v * SCALE) / SCALE + 0;

function rounded(a: ArrayLike<number>): number[] {
  const out = new Array<number>(a.length);
  for (let i = 0; i < a.length; i++) out[i] = roundTake(a[i]);
  return out;
}

export interface TakeBuilderOptions {
  readonly name: string;
  readonly source: { readonly kind: TakeSourceKind; readonly label: string };
  readonly character: TakeCharacterRef;
  /** The custom-expression model active while recording, or null. */
  readonly recognizer: TakeRecognizerRef | null;
  /** ISO 8601; default now. */
  readonly createdAt?: string;
}

function sameLabels(a: readonly string[], b: readonly string[]): boolean {
  return a.length === b.length && a.every((l, i) => l === b[i]);
}

/** One FrameResult as a TakeFrame (times still absolute: the builder makes them relative). */
export function takeFrameFrom(r: FrameResult, tMs: number, recognizer: TakeRecognizerRef | null): TakeFrame {
  const face = r.landmarks !== null;
  const channels: TakeRig | null = r.rig
    ? (Object.fromEntries(RIG_KEYS.map((k) => [k, typeof r.rig![k] === 'number' ? roundTake(r.rig![k] as number) : r.rig![k]])) as unknown as TakeRig)
    : null;
  const pose = r.rig?.retarget;
  const rig: TakeRig | null = channels && pose ? { ...channels, retarget: { ...pose, controls: pose.controls.map(roundTake) } } : channels;
  let features: Record<string, number[]> | null = null;
  if (face && r.features?.ok) {
    features = {};
    for (const name of TAKE_FEATURE_BLOCKS) {
      const block = r.features.blocks[name];
      if (block) features[name] = rounded(block);
    }
  }
  // The frame's one expression (classify/decision.ts): the set's (or the blend's) label and
  // posterior, which only make sense in the recognizer's label order (a model swapped mid-take is not it).
  const e = r.expression;
  const fromSet = e.source === 'custom' || e.source === 'blend';
  const rec = face && recognizer && fromSet && e.posterior && sameLabels(e.labels, recognizer.labels) ? e : null;
  const c = r.canonical;
  // While the network decides, its label as decided (the rest-pose label counts as neutral).
  const canonicalLabel = c && e.source === 'canonical' ? e.label : c?.label;
  const canonical =
    face && c && canonicalLabel && isCanonicalLabel(canonicalLabel) && c.probabilities.length === CANONICAL_LABELS.length
      ? { label: canonicalLabel, probabilities: rounded(c.probabilities), posterior: rounded(c.posterior) }
      : null;
  const hp = r.headPose;
  return {
    tMs: roundTake(tMs),
    face,
    landmarks: face ? rounded(r.landmarks!) : null,
    blendshapes: face && r.blendshapes ? rounded(r.blendshapes) : null,
    rigBlendshapes: face && r.rig ? BLENDSHAPE_NAMES.map((n) => roundTake(r.rig!.blendshapes[n] ?? 0)) : null,
    matrix: face && r.transformMatrix ? rounded(r.transformMatrix) : null,
    headPose:
      face && hp
        ? { yawRad: roundTake(hp.yawRad), pitchRad: roundTake(hp.pitchRad), rollRad: roundTake(hp.rollRad), translationCm: rounded(hp.translationCm) as unknown as [number, number, number] }
        : null,
    rig,
    features,
    posterior: rec ? rounded(rec.posterior!) : null,
    label: rec ? rec.label : null,
    canonical,
  };
}

/** Median of a non-empty list. */
function median(values: readonly number[]): number {
  const s = [...values].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

export class TakeBuilder {
  private readonly options: TakeBuilderOptions;
  private readonly createdAt: string;
  private readonly takeFrames: TakeFrame[] = [];
  private readonly intervalsMs: number[] = [];
  private firstMs: number | null = null;
  private lastMs = -Infinity;
  private flushed = 0;
  private widthPx = 0;
  private heightPx = 0;
  private sawCanonical = false;
  /** Frames refused because their timestamp did not increase. */
  droppedFrames = 0;

  constructor(options: TakeBuilderOptions) {
    this.options = options;
    this.createdAt = options.createdAt ?? new Date().toISOString();
  }

  /** Add one frame; returns it as stored, or null when dropped (its timestamp did not increase). */
  push(result: FrameResult): TakeFrame | null {
    const t = result.timestampMs;
    if (!Number.isFinite(t) || !(t > this.lastMs)) {
      this.droppedFrames++;
      return null;
    }
    if (this.firstMs === null) {
      this.firstMs = t;
      this.widthPx = result.sourceWidthPx;
      this.heightPx = result.sourceHeightPx;
    }
    const frame = takeFrameFrom(result, t - this.firstMs, this.options.recognizer);
    const prev = this.takeFrames[this.takeFrames.length - 1];
    // Two timestamps closer than the rounding would store the same tMs: keep the first.
    if (prev && !(frame.tMs > prev.tMs)) {
      this.droppedFrames++;
      return null;
    }
    if (prev) this.intervalsMs.push(frame.tMs - prev.tMs);
    this.lastMs = t;
    if (frame.canonical) this.sawCanonical = true;
    this.takeFrames.push(frame);
    return frame;
  }

  get frames(): readonly TakeFrame[] {
    return this.takeFrames;
  }

  get frameCount(): number {
    return this.takeFrames.length;
  }

  /** Median frame rate, frames / s (DEFAULT_TAKE_FPS until two frames are in). */
  get fps(): number {
    if (this.intervalsMs.length === 0) return DEFAULT_TAKE_FPS;
    return Math.round((1000 / median(this.intervalsMs)) * 1000) / 1000;
  }

  /** The last frame's time plus one frame: each frame lasts until the next one starts. */
  get durationMs(): number {
    if (this.takeFrames.length === 0) return 0;
    const frameMs = this.intervalsMs.length ? median(this.intervalsMs) : 1000 / DEFAULT_TAKE_FPS;
    return roundTake(this.takeFrames[this.takeFrames.length - 1].tMs + frameMs);
  }

  /** Frames not yet handed out by drainChunk. */
  get pendingCount(): number {
    return this.takeFrames.length - this.flushed;
  }

  /** The frames recorded since the last call (the server appends them); they count as flushed. */
  drainChunk(): TakeFrame[] {
    const chunk = this.takeFrames.slice(this.flushed);
    this.flushed = this.takeFrames.length;
    return chunk;
  }

  /** Put the last `count` drained frames back as pending (their upload failed: send them again). */
  requeue(count: number): void {
    this.flushed = Math.max(0, this.flushed - Math.max(0, Math.floor(count)));
  }

  /**
   * The live expression track. With a recognizer: its per-frame labels, frames without one count
   * as neutral. Without: the canonical network's labels when it ran, otherwise one neutral segment.
   */
  track(): ExpressionTrack {
    const rec = this.options.recognizer;
    if (this.takeFrames.length === 0) throw new TakeFormatError('the take is empty: no frame was recorded');
    const times = this.takeFrames.map((f) => f.tMs);
    if (rec) {
      const fallback = rec.labels.includes(NEUTRAL) ? NEUTRAL : rec.labels[0];
      const labels = this.takeFrames.map((f) => f.label ?? fallback);
      return trackFromLabels(times, labels, this.durationMs, { labels: rec.labels, origin: 'live', modelId: rec.modelId });
    }
    if (this.sawCanonical) {
      const labels = this.takeFrames.map((f) => f.canonical?.label ?? NEUTRAL);
      return trackFromLabels(times, labels, this.durationMs, { labels: CANONICAL_LABELS, origin: 'live', modelId: null });
    }
    return { labels: [NEUTRAL], segments: [{ startMs: 0, endMs: this.durationMs, label: NEUTRAL }], origin: 'live', modelId: null };
  }

  /** The whole take (id null: not stored yet). Throws TakeFormatError for an empty take. */
  toTake(): Take {
    if (this.takeFrames.length === 0) throw new TakeFormatError('the take is empty: no frame was recorded, so there is nothing to save');
    return {
      format: TAKE_FORMAT,
      schemaVersion: TAKE_SCHEMA_VERSION,
      id: null,
      name: this.options.name,
      createdAt: this.createdAt,
      source: { kind: this.options.source.kind, label: this.options.source.label, widthPx: this.widthPx, heightPx: this.heightPx },
      fps: this.fps,
      durationMs: this.durationMs,
      character: this.options.character,
      recognizer: this.options.recognizer,
      frames: this.takeFrames.slice(),
      track: this.track(),
      video: null,
    };
  }
}
