/**
 * What a stylised character shows in each retarget mode (seed 001, issue 13 item 7): the database
 * pose as is (perceptual), or that pose with the performer's live jaw and lids on top (blend), so
 * the character keeps the matched expression and still talks and blinks; or the rig regressor's
 * controls with, for every control the geometry measures directly (jaw, lids, brows, mouth
 * corners), the larger of the network's and the geometric mapping's value (regressed: seed 002
 * §4.2 combines them so). Pure, for tests.
 */
import type { RetargetPose } from '../../../rig/retarget';
import type { BlendshapeName } from '../../../geometry/blendshapes';
import type { StylisedRig } from './rig';

/** The blendshapes that read the face's geometry directly: jaw, lids, brows, mouth corners. */
export const MEASURED_BLENDSHAPES: readonly BlendshapeName[] = [
  'jawOpen', 'eyeBlinkLeft', 'eyeBlinkRight', 'eyeWideLeft', 'eyeWideRight', 'eyeSquintLeft', 'eyeSquintRight',
  'browDownLeft', 'browDownRight', 'browInnerUp', 'browOuterUpLeft', 'browOuterUpRight',
  'mouthSmileLeft', 'mouthSmileRight', 'mouthFrownLeft', 'mouthFrownRight',
];

/** Indices of the rig's controls whose geometric mapping reads a measured blendshape (positively). */
export function measuredControls(rig: StylisedRig): number[] {
  const measured = new Set<string>(MEASURED_BLENDSHAPES);
  return rig.controlNames.flatMap((name, i) => (rig.mapping[name].terms.some(([b, w]) => w > 0 && measured.has(b)) ? [i] : []));
}

/** Where the rig's jaw and blink controls sit (StylisedRig.roles, as indices). */
export interface RoleIndex {
  readonly jaw: number;
  readonly blinkL: number;
  readonly blinkR: number;
  /** measuredControls(rig): where regressed mode takes the larger of network and geometry. */
  readonly measured: readonly number[];
}

/**
 * Fill `out` with the controls for `pose`; `live` holds the geometric mapping's controls for the
 * same frame (auto-blink already in). Returns whether the gaze follows the performer (blend) or
 * rests ahead (perceptual).
 */
export function composeRetargetControls(out: Float32Array, live: Float32Array, pose: RetargetPose, roles: RoleIndex, autoBlink: boolean): boolean {
  for (let k = 0; k < out.length; k++) out[k] = pose.controls[k];
  if (pose.mode === 'regressed') {
    for (const k of roles.measured) out[k] = Math.max(out[k], live[k]);
    return true;
  }
  if (pose.mode === 'blend') {
    out[roles.jaw] = live[roles.jaw];
    // A heavy-lidded pose stays heavy, and a blink still closes the eyes.
    out[roles.blinkL] = Math.max(out[roles.blinkL], live[roles.blinkL]);
    out[roles.blinkR] = Math.max(out[roles.blinkR], live[roles.blinkR]);
    return true;
  }
  // Perceptual: the pose alone, but an untrackable eye still auto-blinks (no character stares forever).
  if (autoBlink) {
    out[roles.blinkL] = live[roles.blinkL];
    out[roles.blinkR] = live[roles.blinkR];
  }
  return false;
}
