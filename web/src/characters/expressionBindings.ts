/**
 * Which cutout artwork each recognised expression shows (seed 000 claims 2/16: artwork replaced when
 * the classification changes). A binding maps an expression label to a choice per swap slot; labels
 * without a binding fall back to the whole-face pose of the same name when the character has one
 * (the seven canonical expressions always do), and neutral hands every slot back to automatic.
 */
import { SWAP_SLOTS, type SwapSlot, type SwapSlotInfo, type SwapState } from './types';

/** Per slot: an artwork id, or null for automatic. Slots left out stay automatic. */
export type ExpressionBinding = Readonly<Partial<Record<SwapSlot, string | null>>>;

export type ExpressionBindings = Readonly<Record<string, ExpressionBinding>>;

export const NEUTRAL_LABEL = 'neutral';

const AUTOMATIC: SwapState = { pose: null, mouth: null, eyes: null, brows: null };

/**
 * The swap state for `label` on a character offering `slots`. Artwork ids the character does not
 * have are ignored (that slot stays automatic) rather than failing mid-performance.
 */
export function swapsForLabel(label: string, bindings: ExpressionBindings, slots: readonly SwapSlotInfo[]): SwapState {
  if (label === NEUTRAL_LABEL) return AUTOMATIC;
  const has = (slot: SwapSlot, id: string) => slots.some((s) => s.slot === slot && s.artwork.some((a) => a.id === id));
  const binding = bindings[label] ?? (has('pose', label) ? { pose: label } : {});
  const out: Record<SwapSlot, string | null> = { ...AUTOMATIC };
  for (const slot of SWAP_SLOTS) {
    const id = binding[slot];
    if (id && has(slot, id)) out[slot] = id;
  }
  return out;
}

/** Tracks the last applied label so swaps happen only when the smoothed label changes. */
export interface SwapTracker {
  readonly label: string | null;
}

/**
 * The swaps to apply for this frame's label, or null when the label did not change (continuous
 * motion keeps running either way; only artwork swaps wait for a change).
 */
export function swapsOnChange(
  tracker: SwapTracker,
  label: string,
  bindings: ExpressionBindings,
  slots: readonly SwapSlotInfo[],
): [SwapTracker, SwapState | null] {
  if (tracker.label === label) return [tracker, null];
  return [{ label }, swapsForLabel(label, bindings, slots)];
}

/**
 * Without a custom set the canonical recogniser drives the whole-face pose; neutral hands it back
 * to the automatic rig (every pose pins parts, neutral's closed mouth included); the other slots
 * stay automatic.
 */
export function canonicalSwaps(label: string, slots: readonly SwapSlotInfo[]): SwapState {
  if (label === NEUTRAL_LABEL) return AUTOMATIC;
  const has = slots.some((s) => s.slot === 'pose' && s.artwork.some((a) => a.id === label));
  return { ...AUTOMATIC, pose: has ? label : null };
}
