/**
 * 2D cutout characters: layered SVG artwork driven by a RigFrame, with swappable mouth, eye, brow
 * and whole-face pose artwork.
 *
 * Usage: `const c = createCutoutCharacter('fox'); c.mount(el); loop: c.render(rig); … c.dispose();`
 */
import { CutoutRenderer, type ControllableCutoutCharacter, type EditableCutoutCharacter } from './CutoutRenderer';
import { FOX_ART } from './art/fox';
import { ROBOT_ART } from './art/robot';
import type { CutoutArt } from './art/types';
import type { CutoutControlRig } from './continuous/controlRig';
import { FOX_CONTROL_RIG } from './continuous/foxDeform';

export type { ControllableCutoutCharacter, EditableCutoutCharacter } from './CutoutRenderer';
export type { CutoutControlRig } from './continuous/controlRig';
export { FOX_RIG } from './continuous/foxRig';
export { foxLandmarkPositionsInto, landmarks2dIntoMeshArray, FOX_LANDMARK_COUNT } from './continuous/foxLandmarks';
export type { AnyArtworkDef } from './registry';
export type { ArtworkDef, EyeArtworkDef, PoseArtworkDef, CutoutArt } from './art/types';

const ARTS: readonly CutoutArt[] = [FOX_ART, ROBOT_ART];
/** Cutouts that also have a continuous rig (seed 001 retargets onto these). */
const CONTROL_RIGS: readonly CutoutControlRig[] = [FOX_CONTROL_RIG];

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

/** Every cutout character with a continuous rig: its id and the rig (StylisedRig, as the mesh characters'). */
export const CONTROLLABLE_CUTOUTS: readonly { readonly id: string; readonly rig: CutoutControlRig['rig'] }[] = CONTROL_RIGS.map((c) => ({ id: c.artId, rig: c.rig }));

/**
 * Like createCutoutCharacter, for a cutout with a continuous rig (CONTROLLABLE_CUTOUTS): the
 * instance also accepts setControls(values), see ControllableCutoutCharacter. Throws for others.
 */
export function createControllableCutout(id: string): ControllableCutoutCharacter {
  const control = CONTROL_RIGS.find((c) => c.artId === id);
  const art = ARTS.find((a) => a.id === id);
  if (control === undefined || art === undefined) {
    throw new Error(`Cutout "${id}" has no continuous rig; expected one of ${CONTROL_RIGS.map((c) => c.artId).join(', ')}`);
  }
  return new CutoutRenderer(art, control);
}
