/**
 * What `npm run eval:retarget` asks of a stylised character beyond its database (seed 002 §5,
 * issue 14 item 8), computed by the app's own code so the evaluation measures what runs live:
 *
 *  - `regressedFrame`: one performer frame retargeted in regressed mode without smoothing — the
 *    rig regressor on the retrieval query, composed with the geometric mapping as the character
 *    composes it (retargetControls.ts) — for the fidelity of one still or sampled frame;
 *  - `retargetSequence`: a whole recording frame by frame through retargetStep (One Euro, the
 *    5-frame key transitions) and the character's composition, for jitter and intensity over time.
 *    Geometric mode: the mapping of One Euro-smoothed blendshapes (the rig smooths its
 *    blendshapes before mapping them; DEFAULT_ONE_EURO stands in for its filter here).
 *
 * The character mirrors the performer, as the app's default does. Pure: the caller loads the pack
 * and regressor.
 */
import { CANONICAL_LABELS } from '../../../classify/canonicalLabels';
import { BLENDSHAPE_NAMES } from '../../../geometry/blendshapes';
import { INITIAL_RETARGET_STATE, retargetStep, type RetargetInput, type RetargetState, type Retriever } from '../../../rig/retarget';
import type { RetargetMode, RetargetPose } from '../../../rig/retargetPose';
import type { RigRegressor } from '../../../rig/regressor';
import { DEFAULT_ONE_EURO, oneEuroVectorStep, type OneEuroVectorState } from '../../../smoothing/oneEuro';
import { applyRigMapping, compileRigMapping, type StylisedRig } from './rig';
import { composeRetargetControls, measuredControls, type RoleIndex } from './retargetControls';

export interface EvalFrame {
  readonly timestampMs: number;
  readonly eq5: readonly number[];
  /** The decided expression over CANONICAL_LABELS, or null. */
  readonly expression: readonly number[] | null;
  /** Raw blendshape scores by name. */
  readonly blendshapes: Readonly<Record<string, number>>;
}

export interface EvalCharacter {
  readonly rig: StylisedRig;
  readonly retriever: Retriever;
  readonly regressor: RigRegressor | null;
}

function roles(rig: StylisedRig): RoleIndex {
  return { jaw: rig.controlIndex[rig.roles.jaw], blinkL: rig.controlIndex[rig.roles.blinkL], blinkR: rig.controlIndex[rig.roles.blinkR], measured: measuredControls(rig) };
}

const scores = (b: Readonly<Record<string, number>>) => Float32Array.from(BLENDSHAPE_NAMES, (n) => (Number.isFinite(b[n]) ? b[n] : 0));

function input(f: EvalFrame): RetargetInput {
  // eq. 5 is given, so the landmarks are only "a face is there".
  return { timestampMs: f.timestampMs, landmarks: new Float32Array(3), widthPx: 640, heightPx: 480, eq5: f.eq5, expression: f.expression };
}

function calibrated(neutral: readonly number[]): RetargetState {
  return { ...INITIAL_RETARGET_STATE, neutral: Float64Array.from(neutral), calibrated: true };
}

/** The controls the character shows for `pose` (or the geometric mapping alone without one). */
function shown(c: EvalCharacter, pose: RetargetPose | null, live: Float32Array, r: RoleIndex): number[] {
  if (!pose) return Array.from(live);
  const out = new Float32Array(live.length);
  composeRetargetControls(out, live, pose, r, false);
  return Array.from(out);
}

/** One frame in regressed mode, unsmoothed: the composed controls (null without a regressor). */
export function regressedFrame(c: EvalCharacter, neutral: readonly number[], f: EvalFrame): number[] | null {
  if (!c.regressor) return null;
  const mapping = compileRigMapping(c.rig);
  const live = applyRigMapping(mapping, f.blendshapes, new Float32Array(c.rig.controlNames.length));
  const [, pose] = retargetStep(calibrated(neutral), input(f), c.retriever, { characterId: c.rig.id, mode: 'regressed', mirror: true, transitionFrames: 0 }, c.regressor);
  if (!pose || pose.mode !== 'regressed') return null;
  return shown(c, pose, live, roles(c.rig));
}

export interface EvalSequence {
  /** Per frame, the controls the character shows (rig order). */
  readonly controls: number[][];
  /** Per frame, the decided expression (argmax; neutral without one): the keys jitter is measured across. */
  readonly keys: string[];
}

/** A recording through `mode` frame by frame, as the live character would show it. */
export function retargetSequence(c: EvalCharacter, mode: RetargetMode, neutral: readonly number[], frames: readonly EvalFrame[]): EvalSequence {
  const mapping = compileRigMapping(c.rig);
  const r = roles(c.rig);
  let state = calibrated(neutral);
  let smoothShapes: OneEuroVectorState | null = null;
  const controls: number[][] = [];
  const keys: string[] = [];
  for (const f of frames) {
    smoothShapes = oneEuroVectorStep(smoothShapes, scores(f.blendshapes), f.timestampMs, DEFAULT_ONE_EURO);
    const live = applyRigMapping(mapping, smoothShapes.values, new Float32Array(c.rig.controlNames.length));
    let pose: RetargetPose | null = null;
    if (mode !== 'geometric') [state, pose] = retargetStep(state, input(f), c.retriever, { characterId: c.rig.id, mode, mirror: true }, c.regressor);
    controls.push(shown(c, pose, live, r));
    const e = f.expression;
    keys.push(e ? CANONICAL_LABELS[e.indexOf(Math.max(...e))] : 'neutral');
  }
  return { controls, keys };
}
