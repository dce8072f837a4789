/**
 * What characters are: the Character interface every renderer implements, the cutout's swap
 * slots, and the RigFrame they render from (defined with the rig, rig/rigFrame.ts).
 */
import type { RigFrame } from '../rig/rigFrame';

export type { RigFrame } from '../rig/rigFrame';

/** The slots of a cutout whose artwork can be swapped. */
export type SwapSlot = 'pose' | 'mouth' | 'eyes' | 'brows';

export const SWAP_SLOTS: readonly SwapSlot[] = ['pose', 'mouth', 'eyes', 'brows'];

/** The seven canonical expressions (seed 000, DeepExpr): every cutout has a whole-face pose for each. */
export const CANONICAL_EXPRESSIONS = ['anger', 'disgust', 'fear', 'joy', 'neutral', 'sadness', 'surprise'] as const;
export type CanonicalExpression = (typeof CANONICAL_EXPRESSIONS)[number];

/** One piece of swappable artwork in a slot. */
export interface ArtworkInfo {
  readonly id: string;
  readonly label: string;
}

export interface SwapSlotInfo {
  readonly slot: SwapSlot;
  readonly artwork: readonly ArtworkInfo[];
}

/**
 * Which artwork each slot shows. `null` means "automatic": the character picks from the continuous
 * channels (e.g. mouth shape from jaw and smile). A later stage (recognised expressions) pins slots.
 */
export type SwapState = Readonly<Record<SwapSlot, string | null>>;

/** Semantic state a character reports for UI and tests (also written as data-* attributes on its root). */
export type CharacterDebugState = Readonly<Record<string, string | number>>;

/** How a character is mounted; the live app passes none. */
export interface MountOptions {
  /**
   * The caller awaits prepare() before the first render (the offscreen exporter): mount only sets
   * up the DOM and leaves the heavy work (building geometry, compiling shaders, the first draw) to
   * prepare(), so no single task blocks the page. Characters without prepare() ignore it.
   */
  readonly deferSetup?: boolean;
}

export interface Character {
  readonly id: string;
  readonly displayName: string;
  readonly kind: 'cutout' | 'mesh';
  /** Create the character's own DOM (an <svg> or a <canvas>) inside the container. */
  mount(container: HTMLElement, options?: MountOptions): void;
  /**
   * After a mount with `deferSetup`: do the set-up mount left out, spread over several tasks, and
   * resolve once render() draws the character. Characters without it are ready after mount.
   */
  prepare?(): Promise<void>;
  /** Draw one frame; called from the renderer's animation loop. Must not allocate per call on the hot path. */
  render(rig: RigFrame): void;
  /** The container changed size (CSS pixels). */
  resize(widthPx: number, heightPx: number): void;
  /** Semantic state after the last render. */
  debugState(): CharacterDebugState;
  /** Remove the DOM and free GPU resources. */
  dispose(): void;
}

export interface CutoutCharacter extends Character {
  readonly kind: 'cutout';
  /** Every slot with the artwork it offers (the seven canonical poses at least, and room for custom ones). */
  readonly slots: readonly SwapSlotInfo[];
  /** Show `artworkId` in `slot`, or hand the slot back to automatic choice with null. Unknown ids throw. */
  setSwap(slot: SwapSlot, artworkId: string | null): void;
  getSwaps(): SwapState;
}
