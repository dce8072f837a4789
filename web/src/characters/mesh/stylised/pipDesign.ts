/**
 * Pip, as drawn: a wide round mint head, huge low-set eyes, a button nose, a tiny mouth and
 * blushing cheeks. Pure data (design.ts).
 */
import { blink, otherSide, smile, squint, type MorphEffect, type StylisedDesign } from './design';
import { PIP_RIG, type PipControl } from './pipRig';

/** Own-left recipes of the L / R control pairs; the R ones are these mirrored. */
const LEFT = {
  browUpL: [{ kind: 'brow', side: 1, inner: [0, 0.07], outer: [0, 0.09] }],
  browAngryL: [{ kind: 'brow', side: 1, inner: [-0.03, -0.08], outer: [0, 0.015] }],
  lidsWideL: [
    { kind: 'lid', side: 1, lid: 'upper', close: -0.45 },
    { kind: 'lid', side: 1, lid: 'lower', close: -0.2 },
  ],
  frownL: [{ kind: 'corner', side: 1, dx: 0.005, dy: -0.045, drag: 0.4 }],
} satisfies Record<string, readonly MorphEffect[]>;

export const PIP_DESIGN: StylisedDesign<PipControl> = {
  rig: PIP_RIG,
  skin: { base: 0x9fdcc6, zones: [{ x: 0, y: -0.28, sx: 0.5, sy: 0.38, color: 0xc3ecdc }] },
  head: { rx: 1.05, ryTop: 1, ryBottom: 0.8, rz: 0.9, taper: 0.15, bumps: [{ x: 0.45, y: -0.35, sx: 0.2, sy: 0.15, height: 0.03, mirror: true }], rows: 56, cols: 72 },
  eye: {
    x: 0.4,
    y: 0,
    radius: 0.3,
    sink: 0.6,
    yawRad: 0.16,
    tiltRad: 0,
    upper: 50,
    lower: -48,
    corner: -4,
    cornerAzimuth: 74,
    irisDeg: 38,
    pupilDeg: 19,
    irisColor: 0x2f7f9a,
    pupilColor: 0x0f1a20,
    scleraColor: 0xffffff,
    lashColor: 0x1e2a33,
  },
  brow: { inner: [0.2, 0.43], outer: [0.56, 0.45], arch: 0.05, thickness: 0.022, outerThickness: 0.6, lift: 0.012, color: 0x2e4a40 },
  mouth: {
    y: -0.5,
    width: 0.085,
    upper: 0.014,
    lower: 0.02,
    curve: 0.012,
    lipColor: 0xd9798a,
    interiorColor: 0x5a1f2e,
    teethColor: null,
    tongueColor: 0xe0707a,
    hinge: [-0.32, -0.15],
    jawRad: 0.14,
  },
  nose: { y: -0.27, radii: [0.04, 0.03, 0.03], embed: 0.4, color: 0x7fbfa8 },
  ears: null,
  blush: { x: 0.58, y: -0.32, radii: [0.1, 0.06], color: 0xf2a0a8 },
  neck: { radius: 0.26, z: -0.1, color: 0x8fcab5 },
  morphs: {
    browUpL: LEFT.browUpL,
    browUpR: otherSide(LEFT.browUpL),
    browWorry: [{ kind: 'brow', side: 0, inner: [-0.005, 0.08], outer: [0, -0.02] }],
    browAngryL: LEFT.browAngryL,
    browAngryR: otherSide(LEFT.browAngryL),
    lidsWideL: LEFT.lidsWideL,
    lidsWideR: otherSide(LEFT.lidsWideL),
    blinkL: blink(1),
    blinkR: blink(-1),
    squintL: squint(1, 0.12, 0.03, 0.01),
    squintR: squint(-1, 0.12, 0.03, 0.01),
    jawDrop: [{ kind: 'jaw', amount: 1 }],
    mouthOh: [{ kind: 'round', squeeze: 0.3, open: 0.025, push: 0.04 }],
    grinL: smile(1, 0.03, 0.045, 0.025, 0.01),
    grinR: smile(-1, 0.03, 0.045, 0.025, 0.01),
    frownL: LEFT.frownL,
    frownR: otherSide(LEFT.frownL),
    mouthTense: [
      { kind: 'corner', side: 0, dx: 0.045, dy: -0.012, drag: 0.4 },
      { kind: 'lowerLip', side: 0, dy: -0.015, dz: 0 },
    ],
    noseScrunch: [
      { kind: 'nose', side: 0, dy: 0.03, widen: 0.25 },
      { kind: 'upperLip', side: 0, dy: 0.015 },
      { kind: 'lid', side: 0, lid: 'lower', close: 0.2 },
    ],
    cheeksPuffed: [
      { kind: 'cheek', side: 0, dy: 0, puff: 0.09 },
      { kind: 'round', squeeze: 0.15, open: 0, push: 0.01 },
    ],
  },
  view: { halfWidth: 1.3, halfHeight: 1.3, offsetY: 0 },
};
