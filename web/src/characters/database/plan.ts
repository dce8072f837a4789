/**
 * What a character's expression database holds (seed 001, DeepExpr): the list of poses to render,
 * drawn from a seed so the same command makes the same database on every machine. Pure: no DOM,
 * no three.js; the renderer (characters/mesh/stylised/databaseRenderer.ts) turns each plan entry
 * into a face crop and 2D landmarks.
 *
 * Two kinds of entry, as in the seed:
 * - `key`: an artist's key pose of a canonical expression at one of several intensities, each
 *   posed control varied a little (no two renders alike); its label holds by construction.
 * - `random`: a sparse combination of the rig's controls (a few at a time, sided controls often
 *   mirrored), unlabelled until the character network reads it (issue item 3).
 * Every entry also gets a small head rotation, gaze and camera jitter, so a network trained on
 * the crops does not learn one framing.
 */
import { hashString, seededUniform } from '../../geometry/seededRandom';
import { CANONICAL_EXPRESSIONS, type CanonicalExpression } from '../types';
import { keyPoseInto, type StylisedRig } from '../mesh/stylised/rig';

/** Bump when the plan or the renders change meaning: caches made by an older version are redone. */
export const DATABASE_VERSION = 1;
export const DATABASE_FORMAT = 'mimic.character-database';

/** Intensities of the key poses (the seed interpolated each key pose from neutral). */
export const KEY_INTENSITIES = [0.25, 0.5, 0.75, 1] as const;

/** How far the plan jitters what is not the expression. Radians, [-1, 1] gaze, view fractions. */
export const JITTER = {
  headRad: 0.12,
  gaze: 0.3,
  /** Camera pan, as a fraction of the view's half height. */
  pan: 0.05,
  /** Camera zoom, ± this fraction. */
  zoom: 0.06,
  /** Each posed control of a key pose is scaled by 1 ± this. */
  keyVariation: 0.15,
} as const;

/** Random entries use this many controls (before mirroring). */
export const RANDOM_CONTROLS = { min: 1, max: 4, low: 0.2 } as const;
/** Chance that a sided control drawn for a random entry is mirrored onto its other side. */
const MIRROR_CHANCE = 0.6;

export type EntryKind = 'key' | 'random';

export interface DatabaseEntryPlan {
  readonly index: number;
  readonly kind: EntryKind;
  /** The expression a key pose shows; null for a random entry (labelled later). */
  readonly expression: CanonicalExpression | null;
  /** Key pose intensity; null for a random entry. */
  readonly intensity: number | null;
  /** Control values in rig order, each in [0, 1], rounded to 4 decimals. */
  readonly controls: readonly number[];
  /** RigFrame conventions (pitch + = chin up, yaw + = face to screen-right). */
  readonly head: { readonly pitchRad: number; readonly yawRad: number; readonly rollRad: number };
  readonly gaze: { readonly x: number; readonly y: number };
  readonly camera: { readonly panX: number; readonly panY: number; readonly zoom: number };
}

export interface PlanOptions {
  readonly count: number;
  readonly seed: number;
  /** Share of key-pose entries (the rest are random combinations). */
  readonly keyShare?: number;
}

const round4 = (v: number) => Math.round(v * 1e4) / 1e4;

/** The other side's control of a sided name ("grinL" → "grinR"), or null. */
function mirrorName(name: string, names: ReadonlySet<string>): string | null {
  const m = /^(.*)([LR])$/.exec(name);
  if (!m) return null;
  const other = `${m[1]}${m[2] === 'L' ? 'R' : 'L'}`;
  return names.has(other) ? other : null;
}

/** Problems with plan options, one line each (empty: fine). */
export function planProblems(options: PlanOptions): string[] {
  const out: string[] = [];
  if (!Number.isInteger(options.count) || options.count < CANONICAL_EXPRESSIONS.length) out.push(`count must be a whole number of at least ${CANONICAL_EXPRESSIONS.length} (one key pose per expression), not ${options.count}`);
  if (!Number.isInteger(options.seed) || options.seed < 0 || options.seed > 0xffffffff) out.push(`seed must be a whole number from 0 to 4294967295, not ${options.seed}`);
  const share = options.keyShare ?? 0.5;
  if (!(share > 0 && share <= 1)) out.push(`keyShare must be in (0, 1], not ${share}`);
  return out;
}

/**
 * The entries of `rig`'s database. Key poses come first, cycling through every expression at one
 * intensity before the next, so any prefix of seven or more holds every expression; neutral entries have no intensity to vary and
 * take small random twitches instead. The stream is seeded by (seed, rig id), so one character's
 * plan does not change when another character is added.
 */
export function planDatabase(rig: StylisedRig, options: PlanOptions): DatabaseEntryPlan[] {
  const problems = planProblems(options);
  if (problems.length) throw new Error(`expression database of ${rig.id}: ${problems.join('; ')}`);
  const u = seededUniform(hashString(`${rig.id}:${options.seed}`));
  const between = (lo: number, hi: number) => lo + (hi - lo) * u();
  const n = rig.controlNames.length;
  const names = new Set<string>(rig.controlNames);
  const keyCount = Math.max(CANONICAL_EXPRESSIONS.length, Math.round(options.count * (options.keyShare ?? 0.5)));
  const pose = new Float32Array(n);
  const out: DatabaseEntryPlan[] = [];
  for (let index = 0; index < options.count; index++) {
    const controls = new Array<number>(n).fill(0);
    let expression: CanonicalExpression | null = null;
    let intensity: number | null = null;
    if (index < keyCount) {
      const cycle = index % (CANONICAL_EXPRESSIONS.length * KEY_INTENSITIES.length);
      expression = CANONICAL_EXPRESSIONS[cycle % CANONICAL_EXPRESSIONS.length];
      intensity = KEY_INTENSITIES[Math.floor(cycle / CANONICAL_EXPRESSIONS.length)];
      keyPoseInto(rig, expression, pose, intensity);
      for (let c = 0; c < n; c++) controls[c] = pose[c] * (1 + between(-JITTER.keyVariation, JITTER.keyVariation));
      if (expression === 'neutral') {
        intensity = 0;
        // A resting face is never perfectly still: up to two controls twitch a little.
        const twitches = Math.floor(u() * 3);
        for (let k = 0; k < twitches; k++) controls[Math.floor(u() * n)] = between(0, 0.08);
      }
    } else {
      const k = RANDOM_CONTROLS.min + Math.floor(u() * (RANDOM_CONTROLS.max - RANDOM_CONTROLS.min + 1));
      for (let j = 0; j < k; j++) {
        const c = Math.floor(u() * n);
        const v = between(RANDOM_CONTROLS.low, 1);
        controls[c] = v;
        const other = mirrorName(rig.controlNames[c], names);
        if (other !== null && u() < MIRROR_CHANCE) controls[rig.controlIndex[other]] = Math.min(1, Math.max(0, v + between(-0.1, 0.1)));
      }
    }
    out.push({
      index,
      kind: expression === null ? 'random' : 'key',
      expression,
      intensity,
      controls: controls.map((v) => round4(Math.min(1, Math.max(0, v)))),
      head: { pitchRad: round4(between(-1, 1) * JITTER.headRad), yawRad: round4(between(-1, 1) * JITTER.headRad), rollRad: round4(between(-1, 1) * JITTER.headRad) },
      gaze: { x: round4(between(-1, 1) * JITTER.gaze), y: round4(between(-1, 1) * JITTER.gaze) },
      camera: { panX: round4(between(-1, 1) * JITTER.pan), panY: round4(between(-1, 1) * JITTER.pan), zoom: round4(1 + between(-1, 1) * JITTER.zoom) },
    });
  }
  return out;
}
