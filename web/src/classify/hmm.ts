/**
 * Online HMM smoothing of ensemble scores (seed 000, eq. 14, [0069]–[0071], [0084]); port of
 * `recognition/classify/hmm.py` — see that module for the parameterisation in full.
 *
 * States are the model's labels, neutral first (index 0). Emission = softmax(scores / temperature)
 * (temperature in ensemble-score units). The four free transition values are non-negative weights;
 * each matrix row is divided by its sum:
 *   neutral row:      neutral→neutral = neutralStay, neutral→each expression = neutralLeave
 *   expression i row: i→i = i→neutral = expressionStay, i→other expression = expressionSwitch
 * The forward variable is kept normalised, so `posterior` is p(s_t | x_1..t).
 */

/** The four free transition weights (non-negative; rows are normalised). */
export interface TransitionParams {
  readonly neutralStay: number;
  readonly neutralLeave: number;
  readonly expressionStay: number;
  readonly expressionSwitch: number;
}

/** Everything the smoother needs besides the scores. */
export interface HmmConfig {
  readonly params: TransitionParams;
  /** Posterior threshold per label (length L); entry 0 (neutral) is unused. */
  readonly thresholds: Float64Array;
  /** Softmax temperature, ensemble-score units, > 0. */
  readonly temperature: number;
}

/** Normalised forward variable α_t = p(s_t | x_1..t), length L. Treat as immutable. */
export interface HmmState {
  readonly posterior: Float64Array;
}

/**
 * Row-major (L × L) row-stochastic matrix A[from * L + to]. Throws RangeError for negative or
 * non-finite weights, fewer than 2 labels, or a row whose weights sum to zero.
 */
export function transitionMatrix(params: TransitionParams, nLabels: number): Float64Array {
  if (nLabels < 2) throw new RangeError(`need neutral and at least one expression, got ${nLabels} labels`);
  const { neutralStay: ns, neutralLeave: nl, expressionStay: es, expressionSwitch: ex } = params;
  for (const v of [ns, nl, es, ex]) {
    if (!Number.isFinite(v) || v < 0) throw new RangeError(`transition weights must be finite and >= 0, got ${JSON.stringify(params)}`);
  }
  const nExpr = nLabels - 1;
  const neutralSum = ns + nExpr * nl;
  const exprSum = 2 * es + (nExpr - 1) * ex;
  if (!(neutralSum > 0 && exprSum > 0)) throw new RangeError(`transition weights give a zero row: ${JSON.stringify(params)}`);
  const a = new Float64Array(nLabels * nLabels).fill(ex / exprSum);
  a[0] = ns / neutralSum;
  for (let j = 1; j < nLabels; j++) a[j] = nl / neutralSum;
  for (let i = 1; i < nLabels; i++) {
    a[i * nLabels] = es / exprSum;
    a[i * nLabels + i] = es / exprSum;
  }
  return a;
}

/** Softmax of scores / temperature; max-subtracted so it never overflows. */
export function emissionProbabilities(scores: ArrayLike<number>, temperature: number): Float64Array {
  const n = scores.length;
  const e = new Float64Array(n);
  let max = -Infinity;
  for (let i = 0; i < n; i++) {
    e[i] = scores[i] / temperature;
    if (e[i] > max) max = e[i];
  }
  let sum = 0;
  for (let i = 0; i < n; i++) {
    e[i] = Math.exp(e[i] - max);
    sum += e[i];
  }
  for (let i = 0; i < n; i++) e[i] /= sum;
  return e;
}

/** All mass on neutral: a session starts from a resting face, so frame 1 cannot select an expression alone. */
export function initialHmmState(nLabels: number): HmmState {
  const p = new Float64Array(nLabels);
  p[0] = 1;
  return { posterior: p };
}

/** [0084]: the arg-max label (lowest index on ties) if its posterior exceeds its threshold, else neutral (0). */
export function decodeLabel(posterior: ArrayLike<number>, thresholds: ArrayLike<number>): number {
  let top = 0;
  for (let i = 1; i < posterior.length; i++) if (posterior[i] > posterior[top]) top = i;
  return top !== 0 && posterior[top] > thresholds[top] ? top : 0;
}

/**
 * One forward step of eq. 14: α_t ∝ e_t ⊙ (Aᵀ α_{t−1}). Pure: returns the new state and the
 * decoded label index. `transition` is `transitionMatrix(config.params, L)`, built once per session.
 */
export function hmmStep(
  config: HmmConfig,
  transition: Float64Array,
  state: HmmState,
  scores: ArrayLike<number>,
): { state: HmmState; labelIndex: number } {
  const n = scores.length;
  const e = emissionProbabilities(scores, config.temperature);
  const alpha = new Float64Array(n);
  let total = 0;
  for (let j = 0; j < n; j++) {
    let prior = 0;
    for (let i = 0; i < n; i++) prior += transition[i * n + j] * state.posterior[i];
    alpha[j] = e[j] * prior;
    total += alpha[j];
  }
  if (!(total > 0)) {
    // Every state underflowed: restart from the evidence alone rather than emitting NaN forever.
    alpha.set(e);
    total = 0;
    for (let j = 0; j < n; j++) total += e[j];
  }
  for (let j = 0; j < n; j++) alpha[j] /= total;
  return { state: { posterior: alpha }, labelIndex: decodeLabel(alpha, config.thresholds) };
}
