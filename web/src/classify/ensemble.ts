/**
 * Per-expression SVM ensembles (seed 000, eq. 11) and their online re-weighting (eq. 12–13);
 * port of `recognition/classify/ensemble.py` (inference half).
 *
 * f_k(x) is the signed margin w_k · z + b_k on standardised features z; the ensemble score is
 * F_i = Σ_k ω_k f_k. Classifier k conflicts when (f_k > 0) ≠ (F_i > 0); exactly 0 counts as
 * "not this expression" on both sides. Every label, neutral included, has an ensemble.
 */

import type { ExpressionModel } from './model';

/** Thrown for a feature vector of the wrong length or with NaN/±inf (drop that frame). */
export class FeatureVectorError extends Error {
  override name = 'FeatureVectorError';
}

/** Current ensemble weights ω (length K, aligned with the model's SVM rows). Treat as immutable. */
export interface EnsembleState {
  readonly weights: Float64Array;
}

/** The trained weights — the start of every session. */
export function initialEnsembleState(model: ExpressionModel): EnsembleState {
  return { weights: model.initialWeights.slice() };
}

function checkFeatures(model: ExpressionModel, features: ArrayLike<number>): void {
  const d = model.featureCount;
  if (features.length !== d) throw new FeatureVectorError(`feature vector has length ${features.length}, model expects ${d}`);
  for (let i = 0; i < d; i++) {
    if (!Number.isFinite(features[i])) throw new FeatureVectorError(`feature vector has non-finite values at index ${i}`);
  }
}

/** z = (x[selected] − mean) / std into `out` (length d_sel); features already checked. */
function standardiseInto(model: ExpressionModel, features: ArrayLike<number>, out: Float64Array): Float64Array {
  const sel = model.transform?.selected ?? null;
  const { mean, std } = model;
  if (sel) for (let i = 0; i < sel.length; i++) out[i] = (features[sel[i]] - mean[i]) / std[i];
  else for (let i = 0; i < mean.length; i++) out[i] = (features[i] - mean[i]) / std[i];
  return out;
}

/**
 * z = (x − mean) / std (x cut to the model's selected indices first, when it has a transform).
 * Throws FeatureVectorError on a wrong length or any non-finite value among all d raw values: a
 * missing measurement has no neutral value to impute (the training mean would silently vote).
 */
export function standardise(model: ExpressionModel, features: ArrayLike<number>): Float64Array {
  checkFeatures(model, features);
  return standardiseInto(model, features, new Float64Array(model.mean.length));
}

// Per-frame scratch for the transform, reused across frames and models (scoring is synchronous,
// so one buffer pair per thread is enough); grown when a wider model comes along.
let scratchZ = new Float64Array(0);
let scratchP = new Float64Array(0);

/**
 * What the SVMs act on for one frame: z, projected by the model's components when it has them.
 * Returns a scratch buffer that the next call overwrites; copy it to keep it.
 */
function svmInputScratch(model: ExpressionModel, features: ArrayLike<number>): Float64Array {
  checkFeatures(model, features);
  const n = model.mean.length;
  if (scratchZ.length < n) scratchZ = new Float64Array(n);
  const z = standardiseInto(model, features, scratchZ);
  const t = model.transform;
  if (!t || !t.components || !t.projectionMean) return z;
  const k = t.nOutputs;
  if (scratchP.length < k) scratchP = new Float64Array(k);
  const pm = t.projectionMean;
  for (let i = 0; i < n; i++) z[i] -= pm[i];
  const c = t.components;
  for (let r = 0; r < k; r++) {
    let s = 0;
    const off = r * n;
    for (let i = 0; i < n; i++) s += c[off + i] * z[i];
    scratchP[r] = s;
  }
  return scratchP;
}

/** The SVM input of one frame (a fresh copy): z, or components · (z − projection mean). */
export function svmInput(model: ExpressionModel, features: ArrayLike<number>): Float64Array {
  return svmInputScratch(model, features).slice(0, model.svmInputCount);
}

/** (K) signed margin of every SVM of every label for one frame. */
export function svmMargins(model: ExpressionModel, features: ArrayLike<number>): Float64Array {
  const z = svmInputScratch(model, features);
  const d = model.svmInputCount;
  const k = model.svmB.length;
  const m = new Float64Array(k);
  for (let r = 0; r < k; r++) {
    let s = 0;
    const off = r * d;
    for (let i = 0; i < d; i++) s += model.svmW[off + i] * z[i];
    m[r] = s + model.svmB[r];
  }
  return m;
}

/** Eq. 11 for every label under the current weights: scores F (L) and margins f (K). */
export function scoreEnsembles(
  model: ExpressionModel,
  state: EnsembleState,
  features: ArrayLike<number>,
): { scores: Float64Array; margins: Float64Array } {
  const margins = svmMargins(model, features);
  const scores = new Float64Array(model.labels.length);
  for (let r = 0; r < margins.length; r++) scores[model.svmOwner[r]] += state.weights[r] * margins[r];
  return { scores, margins };
}

/**
 * Eq. 12–13: ω_k ← (1 − β) ω_k where f_k's decision conflicts with its ensemble's, then each
 * label's weights are renormalised to unit sum. Pure: returns a new state.
 */
export function decayWeights(
  model: ExpressionModel,
  state: EnsembleState,
  margins: ArrayLike<number>,
  scores: ArrayLike<number>,
): EnsembleState {
  const k = state.weights.length;
  const w = new Float64Array(k);
  const sums = new Float64Array(model.labels.length);
  for (let r = 0; r < k; r++) {
    const owner = model.svmOwner[r];
    const conflict = margins[r] > 0 !== scores[owner] > 0;
    w[r] = conflict ? (1 - model.beta) * state.weights[r] : state.weights[r];
    sums[owner] += w[r];
  }
  for (let r = 0; r < k; r++) w[r] /= sums[model.svmOwner[r]];
  return { weights: w };
}

/**
 * Score one frame, then decay. The scores use the weights before this frame's decay (the decay
 * is judged against that decision). Throws FeatureVectorError; the caller's state is then intact.
 */
export function ensembleStep(
  model: ExpressionModel,
  state: EnsembleState,
  features: ArrayLike<number>,
): { state: EnsembleState; scores: Float64Array } {
  const { scores, margins } = scoreEnsembles(model, state, features);
  return { state: decayWeights(model, state, margins, scores), scores };
}
