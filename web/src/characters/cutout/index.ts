/**
 * 2D cutout characters: layered SVG artwork driven by a RigFrame, with swappable mouth, eye, brow
 * and whole-face pose artwork.
 *
 * Usage: `const c = createCutoutCharacter('fox'); c.mount(el); loop: c.render(rig); … c.dispose();`
 */
import { CutoutRenderer, type EditableCutoutCharacter } from './CutoutRenderer';
import { FOX_ART } from './art/fox';
import { ROBOT_ART } from './art/robot';
import type { CutoutArt } from './art/types';

export type { EditableCutoutCharacter } from './CutoutRenderer';
export type { AnyArtworkDef } from './registry';
export type { ArtworkDef, EyeArtworkDef, PoseArtworkDef, CutoutArt } from './art/types';

const ARTS: readonly CutoutArt[] = [FOX_ART, ROBOT_ART];

/** Every built-in cutout character, in menu order. */
export const CUTOUT_CHARACTERS: readonly { readonly id: string; readonly displayName: string }[] = ARTS.map((a) => ({
  id: a.id,
  displayName: a.displayName,
}));

/**
 * A new, unmounted instance of the cutout character `id` (one of CUTOUT_CHARACTERS). Each call
 * returns an independent instance with its own swaps and custom artwork. Throws on an unknown id.
 */
export function createCutoutCharacter(id: string): EditableCutoutCharacter {
  const art = ARTS.find((a) => a.id === id);
  if (art === undefined) {
    throw new Error(`Unknown cutout character "${id}"; expected one of ${ARTS.map((a) => a.id).join(', ')}`);
  }
  return new CutoutRenderer(art);
}
