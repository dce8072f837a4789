/** RigFrame builders for tests and previews: a face at rest, with chosen channels overridden. */
import { BLENDSHAPE_NAMES, type BlendshapeName } from '../geometry/blendshapes';
import type { RigFrame } from '../characters/types';

function zeroBlendshapes(): Record<BlendshapeName, number> {
  const out = {} as Record<BlendshapeName, number>;
  for (const n of BLENDSHAPE_NAMES) out[n] = 0;
  return out;
}

/** A tracked face exactly at its rest pose. */
export function restRig(overrides: Partial<RigFrame> = {}): RigFrame {
  return {
    timestampMs: 0,
    faceFound: true,
    headOffsetX: 0,
    headOffsetY: 0,
    headScale: 1,
    headRollRad: 0,
    headYawRad: 0,
    headPitchRad: 0,
    eyeOpenScreenLeft: 1,
    eyeOpenScreenRight: 1,
    autoBlink: false,
    gazeX: 0,
    gazeY: 0,
    jawOpen: 0,
    mouthSmile: 0,
    mouthFrown: 0,
    mouthPucker: 0,
    mouthFunnel: 0,
    mouthStretch: 0,
    mouthShiftX: 0,
    browRaiseScreenLeft: 0,
    browRaiseScreenRight: 0,
    blendshapes: zeroBlendshapes(),
    landmarksScreen: null,
    sourceAspect: 4 / 3,
    ...overrides,
  };
}

/** A rest rig whose blendshapes are overridden by name (other channels untouched). */
export function rigWithBlendshapes(scores: Partial<Record<BlendshapeName, number>>, overrides: Partial<RigFrame> = {}): RigFrame {
  return restRig({ blendshapes: { ...zeroBlendshapes(), ...scores }, ...overrides });
}
