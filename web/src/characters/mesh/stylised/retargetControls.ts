/**
 * What a stylised character shows in each retarget mode (seed 001, issue 13 item 7): the database
 * pose as is (perceptual), or that pose with the performer's live jaw and lids on top (blend), so
 * the character keeps the matched expression and still talks and blinks. Pure, for tests.
 */
import type { RetargetPose } from '../../../rig/retarget';

/** Where the rig's jaw and blink controls sit (StylisedRig.roles, as indices). */
export interface RoleIndex {
  readonly jaw: number;
  readonly blinkL: number;
  readonly blinkR: number;
}

/**
 * Fill `out` with the controls for `pose`; `live` holds the geometric mapping's controls for the
 * same frame (auto-blink already in). Returns whether the gaze follows the performer (blend) or
 * rests ahead (perceptual).
 */
export function composeRetargetControls(out: Float32Array, live: Float32Array, pose: RetargetPose, roles: RoleIndex, autoBlink: boolean): boolean {
  for (let k = 0; k < out.length; k++) out[k] = pose.controls[k];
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
