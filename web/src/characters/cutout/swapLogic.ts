/**
 * Pure swap logic (no DOM): which artwork each slot shows, given the continuous channels, the
 * pinned slots and the pinned pose. The discrete choices use Schmitt triggers (separate on/off
 * thresholds) because tracked channels jitter around any single threshold and a cutout that swaps
 * artwork every other frame reads as flicker.
 *
 * State is kept in small mutable objects the caller allocates once, so the per-frame path allocates
 * nothing.
 */
import type { SwapState } from '../types';

/** The continuous inputs the automatic choice reads (a subset of RigFrame, plus browInnerUp). */
export interface SwapChannels {
  readonly jawOpen: number;
  readonly mouthSmile: number;
  readonly mouthFrown: number;
  readonly mouthPucker: number;
  readonly mouthFunnel: number;
  readonly eyeOpenScreenLeft: number;
  readonly eyeOpenScreenRight: number;
  readonly browRaiseScreenLeft: number;
  readonly browRaiseScreenRight: number;
  /** Blendshape browInnerUp in [0, 1]: the only cue separating "worried" from "raised". */
  readonly browInnerUp: number;
}

/** On/off thresholds of every latch. `on` is crossed to enter a state, `off` to leave it. */
export const SWAP_THRESHOLDS = {
  /** jawOpen: closed → open, and back. */
  jawOpenOn: 0.22,
  jawOpenOff: 0.14,
  /** jawOpen: open → wide, and back. */
  jawWideOn: 0.55,
  jawWideOff: 0.45,
  /** max(mouthPucker, mouthFunnel): rounded lips. */
  roundOn: 0.45,
  roundOff: 0.3,
  smileOn: 0.35,
  smileOff: 0.22,
  frownOn: 0.35,
  frownOff: 0.22,
  /** Eye openness (1 = rest): closed below `eyeClosedOn`, open again above `eyeClosedOff`. */
  eyeClosedOn: 0.2,
  eyeClosedOff: 0.35,
  eyeWideOn: 1.25,
  eyeWideOff: 1.12,
  /** Mean brow raise in [-1, 1]. */
  browRaisedOn: 0.45,
  browRaisedOff: 0.3,
  browLoweredOn: -0.4,
  browLoweredOff: -0.25,
  /** browInnerUp with the brows not raised overall. */
  browWorriedOn: 0.5,
  browWorriedOff: 0.35,
} as const;

export type AutoBrows = 'neutral' | 'raised' | 'lowered' | 'worried';

/** Latched discrete state of the automatic choice; create with createAutoLatches(). */
export interface AutoLatches {
  /** 0 = closed, 1 = open, 2 = wide. */
  jawLevel: 0 | 1 | 2;
  round: boolean;
  smile: boolean;
  frown: boolean;
  eyeClosedLeft: boolean;
  eyeClosedRight: boolean;
  eyeWideLeft: boolean;
  eyeWideRight: boolean;
  brows: AutoBrows;
}

/** Latches for a face at rest. */
export function createAutoLatches(): AutoLatches {
  return {
    jawLevel: 0, round: false, smile: false, frown: false,
    eyeClosedLeft: false, eyeClosedRight: false, eyeWideLeft: false, eyeWideRight: false,
    brows: 'neutral',
  };
}

/** A rising Schmitt trigger: turns on at >= on, stays on until < off. */
function schmittHigh(current: boolean, value: number, on: number, off: number): boolean {
  return current ? value >= off : value >= on;
}

/** A falling Schmitt trigger: turns on at <= on, stays on until > off (for "closed"-like states). */
function schmittLow(current: boolean, value: number, on: number, off: number): boolean {
  return current ? value <= off : value <= on;
}

function nextJawLevel(current: 0 | 1 | 2, jaw: number): 0 | 1 | 2 {
  const t = SWAP_THRESHOLDS;
  if (jaw >= t.jawWideOn || (current === 2 && jaw >= t.jawWideOff)) return 2;
  if (jaw >= t.jawOpenOn || (current >= 1 && jaw >= t.jawOpenOff)) return 1;
  return 0;
}

function nextBrows(current: AutoBrows, meanRaise: number, innerUp: number): AutoBrows {
  const t = SWAP_THRESHOLDS;
  // Keep the current state while it still holds, so the order of the fresh checks below cannot flicker.
  if (current === 'raised' && meanRaise >= t.browRaisedOff) return current;
  if (current === 'lowered' && meanRaise <= t.browLoweredOff) return current;
  if (current === 'worried' && innerUp >= t.browWorriedOff && meanRaise < t.browRaisedOn) return current;
  if (meanRaise >= t.browRaisedOn) return 'raised';
  if (meanRaise <= t.browLoweredOn) return 'lowered';
  if (innerUp >= t.browWorriedOn) return 'worried';
  return 'neutral';
}

/** Advance every latch by one frame of channels (mutates `latches`). */
export function updateLatches(latches: AutoLatches, ch: SwapChannels): void {
  const t = SWAP_THRESHOLDS;
  latches.jawLevel = nextJawLevel(latches.jawLevel, ch.jawOpen);
  latches.round = schmittHigh(latches.round, Math.max(ch.mouthPucker, ch.mouthFunnel), t.roundOn, t.roundOff);
  latches.smile = schmittHigh(latches.smile, ch.mouthSmile, t.smileOn, t.smileOff);
  latches.frown = schmittHigh(latches.frown, ch.mouthFrown, t.frownOn, t.frownOff);
  latches.eyeClosedLeft = schmittLow(latches.eyeClosedLeft, ch.eyeOpenScreenLeft, t.eyeClosedOn, t.eyeClosedOff);
  latches.eyeClosedRight = schmittLow(latches.eyeClosedRight, ch.eyeOpenScreenRight, t.eyeClosedOn, t.eyeClosedOff);
  latches.eyeWideLeft = schmittHigh(latches.eyeWideLeft, ch.eyeOpenScreenLeft, t.eyeWideOn, t.eyeWideOff);
  latches.eyeWideRight = schmittHigh(latches.eyeWideRight, ch.eyeOpenScreenRight, t.eyeWideOn, t.eyeWideOff);
  const meanRaise = 0.5 * (ch.browRaiseScreenLeft + ch.browRaiseScreenRight);
  latches.brows = nextBrows(latches.brows, meanRaise, ch.browInnerUp);
}

/** Automatic mouth artwork id from the latches (ids from REQUIRED_ARTWORK.mouth). */
export function autoMouthId(l: AutoLatches): string {
  if (l.round) return l.jawLevel >= 1 ? 'o' : 'pucker';
  if (l.jawLevel === 2) return 'wide';
  if (l.jawLevel === 1) return l.smile ? 'grin' : 'open';
  if (l.smile) return 'smile';
  if (l.frown) return 'frown';
  return 'closed';
}

/** Automatic eye artwork id for one screen side. */
export function autoEyeId(l: AutoLatches, side: 'left' | 'right'): string {
  const closed = side === 'left' ? l.eyeClosedLeft : l.eyeClosedRight;
  if (closed) return 'closed';
  const wide = side === 'left' ? l.eyeWideLeft : l.eyeWideRight;
  return wide ? 'wide' : 'open';
}

/** Part artwork a pose pins; omitted parts stay automatic. */
export interface PoseParts {
  readonly mouth?: string;
  readonly eyes?: string;
  readonly brows?: string;
}

/** The artwork every layer shows this frame. Allocate once with createResolvedSwaps(). */
export interface ResolvedSwaps {
  /** Pose id, or 'auto' when no pose is pinned. */
  pose: string;
  mouth: string;
  eyeLeft: string;
  eyeRight: string;
  brows: string;
}

/** A ResolvedSwaps for a face at rest. */
export function createResolvedSwaps(): ResolvedSwaps {
  return { pose: 'auto', mouth: 'closed', eyeLeft: 'open', eyeRight: 'open', brows: 'neutral' };
}

/**
 * Resolve what each layer shows. Precedence per part: a pinned slot, then the pinned pose's part,
 * then the automatic choice. Eyes from a pose whose artwork `blinks` still close with the
 * performer's blink (swap to 'closed'); fixed pose eyes (e.g. happy arcs) and pinned eyes never do.
 * `poseParts` is the pinned pose's definition (null when swaps.pose is null). Writes into `out`.
 */
export function resolveSwaps(
  swaps: SwapState,
  poseParts: PoseParts | null,
  latches: AutoLatches,
  eyeArtworkBlinks: (eyeArtworkId: string) => boolean,
  out: ResolvedSwaps,
): ResolvedSwaps {
  out.pose = swaps.pose ?? 'auto';
  const pose = swaps.pose === null ? null : poseParts;

  out.mouth = swaps.mouth ?? pose?.mouth ?? autoMouthId(latches);
  out.brows = swaps.brows ?? pose?.brows ?? latches.brows;

  if (swaps.eyes !== null) {
    out.eyeLeft = swaps.eyes;
    out.eyeRight = swaps.eyes;
  } else if (pose?.eyes !== undefined) {
    const blinks = eyeArtworkBlinks(pose.eyes);
    out.eyeLeft = blinks && latches.eyeClosedLeft ? 'closed' : pose.eyes;
    out.eyeRight = blinks && latches.eyeClosedRight ? 'closed' : pose.eyes;
  } else {
    out.eyeLeft = autoEyeId(latches, 'left');
    out.eyeRight = autoEyeId(latches, 'right');
  }
  return out;
}

/** One label for both eyes: the shared id, or "left/right" during a wink. */
export function eyesLabel(r: ResolvedSwaps): string {
  return r.eyeLeft === r.eyeRight ? r.eyeLeft : `${r.eyeLeft}/${r.eyeRight}`;
}
