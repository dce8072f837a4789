/**
 * Fennick, as drawn: an orange fox head with a long white-furred muzzle, a black nose on the
 * snout's tip, slanted amber eyes and tall black-tipped ears. Pure data.
 */
import { blink, otherSide, smile, squint, type MorphEffect, type StylisedDesign } from './design';
import { FENNICK_RIG, type FennickControl } from './fennickRig';

const CREAM = 0xfbf3e6;

/** Own-left recipes of the L / R control pairs; the R ones are these mirrored. */
const LEFT = {
  browUpL: [{ kind: 'brow', side: 1, inner: [0, 0.055], outer: [0, 0.06] }],
  browFurrowL: [{ kind: 'brow', side: 1, inner: [-0.02, -0.055], outer: [0, 0] }],
  mouthDownL: [{ kind: 'corner', side: 1, dx: 0, dy: -0.045, drag: 0.4 }],
} satisfies Record<string, readonly MorphEffect[]>;

export const FENNICK_DESIGN: StylisedDesign<FennickControl> = {
  rig: FENNICK_RIG,
  skin: {
    base: 0xe07a2e,
    zones: [
      { x: 0, y: -0.45, sx: 0.3, sy: 0.2, color: CREAM },
      { x: 0.4, y: -0.4, sx: 0.25, sy: 0.17, color: CREAM, mirror: true },
    ],
  },
  head: {
    rx: 0.9,
    ryTop: 0.82,
    ryBottom: 0.78,
    rz: 0.8,
    taper: 0.3,
    bumps: [
      { x: 0, y: -0.32, sx: 0.2, sy: 0.17, height: 0.5 },
      { x: 0.62, y: -0.35, sx: 0.16, sy: 0.14, height: 0.06, mirror: true },
    ],
    rows: 72,
    cols: 96,
  },
  eye: {
    x: 0.3,
    y: 0.1,
    radius: 0.125,
    sink: 0.45,
    yawRad: 0.32,
    tiltRad: 0.22,
    upper: 36,
    lower: -30,
    corner: 2,
    cornerAzimuth: 76,
    irisDeg: 34,
    pupilDeg: 12,
    irisColor: 0xd49a1c,
    pupilColor: 0x100c08,
    scleraColor: 0xfffbea,
    lashColor: 0x241812,
  },
  brow: { inner: [0.14, 0.3], outer: [0.38, 0.33], arch: 0.02, thickness: 0.018, outerThickness: 0.5, lift: 0.008, color: 0x6b3415 },
  mouth: {
    y: -0.47,
    width: 0.15,
    upper: 0.012,
    lower: 0.014,
    curve: 0.025,
    lipColor: 0x3a2a28,
    interiorColor: 0x4a1a22,
    teethColor: 0xfaf6ee,
    tongueColor: 0xe46f7e,
    hinge: [-0.3, 0.1],
    jawRad: 0.28,
  },
  nose: { y: -0.26, radii: [0.075, 0.055, 0.06], embed: 0.45, color: 0x1d1a1a },
  ears: { shape: 'cone', base: [0.42, 0.6, -0.1], radius: 0.2, height: 0.62, depth: 0.5, leanRad: 0.38, color: 0xe07a2e, innerColor: 0xfbe8d0, tipColor: 0x2a1a14 },
  blush: null,
  neck: { radius: 0.3, z: -0.1, color: 0xd46f27 },
  morphs: {
    earsPerk: [{ kind: 'ears', pitchRad: 0.18, spreadRad: -0.15 }],
    earsBack: [{ kind: 'ears', pitchRad: -0.7, spreadRad: 0.55 }],
    browUpL: LEFT.browUpL,
    browUpR: otherSide(LEFT.browUpL),
    browFurrowL: LEFT.browFurrowL,
    browFurrowR: otherSide(LEFT.browFurrowL),
    browsWorried: [{ kind: 'brow', side: 0, inner: [0, 0.065], outer: [0, -0.015] }],
    blinkL: blink(1),
    blinkR: blink(-1),
    lidsWide: [
      { kind: 'lid', side: 0, lid: 'upper', close: -0.5 },
      { kind: 'lid', side: 0, lid: 'lower', close: -0.25 },
    ],
    squintL: squint(1, 0.15, 0.03, 0.015),
    squintR: squint(-1, 0.15, 0.03, 0.015),
    muzzleOpen: [{ kind: 'jaw', amount: 1 }],
    muzzleStretch: [
      { kind: 'corner', side: 0, dx: 0.04, dy: -0.01, drag: 0.4 },
      { kind: 'lowerLip', side: 0, dy: -0.015, dz: 0 },
    ],
    snarl: [
      { kind: 'upperLip', side: 0, dy: 0.035 },
      { kind: 'nose', side: 0, dy: 0.025, widen: 0.12 },
    ],
    grinL: smile(1, 0.03, 0.045, 0.02, 0),
    grinR: smile(-1, 0.03, 0.045, 0.02, 0),
    mouthDownL: LEFT.mouthDownL,
    mouthDownR: otherSide(LEFT.mouthDownL),
    lipsTight: [{ kind: 'press', amount: 0.7 }],
  },
  view: { halfWidth: 1.35, halfHeight: 1.45, offsetY: -0.22 },
};
