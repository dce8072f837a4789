/** Every stylised rig, in menu order (Pip, Grumbold, Fennick). Pure: no three.js, no DOM. */
import { FENNICK_RIG } from './fennickRig';
import { GRUMBOLD_RIG } from './grumboldRig';
import { PIP_RIG } from './pipRig';
import type { StylisedRig } from './rig';

export { FENNICK_RIG } from './fennickRig';
export { GRUMBOLD_RIG } from './grumboldRig';
export { PIP_RIG } from './pipRig';

export const STYLISED_RIGS: readonly StylisedRig[] = [PIP_RIG, GRUMBOLD_RIG, FENNICK_RIG];

/** A stylised rig by character id, or null. */
export function stylisedRig(id: string): StylisedRig | null {
  return STYLISED_RIGS.find((r) => r.id === id) ?? null;
}
