/**
 * three.js mesh characters: "Face mesh" (the live MediaPipe face topology), "Mochi" (a
 * procedural creature driven by blendshape morph targets), "Semantic face" (the face model), and
 * the stylised characters Pip, Grumbold and Fennick (their own artist-named rigs, stylised/).
 */
import type { Character } from '../types';
import { FACE_MESH_ID, createFaceMeshCharacter } from './faceMeshCharacter';
import { MOCHI_ID, createMochiCharacter } from './mochiCharacter';
import { SEMANTIC_FACE_ID, createSemanticFaceCharacter } from './semanticFaceCharacter';
import { STYLISED_DESIGNS, createStylisedCharacter } from './stylised/stylisedCharacter';

export { FACE_MESH_ID } from './faceMeshCharacter';
export { MOCHI_ID } from './mochiCharacter';
export { SEMANTIC_FACE_ID } from './semanticFaceCharacter';
export { FENNICK_ID, GRUMBOLD_ID, PIP_ID } from './stylised/stylisedCharacter';
export { WEBGL_UNAVAILABLE_MESSAGE } from './meshStage';

/** The mesh characters, in menu order. */
export const MESH_CHARACTERS: readonly { readonly id: string; readonly displayName: string }[] = [
  { id: FACE_MESH_ID, displayName: 'Face mesh' },
  { id: MOCHI_ID, displayName: 'Mochi' },
  { id: SEMANTIC_FACE_ID, displayName: 'Semantic face' },
  ...STYLISED_DESIGNS.map(({ rig }) => ({ id: rig.id, displayName: rig.displayName })),
];

/** Create an unmounted mesh character by id; throws for an unknown id. */
export function createMeshCharacter(id: string): Character {
  switch (id) {
    case FACE_MESH_ID:
      return createFaceMeshCharacter();
    case MOCHI_ID:
      return createMochiCharacter();
    case SEMANTIC_FACE_ID:
      return createSemanticFaceCharacter();
    default: {
      const stylised = createStylisedCharacter(id);
      if (stylised) return stylised;
      throw new Error(`Unknown mesh character "${id}" (known: ${MESH_CHARACTERS.map((c) => c.id).join(', ')})`);
    }
  }
}
