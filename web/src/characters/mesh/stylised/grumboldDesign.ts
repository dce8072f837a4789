/**
 * Grumbold, as drawn: a tall mossy troll head with a long, broad jaw and jutting chin, a heavy
 * brow ridge under thick brows, small deep-set eyes and a big bulb of a nose. Pure data.
 */
import { blink, otherSide, smile, type MorphEffect, type StylisedDesign } from './design';
import { GRUMBOLD_RIG, type GrumboldControl } from './grumboldRig';

/** Own-left recipes of the L / R control pairs; the R ones are these mirrored. */
const LEFT = {
  browScowlL: [{ kind: 'brow', side: 1, inner: [-0.025, -0.075], outer: [0, -0.03] }],
  browLiftL: [{ kind: 'brow', side: 1, inner: [0, 0.05], outer: [0, 0.07] }],
  lidsHeavyL: [{ kind: 'lid', side: 1, lid: 'upper', close: 0.5 }],
  lidsOpenL: [
    { kind: 'lid', side: 1, lid: 'upper', close: -0.5 },
    { kind: 'lid', side: 1, lid: 'lower', close: -0.3 },
  ],
  grimaceL: [
    { kind: 'corner', side: 1, dx: 0.06, dy: -0.02, drag: 0.5 },
    { kind: 'lowerLip', side: 1, dy: -0.025, dz: 0 },
  ],
  sulkL: [{ kind: 'corner', side: 1, dx: 0, dy: -0.06, drag: 0.5 }],
  snarlL: [
    { kind: 'upperLip', side: 1, dy: 0.04 },
    { kind: 'nose', side: 1, dy: 0.02, widen: 0.12 },
  ],
} satisfies Record<string, readonly MorphEffect[]>;

export const GRUMBOLD_DESIGN: StylisedDesign<GrumboldControl> = {
  rig: GRUMBOLD_RIG,
  skin: { base: 0x8fa37a, zones: [{ x: 0, y: -1.02, sx: 0.55, sy: 0.32, color: 0x76875f }] },
  head: {
    rx: 0.86,
    ryTop: 0.92,
    ryBottom: 1.34,
    rz: 0.84,
    taper: -0.22,
    bumps: [
      { x: 0.3, y: 0.36, sx: 0.2, sy: 0.07, height: 0.09, mirror: true },
      { x: 0, y: 0.36, sx: 0.15, sy: 0.06, height: 0.06 },
      { x: 0, y: -1.08, sx: 0.32, sy: 0.15, height: 0.16 },
      { x: 0.5, y: 0.02, sx: 0.14, sy: 0.1, height: 0.03, mirror: true },
    ],
    rows: 64,
    cols: 72,
  },
  eye: {
    x: 0.29,
    y: 0.2,
    radius: 0.105,
    sink: 0.4,
    yawRad: 0.18,
    tiltRad: -0.12,
    upper: 42,
    lower: -36,
    corner: -5,
    cornerAzimuth: 78,
    irisDeg: 30,
    pupilDeg: 13,
    irisColor: 0x6b4a1e,
    pupilColor: 0x120c08,
    scleraColor: 0xf2ecd8,
    lashColor: 0x3b3326,
  },
  brow: { inner: [0.07, 0.37], outer: [0.5, 0.35], arch: 0.025, thickness: 0.05, outerThickness: 0.7, lift: 0.035, color: 0x3b3020 },
  mouth: {
    y: -0.62,
    width: 0.3,
    upper: 0.028,
    lower: 0.036,
    curve: -0.02,
    lipColor: 0x6f7d55,
    interiorColor: 0x2a1414,
    teethColor: 0xe8dfb8,
    tongueColor: 0xa4505a,
    hinge: [-0.38, -0.35],
    jawRad: 0.24,
  },
  nose: { y: -0.05, radii: [0.13, 0.15, 0.12], embed: 0.35, color: 0x8a9a6e },
  ears: { shape: 'round', base: [0.8, 0.08, -0.05], radius: 0.16, height: 0.22, depth: 0.5, leanRad: 0, color: 0x8fa37a, innerColor: 0x9fb187, tipColor: null },
  blush: null,
  neck: { radius: 0.42, z: -0.15, color: 0x7f936b },
  morphs: {
    browScowlL: LEFT.browScowlL,
    browScowlR: otherSide(LEFT.browScowlL),
    browLiftL: LEFT.browLiftL,
    browLiftR: otherSide(LEFT.browLiftL),
    browSorrow: [{ kind: 'brow', side: 0, inner: [0, 0.075], outer: [0, -0.025] }],
    lidsHeavyL: LEFT.lidsHeavyL,
    lidsHeavyR: otherSide(LEFT.lidsHeavyL),
    lidsOpenL: LEFT.lidsOpenL,
    lidsOpenR: otherSide(LEFT.lidsOpenL),
    blinkL: blink(1),
    blinkR: blink(-1),
    jawDrop: [{ kind: 'jaw', amount: 1 }],
    jawShiftL: [{ kind: 'jawSlide', dx: 0.08, dz: 0 }],
    jawShiftR: [{ kind: 'jawSlide', dx: -0.08, dz: 0 }],
    jawJut: [{ kind: 'jawSlide', dx: 0, dz: 0.08 }],
    smileWideL: smile(1, 0.05, 0.06, 0.03, 0.01),
    smileWideR: smile(-1, 0.05, 0.06, 0.03, 0.01),
    grimaceL: LEFT.grimaceL,
    grimaceR: otherSide(LEFT.grimaceL),
    sulkL: LEFT.sulkL,
    sulkR: otherSide(LEFT.sulkL),
    lipPout: [
      { kind: 'lowerLip', side: 0, dy: 0.012, dz: 0.05 },
      { kind: 'round', squeeze: 0.18, open: 0, push: 0.02 },
    ],
    snarlL: LEFT.snarlL,
    snarlR: otherSide(LEFT.snarlL),
  },
  view: { halfWidth: 1.35, halfHeight: 1.55, offsetY: 0.2 },
};
