/**
 * The fox's deformation: control values (FOX_RIG order) → one matrix per rig part (controlRig.ts),
 * applied to the neutral artwork. Pure and allocation-free, since the renderer runs it per frame
 * and the landmark code runs it per database entry.
 *
 * Every amount below is the part's travel at control 1, in viewBox px (or a fraction), picked so
 * each control reads clearly on its own and full key poses stay inside the face.
 */
import { FOX_ART, FOX_FACE } from '../art/fox';
import { affineY, setAffine, setRotateScaleAbout, unit } from './affine';
import { RigPart, type CutoutControlRig } from './controlRig';
import { FOX_MOUTH_MARKUP, LOWER_LIP_DEPTH, MOUTH_HALF_WIDTH, MOUTH_REST_CORNER_Y } from './foxMouthArt';
import { FOX_RIG } from './foxRig';

const LAYOUT = FOX_ART.layout;
const I = FOX_RIG.controlIndex;

const EAR = { backRad: 0.5, backShrink: 0.1, perkRad: 0.14, perkGrow: 0.1 } as const;
const BROW = { lift: 12, angryDrop: 4, angryIn: 3, angryTilt: 0.35, sorrowTilt: 0.4, sorrowLift: 1 } as const;
/** Tilts are the lid edge's slope (px down per px towards the nose); 0.3 is the most the lid rect covers without a gap. */
const EYE = {
  wideUp: 4, wideDown: 2, wideOut: 0.08, squintUp: 11, pupilShrink: 0.3, glareClose: 0.2, glareTilt: 0.28, droopClose: 0.25, droopTilt: 0.22,
  /** A blink also flattens the eye towards a line below its middle, so a shut eye reads as a slit, not a blank disc. */
  blinkFlatten: 0.6, blinkLineY: 8,
} as const;
const MOUTH = {
  jawDrop: 28, cornerJaw: 3, smileUp: 9, smileOut: 7, frownDown: 9, frownIn: 1, stretchOut: 6, stretchDown: 2, stretchLower: 3,
  roundIn: 8, roundUp: 3, roundLower: 4, snarlLift: 5, pressIn: 2, pressFlat: 0.6,
  /** With mouthRound the corners sink to this fraction of the opening, so the mouth closes round at both ends. */
  roundCornerSink: 0.45,
  /** Share of the opening the lower lip's crescent takes (up to its drawn depth): more share, rounder bottom. */
  crescentShare: 0.6,
} as const;
const NOSE = { snarlLift: 4, snarlWiden: 0.08, snarlSquash: 0.06, pivotY: 224 } as const;

/** The lid rect of the 'open' eye (art/fox.ts liveEye): its top edge and height, eye-local. */
export const LID_TOP = -FOX_FACE.eyeRy - 1;
export const LID_HEIGHT = 2 * FOX_FACE.eyeRy + 2;

/** The controls and parts of one screen side. Screen-left is the character's own right. */
interface Side {
  readonly mirror: 1 | -1;
  readonly browUp: number;
  readonly browAngry: number;
  readonly blink: number;
  readonly squint: number;
  readonly smile: number;
  readonly frown: number;
  readonly eyeX: number;
  readonly browX: number;
  readonly eye: number;
  readonly lid: number;
  readonly lash: number;
  readonly pupil: number;
  readonly brow: number;
  readonly upperLip: number;
  readonly lowerLip: number;
  readonly interior: number;
  readonly ear: number;
}

const P = RigPart;
const SCREEN_LEFT: Side = {
  mirror: 1, browUp: I.browUpR, browAngry: I.browAngryR, blink: I.blinkR, squint: I.squintR, smile: I.smileR, frown: I.frownR,
  eyeX: LAYOUT.eyeLeftX, browX: LAYOUT.browLeftX,
  eye: P.EyeScreenLeft, lid: P.LidScreenLeft, lash: P.LashScreenLeft, pupil: P.PupilScreenLeft, brow: P.BrowScreenLeft,
  upperLip: P.UpperLipScreenLeft, lowerLip: P.LowerLipScreenLeft, interior: P.InteriorScreenLeft, ear: P.EarScreenLeft,
};
const SCREEN_RIGHT: Side = {
  mirror: -1, browUp: I.browUpL, browAngry: I.browAngryL, blink: I.blinkL, squint: I.squintL, smile: I.smileL, frown: I.frownL,
  eyeX: LAYOUT.eyeRightX, browX: LAYOUT.browRightX,
  eye: P.EyeScreenRight, lid: P.LidScreenRight, lash: P.LashScreenRight, pupil: P.PupilScreenRight, brow: P.BrowScreenRight,
  upperLip: P.UpperLipScreenRight, lowerLip: P.LowerLipScreenRight, interior: P.InteriorScreenRight, ear: P.EarScreenRight,
};

/** The lid's lower edge at eye-local `x` (eye-local y, before clipping to the eye white). */
export function lidEdgeY(parts: Float64Array, lid: number, x: number): number {
  return affineY(parts, lid, x, LID_TOP + LID_HEIGHT);
}

function eyeAndBrowInto(out: Float64Array, k: ArrayLike<number>, s: Side): void {
  const wide = unit(k[I.lidsWide]);
  const sorrow = unit(k[I.browSorrow]);
  const angry = unit(k[s.browAngry]);
  const ry = FOX_FACE.eyeRy;
  // The white's top rises with lidsWide, its bottom comes up with the squint; the clip follows.
  const blink = unit(k[s.blink]);
  const flat = 1 - EYE.blinkFlatten * blink;
  const top = EYE.blinkLineY + flat * (-ry - EYE.wideUp * wide - EYE.blinkLineY);
  const bottom = EYE.blinkLineY + flat * (ry + EYE.wideDown * wide - EYE.squintUp * unit(k[s.squint]) - EYE.blinkLineY);
  const sx = 1 + EYE.wideOut * wide;
  setAffine(out, s.eye, s.mirror * sx, 0, 0, (bottom - top) / (2 * ry), s.eyeX, LAYOUT.eyeY + (top + bottom) / 2);

  // Lid: scaled down from its top edge by the closure, its edge tilted (+ = inner corner lower).
  // Eyes opened wide lift the lids clear of the brows' glare and droop (fear: wide eyes under worried brows).
  const close = unit(blink + (1 - wide) * (EYE.glareClose * angry + EYE.droopClose * sorrow));
  const tilt = EYE.glareTilt * angry - EYE.droopTilt * sorrow;
  setAffine(out, s.lid, 1, tilt, 0, close, 0, LID_TOP * (1 - close));
  setAffine(out, s.lash, 1, tilt, 0, 1, 0, close * LID_HEIGHT);
  const pupil = 1 - EYE.pupilShrink * wide;
  setAffine(out, s.pupil, pupil, 0, 0, pupil, 0, 0);

  // Brow: lift, tilt about its middle (+ = inner end down), slide towards the nose; then mirror and place.
  const browTilt = BROW.angryTilt * angry - BROW.sorrowTilt * sorrow;
  const dy = -BROW.lift * unit(k[s.browUp]) + BROW.angryDrop * angry - BROW.sorrowLift * sorrow;
  setAffine(out, s.brow, s.mirror, browTilt, 0, 1, s.browX + s.mirror * BROW.angryIn * angry, LAYOUT.browY + dy);
}

function earInto(out: Float64Array, k: ArrayLike<number>, s: Side): void {
  const back = unit(k[I.earsBack]);
  const perk = unit(k[I.earsPerk]);
  // For the screen-left ear clockwise (+) turns the tip in; the screen-right ear mirrors it.
  const rad = s.mirror * (EAR.perkRad * perk - EAR.backRad * back);
  const pivotX = s.mirror === 1 ? FOX_FACE.earPivot[0] : 2 * LAYOUT.headPivotX - FOX_FACE.earPivot[0];
  setRotateScaleAbout(out, s.ear, rad, 1 + EAR.perkGrow * perk - EAR.backShrink * back, pivotX, FOX_FACE.earPivot[1]);
}

/**
 * One mouth half: its corner moves (dx out, cornerY), the centre of the upper lip and the lower
 * chord move with the centred controls; see foxMouthArt.ts for the frames.
 */
function mouthHalfInto(out: Float64Array, k: ArrayLike<number>, s: Side, upperY: number, chordY: number, crescent: number, upperFlat: number): void {
  const W = MOUTH_HALF_WIDTH;
  const smile = unit(k[s.smile]);
  const frown = unit(k[s.frown]);
  const stretch = unit(k[I.lipsStretch]);
  const round = unit(k[I.mouthRound]);
  const open = chordY + crescent * LOWER_LIP_DEPTH - upperY;
  const dx = MOUTH.smileOut * smile + MOUTH.stretchOut * stretch - MOUTH.roundIn * round - MOUTH.pressIn * unit(k[I.lipsPress]) - MOUTH.frownIn * frown;
  const cornerY = MOUTH_REST_CORNER_Y - MOUTH.smileUp * smile + MOUTH.frownDown * frown + MOUTH.stretchDown * stretch
    + MOUTH.cornerJaw * unit(k[I.jawDrop]) + MOUTH.roundCornerSink * round * open;
  // The drawings are for the screen-right half (+x); the screen-left half is mirrored.
  const a = -s.mirror * ((W + dx) / W);
  setAffine(out, s.upperLip, a, (cornerY - upperY) / W, 0, upperFlat, 0, upperY);
  setAffine(out, s.interior, a, (cornerY - upperY) / W, 0, chordY - upperY, 0, upperY);
  setAffine(out, s.lowerLip, a, (cornerY - chordY) / W, 0, crescent, 0, chordY);
}

/** Fill `out` with every rig part's matrix for the fox at `controls` (FOX_RIG order). */
export function foxDeformInto(controls: ArrayLike<number>, out: Float64Array): Float64Array {
  const k = controls;
  eyeAndBrowInto(out, k, SCREEN_LEFT);
  eyeAndBrowInto(out, k, SCREEN_RIGHT);
  earInto(out, k, SCREEN_LEFT);
  earInto(out, k, SCREEN_RIGHT);

  const snarl = unit(k[I.snarl]);
  const round = unit(k[I.mouthRound]);
  const nx = 1 + NOSE.snarlWiden * snarl;
  const ny = 1 - NOSE.snarlSquash * snarl;
  const cx = FOX_FACE.nose.bottomX;
  setAffine(out, P.Nose, nx, 0, 0, ny, cx * (1 - nx), NOSE.pivotY * (1 - ny) - NOSE.snarlLift * snarl);

  setAffine(out, P.Mouth, 1, 0, 0, 1, LAYOUT.mouthX, LAYOUT.mouthY);
  // The upper lip's centre and the lower lip line's centre; the lower lip's crescent takes a share
  // of the gap and the interior triangle the rest (chordY is where they meet).
  const upperY = -MOUTH.snarlLift * snarl - MOUTH.roundUp * round;
  const lowerY = MOUTH.jawDrop * unit(k[I.jawDrop]) + MOUTH.roundLower * round + MOUTH.stretchLower * unit(k[I.lipsStretch]);
  const crescent = Math.min(LOWER_LIP_DEPTH, MOUTH.crescentShare * (lowerY - upperY)) / LOWER_LIP_DEPTH;
  const chordY = lowerY - crescent * LOWER_LIP_DEPTH;
  const upperFlat = 1 - MOUTH.pressFlat * unit(k[I.lipsPress]);
  mouthHalfInto(out, k, SCREEN_LEFT, upperY, chordY, crescent, upperFlat);
  mouthHalfInto(out, k, SCREEN_RIGHT, upperY, chordY, crescent, upperFlat);
  return out;
}

/** The fox's control rig, for CutoutRenderer's control mode. */
export const FOX_CONTROL_RIG: CutoutControlRig = {
  artId: FOX_ART.id,
  rig: FOX_RIG,
  mouthMarkup: FOX_MOUTH_MARKUP,
  deformInto: foxDeformInto,
};
