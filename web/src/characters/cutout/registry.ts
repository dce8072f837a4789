/**
 * Per-character artwork registry: slot → ordered list of artwork. Starts from the character's
 * built-in art and accepts custom artwork later (e.g. user-drawn expressions), so nothing else keys
 * on a fixed list of ids.
 */
import { CANONICAL_EXPRESSIONS, SWAP_SLOTS, type SwapSlot, type SwapSlotInfo } from '../types';
import { REQUIRED_ARTWORK, type ArtworkDef, type CutoutArt, type EyeArtworkDef, type PoseArtworkDef } from './art/types';

const ARTWORK_ID_PATTERN = /^[A-Za-z0-9_-]+$/;

/** Artwork as accepted by addArtwork: pose artwork may carry part ids, eye artwork a `blinks` flag. */
export type AnyArtworkDef = ArtworkDef & Partial<Pick<EyeArtworkDef, 'blinks'>> & Partial<Omit<PoseArtworkDef, keyof ArtworkDef>>;

/** Throw unless `slot` is one of SWAP_SLOTS (guards calls from untyped code, e.g. the UI or a take file). */
export function assertSwapSlot(slot: string): asserts slot is SwapSlot {
  if (!(SWAP_SLOTS as readonly string[]).includes(slot)) {
    throw new Error(`Unknown swap slot "${slot}"; expected one of ${SWAP_SLOTS.join(', ')}`);
  }
}

export class ArtworkRegistry {
  private readonly bySlot = new Map<SwapSlot, Map<string, AnyArtworkDef>>();
  private slotInfoCache: readonly SwapSlotInfo[] | null = null;

  constructor(readonly characterId: string) {
    for (const s of SWAP_SLOTS) this.bySlot.set(s, new Map());
  }

  /** A registry holding `art`'s built-in artwork; throws when required ids or canonical poses are missing. */
  static fromArt(art: CutoutArt): ArtworkRegistry {
    const reg = new ArtworkRegistry(art.id);
    // Parts first: poses refer to them.
    for (const a of art.mouth) reg.add('mouth', a);
    for (const a of art.eyes) reg.add('eyes', a);
    for (const a of art.brows) reg.add('brows', a);
    for (const a of art.poses) reg.add('pose', a);
    for (const slot of ['mouth', 'eyes', 'brows'] as const) {
      for (const id of REQUIRED_ARTWORK[slot]) {
        if (!reg.has(slot, id)) throw new Error(`Cutout "${art.id}" lacks required ${slot} artwork "${id}"`);
      }
    }
    for (const e of CANONICAL_EXPRESSIONS) {
      if (!reg.has('pose', e)) throw new Error(`Cutout "${art.id}" lacks a pose for canonical expression "${e}"`);
    }
    return reg;
  }

  /** Register artwork in `slot`. Throws on a bad or duplicate id, or a pose naming unknown part artwork. */
  add(slot: SwapSlot, def: AnyArtworkDef): void {
    this.validate(slot, def);
    this.bySlot.get(slot)!.set(def.id, def);
    this.slotInfoCache = null;
  }

  /** Throw exactly when add(slot, def) would, without adding. */
  validate(slot: SwapSlot, def: AnyArtworkDef): void {
    assertSwapSlot(slot);
    if (!ARTWORK_ID_PATTERN.test(def.id)) {
      throw new Error(`Artwork id "${def.id}" is invalid: use letters, digits, "-" and "_" only`);
    }
    const map = this.bySlot.get(slot)!;
    if (map.has(def.id)) throw new Error(`Cutout "${this.characterId}" already has ${slot} artwork "${def.id}"`);
    if (slot === 'pose') {
      for (const part of ['mouth', 'eyes', 'brows'] as const) {
        const ref = def[part];
        if (ref !== undefined && !this.has(part, ref)) {
          throw new Error(`Pose "${def.id}" of cutout "${this.characterId}" uses unknown ${part} artwork "${ref}"`);
        }
      }
    }
  }

  has(slot: SwapSlot, id: string): boolean {
    return this.bySlot.get(slot)?.has(id) ?? false;
  }

  /** The artwork `id` in `slot`; throws a message listing what exists when it is unknown. */
  get(slot: SwapSlot, id: string): AnyArtworkDef {
    assertSwapSlot(slot);
    const def = this.bySlot.get(slot)!.get(id);
    if (def === undefined) {
      const known = [...this.bySlot.get(slot)!.keys()].join(', ');
      throw new Error(`Cutout "${this.characterId}" has no ${slot} artwork "${id}"; available: ${known}`);
    }
    return def;
  }

  /** Artwork in `slot`, in registration order. */
  list(slot: SwapSlot): readonly AnyArtworkDef[] {
    return [...this.bySlot.get(slot)!.values()];
  }

  /** Whether eye artwork `id` has lids that follow eye openness (false for unknown ids). */
  eyeBlinks(id: string): boolean {
    return this.bySlot.get('eyes')!.get(id)?.blinks === true;
  }

  /** Slot descriptions for the UI; the same array until artwork is added. */
  slotInfo(): readonly SwapSlotInfo[] {
    if (this.slotInfoCache === null) {
      this.slotInfoCache = SWAP_SLOTS.map((slot) => ({
        slot,
        artwork: this.list(slot).map((a) => ({ id: a.id, label: a.label })),
      }));
    }
    return this.slotInfoCache;
  }
}
