/**
 * Blendshape scores → morph-target influences, by name. Pure: no three.js, no DOM.
 *
 * Side convention (the one decision here that is easy to get backwards):
 * - Blendshape names use the performer's own sides (ARKit convention, see geometry/blendshapes.ts).
 * - Morph targets use the character's own sides, also ARKit convention: the morph "eyeBlinkLeft"
 *   closes the character's own left eye, which faces the viewer and so sits on screen-right (+x).
 * - Characters are the performer's mirror (characters/types.ts: the performer's right eye appears
 *   on screen-right). So the performer's eyeBlinkRight must close the screen-right eye, i.e. the
 *   character's own LEFT eye: every target is driven by the blendshape with Left and Right swapped.
 *   Consequence: the performer's *Left scores move the character's screen-LEFT side.
 * If a side ever looks backwards on screen, flip MIRROR_SIDES rather than renaming morph targets.
 */
import { BLENDSHAPE_NAMES, type BlendshapeName } from '../../geometry/blendshapes';

/** True: morph X_Left is driven by blendshape X_Right (mirror). False would be a puppet (same side). */
export const MIRROR_SIDES = true;

/**
 * Gain per blendshape, applied before clamping. Several MediaPipe channels rarely reach 1 even at a
 * full expression (blink ~0.8, brows and eye-wide often < 0.3), so they are boosted to let the
 * character reach its extremes; channels that already saturate stay at 1.
 */
export const DEFAULT_MORPH_GAINS: Readonly<Partial<Record<BlendshapeName, number>>> = {
  jawOpen: 1.3,
  eyeBlinkLeft: 1.25,
  eyeBlinkRight: 1.25,
  eyeSquintLeft: 1.3,
  eyeSquintRight: 1.3,
  eyeWideLeft: 2.5,
  eyeWideRight: 2.5,
  browInnerUp: 1.5,
  browOuterUpLeft: 2,
  browOuterUpRight: 2,
  browDownLeft: 1.6,
  browDownRight: 1.6,
  cheekPuff: 1.6,
  cheekSquintLeft: 1.5,
  cheekSquintRight: 1.5,
  mouthSmileLeft: 1.2,
  mouthSmileRight: 1.2,
  mouthFrownLeft: 1.5,
  mouthFrownRight: 1.5,
  mouthPucker: 1.2,
  mouthFunnel: 1.3,
  noseSneerLeft: 2,
  noseSneerRight: 2,
};

const BLENDSHAPE_SET: ReadonlySet<string> = new Set(BLENDSHAPE_NAMES);

/** Swap a trailing "Left"/"Right" (the ARKit side suffix); other names are returned unchanged. */
export function swapSide(name: string): string {
  if (name.endsWith('Left')) return `${name.slice(0, -4)}Right`;
  if (name.endsWith('Right')) return `${name.slice(0, -5)}Left`;
  return name;
}

/** The blendshape that drives a morph target of this name, or null when the name is not one of the 52. */
export function sourceBlendshapeFor(target: string, mirror = MIRROR_SIDES): BlendshapeName | null {
  if (!BLENDSHAPE_SET.has(target)) return null;
  const source = mirror ? swapSide(target) : target;
  return BLENDSHAPE_SET.has(source) ? (source as BlendshapeName) : null;
}

/** A resolved mapping: parallel arrays, so applying it allocates nothing. */
export interface MorphMapping {
  /** Morph influence index per binding. */
  readonly targetIndex: readonly number[];
  /** Driving blendshape per binding. */
  readonly source: readonly BlendshapeName[];
  readonly gain: readonly number[];
  /** Upper clamp per binding (lower is always 0). */
  readonly max: readonly number[];
}

export interface MorphMappingOptions {
  /** Gains keyed by blendshape (source) name; missing names use 1. */
  readonly gains?: Readonly<Partial<Record<string, number>>>;
  /** Upper clamp per morph target name; missing names use 1. */
  readonly maxInfluence?: Readonly<Partial<Record<string, number>>>;
  readonly mirror?: boolean;
}

/**
 * Resolve a mesh's morphTargetDictionary (name → influence index) against the 52 blendshapes.
 * Targets whose names are not blendshapes (custom shapes) are left out, so applying the mapping
 * never touches them.
 */
export function createMorphMapping(dictionary: Readonly<Record<string, number>>, options: MorphMappingOptions = {}): MorphMapping {
  const gains = options.gains ?? DEFAULT_MORPH_GAINS;
  const maxInfluence = options.maxInfluence ?? {};
  const mirror = options.mirror ?? MIRROR_SIDES;
  const targetIndex: number[] = [];
  const source: BlendshapeName[] = [];
  const gain: number[] = [];
  const max: number[] = [];
  for (const [name, index] of Object.entries(dictionary)) {
    const src = sourceBlendshapeFor(name, mirror);
    if (src === null) continue;
    targetIndex.push(index);
    source.push(src);
    gain.push(gains[src] ?? 1);
    max.push(maxInfluence[name] ?? 1);
  }
  return { targetIndex, source, gain, max };
}

/**
 * Write influences for every mapped target: clamp(score · gain, 0, max). Missing or non-finite
 * scores count as 0 so one bad channel cannot leave a morph stuck at its last value.
 */
export function applyMorphMapping(
  mapping: MorphMapping,
  blendshapes: Readonly<Partial<Record<string, number>>>,
  influences: number[],
): void {
  const n = mapping.targetIndex.length;
  for (let i = 0; i < n; i++) {
    const raw = blendshapes[mapping.source[i]];
    const score = typeof raw === 'number' && Number.isFinite(raw) ? raw : 0;
    const v = score * mapping.gain[i];
    const hi = mapping.max[i];
    influences[mapping.targetIndex[i]] = v < 0 ? 0 : v > hi ? hi : v;
  }
}

/**
 * Blink influence from an eye-openness channel (1 = open at rest, 0 = closed). Used while the rig
 * drives the eyes from its auto-blink generator, whose blendshape scores are meaningless.
 */
export function blinkFromEyeOpen(eyeOpen: number): number {
  if (!Number.isFinite(eyeOpen)) return 0;
  const v = 1 - eyeOpen;
  return v < 0 ? 0 : v > 1 ? 1 : v;
}
