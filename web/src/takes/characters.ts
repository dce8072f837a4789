/** Which characters a take can name: the ones this build of the app ships (cutouts and meshes). */
import { CUTOUT_CHARACTERS } from '../characters/cutout';
import { MESH_CHARACTERS } from '../characters/mesh';
import type { TakeCharacterRef } from './format';

export interface CharacterOption {
  readonly kind: 'cutout' | 'mesh';
  readonly id: string;
  readonly displayName: string;
}

export function allCharacters(): CharacterOption[] {
  return [
    ...CUTOUT_CHARACTERS.map((c) => ({ kind: 'cutout' as const, id: c.id, displayName: c.displayName })),
    ...MESH_CHARACTERS.map((c) => ({ kind: 'mesh' as const, id: c.id, displayName: c.displayName })),
  ];
}

/** Whether the character a take was recorded with still exists (a renamed or removed one does not). */
export function characterExists(ref: TakeCharacterRef): boolean {
  return allCharacters().some((c) => c.kind === ref.kind && c.id === ref.id);
}
