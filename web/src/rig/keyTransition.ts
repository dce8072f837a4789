/**
 * Key-frame transitions (seed 002 §4.3; the port of recognition/retrieval/transitions.py, checked on
 * tests/vectors/transitions.v1.json): when the retrieved entry's label — the *key* — changes, the
 * controls go in a straight line from the value last shown to the new pose over N frames instead of
 * popping:
 *
 *   out_k = from + (target_k − from) · k / N,   k = 1 … N,
 *
 * target_k being frame k's own raw target (a moving target is followed; out_N is the target). The
 * rest of the time the One Euro-smoothed controls pass through. The caller seeds its One Euro
 * filter with every value a transition shows (smoothing/oneEuro.ts oneEuroVectorSeed), so the
 * hand-over after frame N starts where the line ended. A key change mid-transition restarts from
 * the value shown; the first frame, or a change in the number of controls, starts none; N = 0 is off.
 *
 * `keyTransitionStep(state, input) → [nextState, output]` is a pure reducer like retargetStep.
 */

/** Seed 002 interpolates 5 frames between two key frames. */
export const DEFAULT_TRANSITION_FRAMES = 5;

export interface KeyTransitionState {
  /** The key of the frame last shown (null: nothing shown yet). */
  readonly key: string | null;
  /** The value shown when the running transition started (null when none runs). */
  readonly from: Float32Array | null;
  /** k of the last transition frame shown (0: none runs) and the N that transition started with. */
  readonly step: number;
  readonly frames: number;
  /** The controls last shown: the next transition starts here. */
  readonly shown: Float32Array | null;
}

export const INITIAL_KEY_TRANSITION: KeyTransitionState = { key: null, from: null, step: 0, frames: 0, shown: null };

export interface KeyTransitionInput {
  /** The retrieved entry's label. */
  readonly key: string;
  /** This frame's raw target controls (the entry's). */
  readonly target: ArrayLike<number>;
  /** What the smoothing gives this frame: shown when no transition runs. */
  readonly smoothed: ArrayLike<number>;
  /** N; 0 (or anything below one) turns transitions off. */
  readonly frames: number;
}

export interface KeyTransitionOutput {
  readonly values: Float32Array;
  /** k / N of the frame shown, 0 when no transition runs (1 on its last frame). */
  readonly progress: number;
}

/** A usable N: whole frames, 0 (off) for anything below one or not finite. */
export function transitionFrames(n: number): number {
  return Number.isFinite(n) && n >= 1 ? Math.floor(n) : 0;
}

function rest(key: string, smoothed: ArrayLike<number>): [KeyTransitionState, KeyTransitionOutput] {
  const values = Float32Array.from(smoothed);
  return [{ key, from: null, step: 0, frames: 0, shown: values }, { values, progress: 0 }];
}

export function keyTransitionStep(state: KeyTransitionState, input: KeyTransitionInput): [KeyTransitionState, KeyTransitionOutput] {
  const { key, target, smoothed } = input;
  const n = target.length;
  // Nothing shown yet (or another character's controls): nothing to interpolate from.
  if (state.key === null || !state.shown || state.shown.length !== n) return rest(key, smoothed);
  const frames = transitionFrames(input.frames);
  // Off at once, even mid-transition; a running transition otherwise keeps its own N.
  if (frames === 0) return rest(key, smoothed);
  let { from, step, frames: total } = state;
  if (key !== state.key) {
    // From what is on screen, even mid-transition: restarting from the old key pose would pop.
    from = state.shown;
    step = 0;
    total = frames;
  }
  if (!from || step >= total) return rest(key, smoothed);
  step += 1;
  if (step === total) {
    // The target itself (not from + (t − from) · 1, off by a rounding); the smoothing takes over next frame.
    const values = Float32Array.from(target);
    return [{ key, from: null, step: 0, frames: 0, shown: values }, { values, progress: 1 }];
  }
  const values = new Float32Array(n);
  const w = step / total;
  for (let i = 0; i < n; i++) values[i] = from[i] + (target[i] - from[i]) * w;
  return [{ key, from, step, frames: total, shown: values }, { values, progress: w }];
}

export interface TransitionJitter {
  readonly atRest: number | null;
  readonly acrossSwaps: number | null;
  readonly peakAcrossSwaps: number | null;
}

/**
 * Mean frame-to-frame change of the controls at rest and across swaps (transitions.py jitter, which
 * documents the definition): |Δ_t| is the mean over controls of |x_t − x_t−1|; a key change at frame
 * t makes frames t … t+swapWindow−1 its swap window; atRest and acrossSwaps average |Δ_t| outside and
 * inside the windows, peakAcrossSwaps averages each change's largest |Δ_t|. Null where no frame qualifies.
 */
export function transitionJitter(controls: readonly ArrayLike<number>[], keys: readonly string[], swapWindow = DEFAULT_TRANSITION_FRAMES): TransitionJitter {
  if (controls.length !== keys.length) throw new Error(`${controls.length} frames of controls but ${keys.length} keys: one controls vector per key`);
  if (!(swapWindow >= 1)) throw new Error(`window must be at least one frame, not ${swapWindow}`);
  const delta: number[] = [];
  for (let t = 1; t < controls.length; t++) {
    const [a, b] = [controls[t - 1], controls[t]];
    let s = 0;
    for (let c = 0; c < b.length; c++) s += Math.abs(b[c] - a[c]);
    delta.push(b.length ? s / b.length : 0);
  }
  const inSwap = new Array<boolean>(controls.length).fill(false);
  const peaks: number[] = [];
  for (let t = 1; t < controls.length; t++) {
    if (keys[t] === keys[t - 1]) continue;
    let peak = 0;
    for (let u = t; u < Math.min(t + swapWindow, controls.length); u++) {
      inSwap[u] = true;
      peak = Math.max(peak, delta[u - 1]);
    }
    peaks.push(peak);
  }
  const mean = (v: number[]) => (v.length ? v.reduce((s, x) => s + x, 0) / v.length : null);
  return {
    atRest: mean(delta.filter((_, i) => !inSwap[i + 1])),
    acrossSwaps: mean(delta.filter((_, i) => inSwap[i + 1])),
    peakAcrossSwaps: mean(peaks),
  };
}
