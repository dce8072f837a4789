/** RigFrame builders for tests and previews: a face at rest, with chosen channels overridden. */
import { BLENDSHAPE_NAMES, type BlendshapeName } from '../geometry/blendshapes';
import { restRigFrame } from '../rig/rig';
import type { RigFrame } from '../rig/rigFrame';

/** A tracked face exactly at its rest pose. */
export const restRig = restRigFrame;

/** A rest rig whose blendshapes are overridden by name (other channels untouched). */
export function rigWithBlendshapes(scores: Partial<Record<BlendshapeName, number>>, overrides: Partial<RigFrame> = {}): RigFrame {
  const blendshapes = Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, scores[n] ?? 0])) as Record<BlendshapeName, number>;
  return restRigFrame({ blendshapes, ...overrides });
}
