/**
 * What a stylised character looks like, as numbers: head shape, where the features sit, colours,
 * and a morph recipe per rig control (which parts each control moves, and how far). Pure data and
 * types; faceParts.ts and faceMorphs.ts turn a design into geometry.
 *
 * Units: the head is about 2 wide; +y up, +z towards the viewer; sided values are given for the
 * character's own left (+x) and mirrored to the right. Angles in degrees unless named …Rad.
 */
import type { FaceSide } from './landmarks';
import type { StylisedRig } from './rig';

export type Vec2 = readonly [number, number];
export type Vec3 = readonly [number, number, number];

/** A Gaussian bump pushed out of the front of the head (snout, brow ridge, chin). */
export interface Bump {
  readonly x: number;
  readonly y: number;
  readonly sx: number;
  readonly sy: number;
  readonly height: number;
  /** Also at −x. */
  readonly mirror?: boolean;
}

/** A patch of another colour on the skin (muzzle fur, stubble), soft-edged. */
export interface ColourZone {
  readonly x: number;
  readonly y: number;
  readonly sx: number;
  readonly sy: number;
  readonly color: number;
  readonly mirror?: boolean;
}

export interface HeadDesign {
  /** Ellipsoid radii; the lower half may be longer (a long jaw) than the upper. */
  readonly rx: number;
  readonly ryTop: number;
  readonly ryBottom: number;
  readonly rz: number;
  /** How much narrower the chin is than the cranium (negative: a jaw wider than the skull). */
  readonly taper: number;
  readonly bumps: readonly Bump[];
  /** Grid resolution of the head surface (rows pole to pole, columns around). */
  readonly rows: number;
  readonly cols: number;
}

export interface EyeDesign {
  readonly x: number;
  readonly y: number;
  readonly radius: number;
  /** How far the eyeball centre sits behind the skin, in eye radii. */
  readonly sink: number;
  /** Outward turn of the eye, radians. */
  readonly yawRad: number;
  /** Slant of the lids (+: outer corners up), radians. */
  readonly tiltRad: number;
  /** Lid edge elevations at the eye's middle and at the corners, degrees (0 = the eye's equator). */
  readonly upper: number;
  readonly lower: number;
  readonly corner: number;
  /** How far round the eye the corners lie, degrees from straight ahead (the lids wrap on past them). */
  readonly cornerAzimuth: number;
  /** Iris and pupil radii as angles on the eyeball, degrees. */
  readonly irisDeg: number;
  readonly pupilDeg: number;
  readonly irisColor: number;
  readonly pupilColor: number;
  readonly scleraColor: number;
  readonly lashColor: number;
}

export interface BrowDesign {
  /** Inner and outer end on the own-left side. */
  readonly inner: Vec2;
  readonly outer: Vec2;
  readonly arch: number;
  /** Half-thickness at the inner end, and how much of it is left at the outer end. */
  readonly thickness: number;
  readonly outerThickness: number;
  /** Height of the brow above the skin (a heavy brow stands proud). */
  readonly lift: number;
  readonly color: number;
}

export interface MouthDesign {
  readonly y: number;
  /** Half-width, corner to centre. */
  readonly width: number;
  /** Lip heights at the centre. */
  readonly upper: number;
  readonly lower: number;
  /** Corner height above the centre line (+: a resting smile). */
  readonly curve: number;
  readonly lipColor: number;
  readonly interiorColor: number;
  readonly teethColor: number | null;
  readonly tongueColor: number | null;
  /** The jaw hinge (y, z) and its rotation at jaw fully open, radians. */
  readonly hinge: Vec2;
  readonly jawRad: number;
}

export interface NoseDesign {
  readonly y: number;
  readonly radii: Vec3;
  /** How much of its depth sinks into the skin (0..1). */
  readonly embed: number;
  readonly color: number;
}

export interface EarDesign {
  readonly shape: 'cone' | 'round';
  /** Base centre on the own-left side. */
  readonly base: Vec3;
  /** Base radius, height (cone) or half-height (round), depth scale. */
  readonly radius: number;
  readonly height: number;
  readonly depth: number;
  /** Outward lean, radians. */
  readonly leanRad: number;
  readonly color: number;
  readonly innerColor: number;
  readonly tipColor: number | null;
}

export interface BlushDesign {
  readonly x: number;
  readonly y: number;
  readonly radii: Vec2;
  readonly color: number;
}

export interface NeckDesign {
  readonly radius: number;
  readonly z: number;
  readonly color: number;
}

/**
 * One thing a control does. "side" 0 means both sides; dx is outward (away from the centre line),
 * dy up, dz towards the viewer.
 */
export type MorphEffect =
  /** Brow moves: inner and outer end offsets, the middle following a smooth curve. */
  | { readonly kind: 'brow'; readonly side: FaceSide | 0; readonly inner: Vec2; readonly outer: Vec2 }
  /** Lid edge towards the closed line (1 = shut, negative = wider than rest). */
  | { readonly kind: 'lid'; readonly side: FaceSide | 0; readonly lid: 'upper' | 'lower'; readonly close: number }
  /** Jaw rotation about the hinge, as a fraction of MouthDesign.jawRad. */
  | { readonly kind: 'jaw'; readonly amount: number }
  /** Jaw translation: dx towards own left, dz forward. */
  | { readonly kind: 'jawSlide'; readonly dx: number; readonly dz: number }
  /** A mouth corner moves; `drag` is how much of it the surrounding skin follows. */
  | { readonly kind: 'corner'; readonly side: FaceSide | 0; readonly dx: number; readonly dy: number; readonly drag: number }
  | { readonly kind: 'upperLip'; readonly side: FaceSide | 0; readonly dy: number }
  | { readonly kind: 'lowerLip'; readonly side: FaceSide | 0; readonly dy: number; readonly dz: number }
  /** Mouth rounds: corners in by `squeeze` (fraction of the width), lips apart by `open`, forward by `push`. */
  | { readonly kind: 'round'; readonly squeeze: number; readonly open: number; readonly push: number }
  /** Lips thin by `amount` (fraction of their height). */
  | { readonly kind: 'press'; readonly amount: number }
  /** Cheek (under the eye) lifts by dy and swells by puff. */
  | { readonly kind: 'cheek'; readonly side: FaceSide | 0; readonly dy: number; readonly puff: number }
  /** Nose lifts and its wings widen (fraction of its width); the skin round it wrinkles up. */
  | { readonly kind: 'nose'; readonly side: FaceSide | 0; readonly dy: number; readonly widen: number }
  /** Ears swing about their base: tip forward (+pitch) or back, and out (+spread) or in, radians. */
  | { readonly kind: 'ears'; readonly pitchRad: number; readonly spreadRad: number };

export interface StylisedDesign<C extends string = string> {
  readonly rig: StylisedRig<C>;
  readonly skin: { readonly base: number; readonly zones: readonly ColourZone[] };
  readonly head: HeadDesign;
  readonly eye: EyeDesign;
  readonly brow: BrowDesign;
  readonly mouth: MouthDesign;
  readonly nose: NoseDesign;
  readonly ears: EarDesign | null;
  readonly blush: BlushDesign | null;
  readonly neck: NeckDesign;
  /** Every control's morph target, as effects summed. */
  readonly morphs: Readonly<Record<C, readonly MorphEffect[]>>;
  /** World half extents the stage keeps in view, and how far the figure is raised to sit centred. */
  readonly view: { readonly halfWidth: number; readonly halfHeight: number; readonly offsetY: number };
}

/** A left-side recipe moved to the other side (controls come in L / R pairs). */
export function otherSide(effects: readonly MorphEffect[]): MorphEffect[] {
  return effects.map((e) => ('side' in e && e.side !== 0 ? { ...e, side: e.side === 1 ? -1 : 1 } : e));
}

/** Both lids of one eye meet (every design blinks the same way). */
export function blink(side: FaceSide): MorphEffect[] {
  return [
    { kind: 'lid', side, lid: 'upper', close: 1 },
    { kind: 'lid', side, lid: 'lower', close: 1 },
  ];
}

/** The lower lid pushes up (half way), the upper lid follows a little, and the cheek lifts. */
export function squint(side: FaceSide, upper: number, cheekDy: number, puff: number): MorphEffect[] {
  return [
    { kind: 'lid', side, lid: 'lower', close: 0.5 },
    { kind: 'lid', side, lid: 'upper', close: upper },
    { kind: 'cheek', side, dy: cheekDy, puff },
  ];
}

/** A mouth corner pulls up and out, half the skin round it following, and the cheek rises. */
export function smile(side: FaceSide, dx: number, dy: number, cheekDy: number, puff: number): MorphEffect[] {
  return [
    { kind: 'corner', side, dx, dy, drag: 0.5 },
    { kind: 'cheek', side, dy: cheekDy, puff },
  ];
}
