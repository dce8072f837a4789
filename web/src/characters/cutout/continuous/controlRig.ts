/**
 * What a cutout needs to be driven by a continuous rig instead of by artwork swaps: the rig (the
 * same StylisedRig the mesh characters use, so expression-database and retrieval code treats both
 * kinds alike), a pure deformation from control values to one affine matrix per rig part, and the
 * extra mouth artwork those matrices move. Pure: no DOM.
 *
 * Part names say SCREEN sides, as the renderer's layers do (eye-left is the screen-left eye). The
 * rig's controls say the character's OWN sides (rig.ts): own left is screen-right, so e.g. blinkL
 * moves LidScreenRight.
 */
import type { StylisedRig } from '../../mesh/stylised/rig';

/** Every part a control rig deforms, each with the frame its matrix maps from and into. */
export const RIG_PARTS = [
  // Eye, brow and mouth layers: part-local artwork → features frame (absolute, before parallax).
  'EyeScreenLeft', 'EyeScreenRight', 'BrowScreenLeft', 'BrowScreenRight', 'Mouth',
  // The eye artwork's data-role lid, lash and pupil: eye-local → eye-local. Pupils: scale only,
  // the renderer adds the gaze travel from the RigFrame.
  'LidScreenLeft', 'LidScreenRight', 'LashScreenLeft', 'LashScreenRight', 'PupilScreenLeft', 'PupilScreenRight',
  // The rig mouth's halves (mouth-local → mouth-local), each drawn for x ≥ 0 and mirrored for the left.
  'UpperLipScreenLeft', 'UpperLipScreenRight', 'LowerLipScreenLeft', 'LowerLipScreenRight', 'InteriorScreenLeft', 'InteriorScreenRight',
  // Groups in the fixed layers marked data-rig-part (absolute → absolute within their layer).
  'Nose', 'EarScreenLeft', 'EarScreenRight',
] as const;

export type RigPartName = (typeof RIG_PARTS)[number];

/** Offset of each part's matrix in a part buffer (six numbers per part). */
export const RigPart = Object.fromEntries(RIG_PARTS.map((n, i) => [n, 6 * i])) as Readonly<Record<RigPartName, number>>;
/** Length of a part buffer. */
export const RIG_PART_BUFFER_LENGTH = 6 * RIG_PARTS.length;

/** Which screen side a part sits on (centre parts move for both sides). */
export function rigPartSide(name: RigPartName): 'left' | 'right' | 'centre' {
  return name.endsWith('ScreenLeft') ? 'left' : name.endsWith('ScreenRight') ? 'right' : 'centre';
}

export function isRigPartName(name: string): name is RigPartName {
  return (RIG_PARTS as readonly string[]).includes(name);
}

export interface CutoutControlRig {
  /** The cutout art id this rig deforms (CutoutArt.id). */
  readonly artId: string;
  readonly rig: StylisedRig;
  /**
   * Markup added to the mouth layer (mouth-local frame) and shown instead of the mouth artwork in
   * control mode; its moving groups carry data-rig-part with a mouth RigPartName.
   */
  readonly mouthMarkup: string;
  /**
   * Fill `out` (RIG_PART_BUFFER_LENGTH) with every part's matrix for `controls` (rig order; each
   * clamped to [0, 1], NaN and missing values read as 0). Must not allocate: it runs per frame.
   */
  deformInto(controls: ArrayLike<number>, out: Float64Array): Float64Array;
}

/** A part buffer. */
export function createRigPartBuffer(): Float64Array {
  return new Float64Array(RIG_PART_BUFFER_LENGTH);
}
