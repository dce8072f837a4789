/**
 * Stylised rigs: a character's own artist-named controls (jawDrop, smileWideL, lidsHeavyR, …), not
 * the 52 ARKit blendshapes, with a "geometric" mapping from the blendshape scores onto them and a
 * key pose per canonical expression. Pure: no three.js, no DOM, so workers, Node and the later
 * expression-database and retargeting steps can read it.
 *
 * Sides: a control ending in "L" / "R" moves the character's OWN left / right (ARKit convention;
 * own left is +x, screen-right, since the character faces the viewer). Mapping terms are written
 * as a puppet would be wired (control "…L" reads blendshape "…Left"); compileRigMapping swaps Left
 * and Right when the character mirrors the performer, exactly as blendshapeMorphs.ts does for
 * Mochi's morph targets, so the performer's own-left smile lifts the screen-left corner.
 */
import { BLENDSHAPE_NAMES, type BlendshapeName } from '../../../geometry/blendshapes';
import { CANONICAL_EXPRESSIONS, type CanonicalExpression } from '../../types';
import { DEFAULT_MORPH_GAINS, MIRROR_SIDES, swapSide } from '../blendshapeMorphs';

/** Every control of every stylised rig runs over this range. */
export const CONTROL_RANGE = [0, 1] as const;
/** How many controls a stylised rig may have. */
export const MIN_CONTROLS = 12;
export const MAX_CONTROLS = 30;

export interface RigControl<C extends string = string> {
  readonly name: C;
  readonly range: typeof CONTROL_RANGE;
  /** What the control does, in the artist's words. */
  readonly doc: string;
}

/** One term of a control's mapping: weight × (gain-boosted) score of a blendshape. */
export type MappingTerm = readonly [BlendshapeName, number];

/** control = clamp(bias + Σ weight × gain(blendshape) × score, 0, 1). */
export interface ControlSource {
  readonly terms: readonly MappingTerm[];
  /** Negative values make a dead zone, so tracking noise at rest leaves the control at 0. */
  readonly bias?: number;
}

/** Control values an artist set for an expression at full intensity; controls left out are 0. */
export type KeyPose<C extends string = string> = Readonly<Partial<Record<C, number>>>;

/** Which controls play a fixed part in the character (auto-blink, the jaw readout). */
export interface RigRoles<C extends string = string> {
  readonly jaw: C;
  /** Own-left / own-right blink, driven from the eye-open channels while the rig auto-blinks. */
  readonly blinkL: C;
  readonly blinkR: C;
}

export interface StylisedRig<C extends string = string> {
  readonly id: string;
  readonly displayName: string;
  /** In influence-index order: the geometry has one morph target per control, in this order. */
  readonly controls: readonly RigControl<C>[];
  readonly controlNames: readonly C[];
  readonly controlIndex: Readonly<Record<C, number>>;
  readonly mapping: Readonly<Record<C, ControlSource>>;
  /** One pose per canonical expression; neutral is all zero. */
  readonly keyPoses: Readonly<Record<CanonicalExpression, KeyPose<C>>>;
  readonly roles: RigRoles<C>;
}

export interface RigSpec<C extends string> {
  readonly id: string;
  readonly displayName: string;
  readonly controls: Readonly<Record<C, string>>;
  readonly mapping: Readonly<Record<NoInfer<C>, readonly MappingTerm[] | ControlSource>>;
  readonly keyPoses: Readonly<Record<CanonicalExpression, KeyPose<NoInfer<C>>>>;
  readonly roles: RigRoles<NoInfer<C>>;
}

const BLENDSHAPES: ReadonlySet<string> = new Set(BLENDSHAPE_NAMES);

/** True when `name` is one of the 52 blendshape (ARKit / MediaPipe) names. */
export function isBlendshapeName(name: string): boolean {
  return BLENDSHAPES.has(name);
}

/** Every rule a rig must keep, one readable line per break (empty: the rig is sound). */
export function rigProblems<C extends string>(spec: RigSpec<C>): string[] {
  const out: string[] = [];
  const names = Object.keys(spec.controls);
  const known = new Set(names);
  if (names.length < MIN_CONTROLS || names.length > MAX_CONTROLS) out.push(`${names.length} controls (want ${MIN_CONTROLS}-${MAX_CONTROLS})`);
  for (const n of names) if (isBlendshapeName(n)) out.push(`control "${n}" is a blendshape name`);
  for (const n of names) if (!(n in spec.mapping)) out.push(`control "${n}" has no mapping`);
  for (const [control, source] of Object.entries<readonly MappingTerm[] | ControlSource>(spec.mapping)) {
    if (!known.has(control)) out.push(`mapping names unknown control "${control}"`);
    const terms = 'terms' in source ? source.terms : source;
    for (const [bs, w] of terms) {
      if (!isBlendshapeName(bs)) out.push(`${control}: unknown blendshape "${bs}"`);
      if (!Number.isFinite(w)) out.push(`${control}: weight of ${bs} is not finite`);
    }
  }
  for (const e of CANONICAL_EXPRESSIONS) {
    const pose = spec.keyPoses[e] as Readonly<Record<string, number>> | undefined;
    if (!pose) {
      out.push(`no key pose for ${e}`);
      continue;
    }
    for (const [control, v] of Object.entries(pose)) {
      if (!known.has(control)) out.push(`${e}: unknown control "${control}"`);
      if (!(v >= CONTROL_RANGE[0] && v <= CONTROL_RANGE[1])) out.push(`${e}: ${control} = ${v} is outside [0, 1]`);
    }
    if (e === 'neutral' && Object.values(pose).some((v) => v !== 0)) out.push('neutral must be all zero');
  }
  for (const role of ['jaw', 'blinkL', 'blinkR'] as const) if (!known.has(spec.roles[role])) out.push(`role ${role} names unknown control "${spec.roles[role]}"`);
  return out;
}

/** A rig from its spec; throws on the first load of a broken one (rigProblems lists why). */
export function defineRig<const C extends string>(spec: RigSpec<C>): StylisedRig<C> {
  const problems = rigProblems(spec);
  if (problems.length) throw new Error(`stylised rig "${spec.id}": ${problems.join('; ')}`);
  const controlNames = Object.keys(spec.controls) as C[];
  const controlIndex = Object.fromEntries(controlNames.map((n, i) => [n, i])) as Record<C, number>;
  const mapping = {} as Record<C, ControlSource>;
  for (const n of controlNames) {
    const s: readonly MappingTerm[] | ControlSource = spec.mapping[n];
    mapping[n] = 'terms' in s ? s : { terms: s };
  }
  return {
    id: spec.id,
    displayName: spec.displayName,
    controls: controlNames.map((name) => ({ name, range: CONTROL_RANGE, doc: spec.controls[name] })),
    controlNames,
    controlIndex,
    mapping,
    keyPoses: spec.keyPoses,
    roles: spec.roles,
  };
}

/** A rig's mapping flattened into parallel arrays, so applying it allocates nothing. */
export interface CompiledRigMapping {
  readonly controlCount: number;
  readonly bias: Float32Array;
  /** Per term: the control it adds to, its source blendshape (by name and by index), its weight. */
  readonly termControl: Uint8Array;
  readonly termSource: readonly BlendshapeName[];
  readonly termSourceIndex: Uint8Array;
  readonly termWeight: Float32Array;
}

const BLENDSHAPE_INDEX: ReadonlyMap<string, number> = new Map(BLENDSHAPE_NAMES.map((n, i) => [n, i]));

/**
 * Flatten a rig's mapping. `mirror` (default MIRROR_SIDES) swaps each sided source blendshape, see
 * the file comment. Weights are taken times DEFAULT_MORPH_GAINS, the boost Mochi uses for channels
 * that rarely reach 1, so a weight of 1 means "the channel's practical full range".
 */
export function compileRigMapping(rig: StylisedRig, mirror = MIRROR_SIDES): CompiledRigMapping {
  const control: number[] = [];
  const source: BlendshapeName[] = [];
  const weight: number[] = [];
  const bias = new Float32Array(rig.controlNames.length);
  rig.controlNames.forEach((name, c) => {
    const s = rig.mapping[name];
    bias[c] = s.bias ?? 0;
    for (const [bs, w] of s.terms) {
      const src = (mirror ? swapSide(bs) : bs) as BlendshapeName;
      control.push(c);
      source.push(src);
      weight.push(w * (DEFAULT_MORPH_GAINS[src] ?? 1));
    }
  });
  return {
    controlCount: bias.length,
    bias,
    termControl: Uint8Array.from(control),
    termSource: source,
    termSourceIndex: Uint8Array.from(source, (s) => BLENDSHAPE_INDEX.get(s)!),
    termWeight: Float32Array.from(weight),
  };
}

/** Blendshape scores by name (RigFrame.blendshapes) or indexed like BLENDSHAPE_NAMES (BlendshapeScores). */
export type BlendshapeInput = Readonly<Partial<Record<string, number>>> | ArrayLike<number>;

/**
 * Fill `out` (length ≥ controlCount) with the control values for `scores`: clamp(bias + Σ w·score,
 * 0, 1). Missing or non-finite scores count as 0, so one bad channel cannot stick a control.
 */
export function applyRigMapping(m: CompiledRigMapping, scores: BlendshapeInput, out: Float32Array): Float32Array {
  const n = m.controlCount;
  for (let c = 0; c < n; c++) out[c] = m.bias[c];
  const indexed = typeof (scores as ArrayLike<number>).length === 'number';
  const named = scores as Readonly<Partial<Record<string, number>>>;
  const array = scores as ArrayLike<number>;
  for (let t = 0; t < m.termWeight.length; t++) {
    const raw = indexed ? array[m.termSourceIndex[t]] : named[m.termSource[t]];
    if (typeof raw === 'number' && Number.isFinite(raw)) out[m.termControl[t]] += m.termWeight[t] * raw;
  }
  for (let c = 0; c < n; c++) {
    const v = out[c];
    // `v > 0` is false for NaN, so a NaN weight or bias also lands on 0.
    out[c] = v > 0 ? (v < 1 ? v : 1) : 0;
  }
  return out;
}

/** Fill `out` with an expression's key pose scaled by `intensity` (0 = neutral, 1 = full). */
export function keyPoseInto<C extends string>(rig: StylisedRig<C>, expression: CanonicalExpression, out: Float32Array, intensity = 1): Float32Array {
  const pose = rig.keyPoses[expression] as Readonly<Partial<Record<string, number>>>;
  const k = Number.isFinite(intensity) ? Math.min(1, Math.max(0, intensity)) : 0;
  rig.controlNames.forEach((name, c) => {
    out[c] = (pose[name] ?? 0) * k;
  });
  return out;
}
