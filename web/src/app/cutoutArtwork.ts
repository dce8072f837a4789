/**
 * The cutout's artwork follows the decided expression: the canonical network's poses, or the
 * active set's bindings. Swapped only when the label changes (seed 000 [0094]), so the artwork
 * does not flicker while continuous motion keeps running.
 */
import { SWAP_SLOTS, type Character, type CutoutCharacter } from '../characters/types';
import { canonicalSwaps, swapsForLabel, type ExpressionBindings, type SwapTracker } from '../characters/expressionBindings';

export class CutoutArtwork {
  private shown: SwapTracker = { label: null };
  private current: ExpressionBindings = {};

  get bindings(): ExpressionBindings {
    return this.current;
  }

  setBindings(bindings: ExpressionBindings) {
    this.current = bindings;
    this.reset();
  }

  /** Forget what is shown, so the next label applies even if it is the same (new characters, model, take). */
  reset() {
    this.shown = { label: null };
  }

  /** Show `label` on the characters' cutout, if there is one and the label changed. */
  show(characters: readonly Character[], label: string, canonical = false) {
    const cutout = characters.find((c): c is CutoutCharacter => c.kind === 'cutout');
    if (!cutout) return;
    // The key keeps the two sources apart, so switching between them re-applies.
    const key = canonical ? `canonical:${label}` : label;
    if (this.shown.label === key) return;
    this.shown = { label: key };
    const swaps = canonical ? canonicalSwaps(label, cutout.slots) : swapsForLabel(label, this.current, cutout.slots);
    if (swaps) for (const slot of SWAP_SLOTS) cutout.setSwap(slot, swaps[slot]);
  }
}
