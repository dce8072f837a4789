/**
 * Perceptual retargeting (seed 001, DeepExpr): each frame, the character's database entry whose
 * expression and geometry best match the performer's — φ = α · JS distance of the expression
 * distributions + β · geometric distance ÷ its largest over the database (rig/retrieval.ts, the
 * port of recognition/retrieval/metrics.py) — and the rig controls it was rendered with.
 *
 * `retargetStep(state, input, pack, settings) → [nextState, RetargetPose | null]` is a pure reducer
 * like deriveRig: the tracking worker runs it after the expression decision. The performer's
 * geometry is eq. 5 relative to their own neutral: the frames of "Set rest pose", or until then
 * the first frames with a face (as the rig's rest pose defaults).
 *
 * When the retrieved entry's label changes (joy → surprise) the controls would jump between key
 * poses; instead they are interpolated over `transitionFrames` frames (seed 002 §4.3,
 * rig/keyTransition.ts), and One Euro, seeded with each value the transition shows, takes over after.
 */
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import type { RetargetMode, RetargetPose } from './retargetPose';
import { DEFAULT_ONE_EURO, oneEuroVectorSeed, oneEuroVectorStep, type OneEuroVectorState } from '../smoothing/oneEuro';
import { geometricEq5 } from '../features/geometry';
import { normalizeFlatFace } from '../features/normalize';
import { LABEL_SOURCES, type RetargetPack } from './retargetPack';
import { REST_WINDOW_MS } from './rig';
import { relativeGeometry } from './retrieval';
import { DEFAULT_TRANSITION_FRAMES, INITIAL_KEY_TRANSITION, keyTransitionStep, type KeyTransitionState } from './keyTransition';
import { regress, regressorInputs, type RigRegressor } from './regressor';

export { DEFAULT_TRANSITION_FRAMES } from './keyTransition';

/**
 * geometric: today's blendshape mapping; perceptual: the retrieved pose; blend: retrieved pose, live
 * jaw, lids and gaze on top; regressed: the character's rig regressor (seed 002), the geometry's own
 * reading of jaw, lids, brows and mouth corners where it is larger (characters compose that part).
 */
export const RETARGET_MODES = ['geometric', 'perceptual', 'blend', 'regressed'] as const satisfies readonly RetargetMode[];

export function isRetargetMode(v: unknown): v is RetargetMode {
  return typeof v === 'string' && (RETARGET_MODES as readonly string[]).includes(v);
}

export type { RetargetMode, RetargetPose } from './retargetPose';

export interface RetargetSettings {
  readonly characterId: string;
  readonly mode: RetargetMode;
  /** Characters mirror the performer: the performer's own left brow moves the character's own right. */
  readonly mirror: boolean;
  /** Frames a change of the retrieved label is interpolated over (0: off, One Euro alone); absent: DEFAULT_TRANSITION_FRAMES. */
  readonly transitionFrames?: number;
}

/** Frames with a face averaged into the automatic neutral before "Set rest pose". */
export const AUTO_NEUTRAL_FRAMES = 10;

export interface RetargetState {
  /** The performer's neutral eq. 5 (null until enough frames). */
  readonly neutral: Float64Array | null;
  readonly calibrated: boolean;
  /** Recent eq. 5 with their times (newest last) for the neutral. */
  readonly recent: readonly { readonly eq5: Float64Array; readonly timestampMs: number }[];
  readonly controls: OneEuroVectorState | null;
  /**
   * The key-frame transition (its progress is transition.step / transition.frames). Kept here, not
   * in RetargetPose: poses are recorded in takes as they are. Only meaningful while `controls` is:
   * whoever forgets the smoothing (a new source, another character) forgets it too.
   */
  readonly transition: KeyTransitionState;
}

export const INITIAL_RETARGET_STATE: RetargetState = { neutral: null, calibrated: false, recent: [], controls: null, transition: INITIAL_KEY_TRANSITION };

export interface RetargetInput {
  readonly timestampMs: number;
  /** Raw landmarks of the chosen face (normalised image coordinates), or null. */
  readonly landmarks: Float32Array | null;
  readonly widthPx: number;
  readonly heightPx: number;
  /** The frame's eq. 5 when the recogniser already measured it. */
  readonly eq5: ArrayLike<number> | null;
  /** The performer's expression in the pack's feature (pipeline.ts retargetExpression: the decided expression over the seven canonical ones, or the shared FC6), or null: geometry alone. */
  readonly expression: ArrayLike<number> | null;
}

/**
 * A pack ready to search: its geometry in units of the database's spread (the pack's
 * geometryScale), the entries retrieval may choose, and scratch buffers, so a frame's retrieval
 * allocates nothing large.
 *
 * Retrieval chooses among the entries whose label can be trusted — key poses (labelled by
 * construction) and entries the user labelled in the review grid — not those only the character
 * network labelled: its reading of a random control mix is wrong often enough (issue 13's notes)
 * that a "joy" entry could be a grimace. Relabelling an entry in the grid makes it a candidate.
 */
export interface Retriever {
  readonly pack: RetargetPack;
  /** Pack entry indices retrieval may return. */
  readonly candidates: Uint32Array;
  /** count × geometryDim: the pack's geometry ÷ geometryScale. */
  readonly scaledGeometry: Float32Array;
  readonly geometricDistance: Float64Array;
  readonly query: Float64Array;
  readonly queryGeometry: Float64Array;
  /** Per entry: Σ ½ q log₂ q of its distribution (half its negative entropy), precomputed. */
  readonly entryHalfEntropy: Float64Array;
  /** Reused for the nearest-geometry-first visiting order. */
  readonly order: Uint32Array;
}

const NETWORK = LABEL_SOURCES.indexOf('network');

export function createRetriever(pack: RetargetPack): Retriever {
  const d = pack.featureDim;
  const g = pack.geometryDim;
  const scale = pack.meta.geometryScale;
  const h = new Float64Array(pack.count);
  const scaled = new Float32Array(pack.count * g);
  const candidates: number[] = [];
  for (let e = 0; e < pack.count; e++) {
    let s = 0;
    for (let k = 0; k < d; k++) {
      const q = pack.expression[e * d + k];
      if (q > 0) s += 0.5 * q * Math.log2(q);
    }
    h[e] = s;
    for (let k = 0; k < g; k++) scaled[e * g + k] = pack.geometry[e * g + k] / scale[k];
    if (pack.labelSource[e] !== NETWORK) candidates.push(e);
  }
  return {
    pack,
    candidates: Uint32Array.from(candidates),
    scaledGeometry: scaled,
    geometricDistance: new Float64Array(pack.count),
    query: new Float64Array(d),
    queryGeometry: new Float64Array(g),
    entryHalfEntropy: h,
    order: new Uint32Array(candidates.length),
  };
}

const EPS = 1e-12;

/**
 * The candidate with the least φ, and φ (the geometric term's largest value taken over the
 * candidates). JS(p, q)² = Σ ½p log p + Σ ½q log q − Σ m log m (m = ½(p+q)), so per entry only the
 * last sum is computed; candidates are visited nearest-geometry first and the search stops once
 * β · geometry alone reaches the best φ (exact: the JS term is never negative).
 * `relativeGeo` is the query's geometry relative to its neutral, not yet scaled.
 */
export function retrieve(r: Retriever, expression: ArrayLike<number> | null, relativeGeo: ArrayLike<number>, alpha: number, beta: number): { entry: number; phi: number } {
  const { pack, geometricDistance: gd, candidates } = r;
  const dims = pack.geometryDim;
  const scale = pack.meta.geometryScale;
  const qg = r.queryGeometry;
  for (let k = 0; k < dims; k++) qg[k] = relativeGeo[k] / scale[k];
  let top = 0;
  for (const e of candidates) {
    let s = 0;
    for (let k = 0; k < dims; k++) {
      const v = r.scaledGeometry[e * dims + k] - qg[k];
      s += v * v;
    }
    gd[e] = Math.sqrt(s / dims);
    if (gd[e] > top) top = gd[e];
  }
  const geoScale = top > 0 ? beta / top : 0;
  const useExpression = alpha > 0 && expression !== null;
  let best = candidates[0] ?? 0;
  let bestPhi = Infinity;
  if (!useExpression) {
    for (const e of candidates) if (gd[e] * geoScale < bestPhi) [best, bestPhi] = [e, gd[e] * geoScale];
    return { entry: best, phi: bestPhi };
  }
  const d = pack.featureDim;
  const p = r.query;
  let sum = 0;
  for (let k = 0; k < d; k++) sum += (p[k] = Math.max(0, expression[k]) + EPS);
  let half = 0;
  for (let k = 0; k < d; k++) {
    p[k] /= sum;
    half += 0.5 * p[k] * Math.log2(p[k]);
  }
  const order = r.order;
  order.set(candidates);
  order.sort((a, b) => gd[a] - gd[b] || a - b);
  for (const e of order) {
    const geo = gd[e] * geoScale;
    if (geo >= bestPhi) break;
    let mm = 0;
    const base = e * d;
    for (let k = 0; k < d; k++) {
      const m = 0.5 * (p[k] + pack.expression[base + k]);
      if (m > 0) mm += m * Math.log2(m);
    }
    const phi = alpha * Math.sqrt(Math.max(0, half + r.entryHalfEntropy[e] - mm)) + geo;
    if (phi < bestPhi) [best, bestPhi] = [e, phi];
  }
  return { entry: best, phi: bestPhi };
}

/** eq. 5 of a face (landmarks in normalised image coordinates), or null when it cannot be measured. */
export function faceEq5(landmarks: Float32Array, widthPx: number, heightPx: number): Float64Array | null {
  const frame = normalizeFlatFace(landmarks, widthPx, heightPx);
  return frame.ok ? geometricEq5(frame.landmarksCropPx) : null;
}

/** eq. 5's left/right pairs (features/geometry.ts EQ5_NAMES): brows, lids, mouth corners. */
const EQ5_SIDE_PAIRS: readonly (readonly [number, number])[] = [
  [0, 1],
  [2, 3],
  [7, 8],
];

function mirrored(v: Float64Array): Float64Array {
  const out = Float64Array.from(v);
  for (const [a, b] of EQ5_SIDE_PAIRS) [out[a], out[b]] = [v[b], v[a]];
  return out;
}

function argmax(v: ArrayLike<number>): number {
  let best = 0;
  for (let k = 1; k < v.length; k++) if (v[k] > v[best]) best = k;
  return best;
}

function mean(rows: readonly Float64Array[]): Float64Array {
  const out = new Float64Array(rows[0].length);
  for (const r of rows) for (let i = 0; i < out.length; i++) out[i] += r[i] / rows.length;
  return out;
}

const RECENT_KEEP = 30;

/** "Set rest pose": the neutral from the last REST_WINDOW_MS of frames. Throws when none had a measurable face. */
export function calibrateRetargetNeutral(state: RetargetState): RetargetState {
  const newest = state.recent.length ? state.recent[state.recent.length - 1].timestampMs : 0;
  const lastFrames = state.recent.filter((r) => newest - r.timestampMs <= REST_WINDOW_MS).map((r) => r.eq5);
  if (!lastFrames.length) throw new Error('No face has been measured yet: look at the camera, then set the rest pose.');
  return { ...state, neutral: mean(lastFrames), calibrated: true };
}

export function resetRetargetNeutral(state: RetargetState): RetargetState {
  return { ...state, neutral: null, calibrated: false };
}

/** A new source: keep the neutral (the same performer), forget the smoothing. */
export function retargetNewSource(state: RetargetState): RetargetState {
  return { ...state, recent: [], controls: null, transition: INITIAL_KEY_TRANSITION };
}

/**
 * One frame. Returns null (and a state that remembers the face) in geometric mode, without a pack,
 * without a face, or until a neutral is known.
 */
export function retargetStep(
  state: RetargetState,
  input: RetargetInput,
  retriever: Retriever | null,
  settings: RetargetSettings,
  regressor: RigRegressor | null = null,
): [RetargetState, RetargetPose | null] {
  const eq5 = input.landmarks ? (input.eq5 ? Float64Array.from(input.eq5) : faceEq5(input.landmarks, input.widthPx, input.heightPx)) : null;
  if (!eq5 || eq5.some((v) => !Number.isFinite(v))) return [{ ...state, controls: null, transition: INITIAL_KEY_TRANSITION }, null];
  const recent = [...state.recent.slice(-(RECENT_KEEP - 1)), { eq5, timestampMs: input.timestampMs }];
  let neutral = state.neutral;
  if (!neutral && recent.length >= AUTO_NEUTRAL_FRAMES) neutral = mean(recent.slice(0, AUTO_NEUTRAL_FRAMES).map((r) => r.eq5));
  const next: RetargetState = { ...state, recent, neutral };
  const pack = retriever?.pack;
  if (settings.mode === 'geometric' || !retriever || !pack || pack.meta.character !== settings.characterId || !neutral) return [{ ...next, controls: null, transition: INITIAL_KEY_TRANSITION }, null];

  const query = relativeGeometry(settings.mirror ? mirrored(eq5) : eq5, settings.mirror ? mirrored(neutral) : neutral);
  const expression = input.expression && input.expression.length === pack.featureDim ? input.expression : null;
  const { entry } = retrieve(retriever, expression, query, pack.meta.alpha, pack.meta.beta);
  const c = pack.controlCount;
  let raw: Float32Array = new Float32Array(c);
  for (let k = 0; k < c; k++) raw[k] = pack.controls[entry * c + k] / 255;
  let label = CANONICAL_LABELS[pack.label[entry]];
  // Regressed (seed 002): the network's controls; the key frames change with the decided expression.
  const regressed = settings.mode === 'regressed' && regressor !== null;
  if (regressed) {
    const decided = pack.meta.expressionFeature === 'decision' ? expression : null;
    // retrieve() left the (mirrored) query in units of the pack's spread in retriever.queryGeometry.
    raw = regress(regressor, regressorInputs(retriever.queryGeometry, decided));
    if (decided) label = CANONICAL_LABELS[argmax(decided)];
  }
  const smoothed = oneEuroVectorStep(state.controls, raw, input.timestampMs, DEFAULT_ONE_EURO);
  const [transition, shown] = keyTransitionStep(state.controls ? state.transition : INITIAL_KEY_TRANSITION, {
    key: label,
    target: raw,
    smoothed: smoothed.values,
    frames: settings.transitionFrames ?? DEFAULT_TRANSITION_FRAMES,
  });
  // While a transition shows its line, One Euro rests on it, so the hand-over does not jump back.
  const controls = shown.progress > 0 ? oneEuroVectorSeed(shown.values, input.timestampMs) : smoothed;
  const pose: RetargetPose = {
    characterId: pack.meta.character,
    // Without its regressor (none shipped, still loading) regressed mode shows the retrieved pose.
    mode: settings.mode === 'regressed' && !regressed ? 'perceptual' : settings.mode,
    entry: pack.index[entry],
    label,
    labelSource: LABEL_SOURCES[pack.labelSource[entry]],
    controls: Array.from(controls.values, (v) => Math.round(Math.min(1, Math.max(0, v)) * 1e4) / 1e4),
    expressionUsed: expression !== null && pack.meta.alpha > 0,
  };
  return [{ ...next, controls, transition }, pose];
}
