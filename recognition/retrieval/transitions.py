"""Seed 002 §4.3: key-frame interpolation of the rig parameters when the decided expression changes
(the reference for web/src/rig/keyTransition.ts), and the jitter the evaluation reports.

Perceptual retargeting shows a database entry's controls; when the retrieved entry's label (its
canonical expression, the *key*) changes, the controls would jump from one key pose to the next.
Instead, for ``frames`` = N frames the output is a straight line from the value last shown to the
new target:

    out_k = from + (target_k − from) · k / N,   k = 1 … N,

where ``from`` is the output of the frame before the change and ``target_k`` is frame k's own raw
target (so a target that keeps moving is followed, and out_N is exactly target_N). The rest of the
time the output is the One Euro-smoothed controls. The app seeds its One Euro filter with every
value a transition shows, so at the hand-over the filter starts where the line ended; this
reference takes the smoothed sequence as an input instead of running a filter (there is no Python
One Euro), so it covers the transition rule alone. A key change during a transition restarts it
from the value shown; the first frame (or a change in the number of controls: another character)
starts without one; N = 0 turns transitions off (at once, even mid-transition; a changed N > 0
applies from the next key change).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Seed 002 interpolates 5 frames between two key frames (web/src/rig/keyTransition.ts DEFAULT_TRANSITION_FRAMES).
DEFAULT_TRANSITION_FRAMES = 5


@dataclass(frozen=True)
class TransitionState:
    """What the next frame needs: the last key and value shown, and the running transition if any."""

    key: str | None = None
    shown: np.ndarray | None = None
    #: The value shown when the running transition started (None when none runs).
    start: np.ndarray | None = None
    #: k of the last transition frame shown (0: none runs) and the N it started with.
    step: int = 0
    frames: int = 0


def transition_frames(n: float) -> int:
    """A usable N: whole frames, 0 (off) for anything below one or not finite."""
    return int(n) if np.isfinite(n) and n >= 1 else 0


def transition_step(state: TransitionState, key: str, target: Sequence[float], smoothed: Sequence[float], frames: float = DEFAULT_TRANSITION_FRAMES) -> tuple[TransitionState, np.ndarray, float]:
    """One frame: (next state, controls shown, progress k/N or 0 when no transition runs)."""
    t = np.asarray(target, dtype=np.float64)
    s = np.asarray(smoothed, dtype=np.float64)
    if state.key is None or state.shown is None or state.shown.shape != t.shape:
        # Nothing shown yet (or another character's controls): nothing to interpolate from.
        return TransitionState(key=key, shown=s.copy()), s.copy(), 0.0
    start, step, n = state.start, state.step, state.frames
    if transition_frames(frames) == 0:
        start = None  # off at once, even mid-transition; otherwise a running one keeps its own N
    elif key != state.key:
        # From what is on screen, even mid-transition: restarting from the old key pose would pop.
        start, step, n = state.shown, 0, transition_frames(frames)
    if start is None or step >= n:
        return TransitionState(key=key, shown=s.copy()), s.copy(), 0.0
    step += 1
    if step == n:
        # k = N lands on the target itself (not from + (t − from) · 1, off by a rounding); the
        # smoothing, seeded with it, takes over from the next frame.
        return TransitionState(key=key, shown=t.copy()), t.copy(), 1.0
    out = start + (t - start) * (step / n)
    return TransitionState(key=key, shown=out, start=start, step=step, frames=n), out.copy(), step / n


def run_transitions(keys: Sequence[str], targets: Sequence[Sequence[float]], smoothed: Sequence[Sequence[float]], frames: float | Sequence[float] = DEFAULT_TRANSITION_FRAMES) -> tuple[list[np.ndarray], list[float]]:
    """transition_step over a sequence from a fresh state: (controls shown, progress) per frame.
    ``frames`` is one N for all frames or one per frame (a setting changed mid-sequence)."""
    ns = [frames] * len(keys) if np.isscalar(frames) else list(frames)  # type: ignore[arg-type]
    if not len(keys) == len(targets) == len(smoothed) == len(ns):
        raise ValueError(f"{len(keys)} keys, {len(targets)} targets, {len(smoothed)} smoothed frames and {len(ns)} N: one each per frame")
    state = TransitionState()
    outs: list[np.ndarray] = []
    progress: list[float] = []
    for k, t, s, n in zip(keys, targets, smoothed, ns, strict=True):
        state, out, p = transition_step(state, k, t, s, n)
        outs.append(out)
        progress.append(p)
    return outs, progress


def jitter(controls: Sequence[Sequence[float]], keys: Sequence[str], window: int = DEFAULT_TRANSITION_FRAMES) -> dict[str, float | None]:
    """Mean frame-to-frame change of the rig parameters at rest and across expression swaps.

    Frame t ≥ 1 changes by |Δ_t| = mean over controls c of |x_t,c − x_t−1,c|. A key change happens at
    frame t when keys[t] ≠ keys[t−1]; its swap window is frames t … t+window−1 (the change frame,
    whose Δ is where a pop shows, and the window−1 after it). Compare runs with different N at the
    same window (it is not the run's own N: at N = 0 there would be no window at all).

    - ``at_rest``: mean |Δ_t| over frames t ≥ 1 in no swap window (the key did not change within
      the last ``window`` frames);
    - ``across_swaps``: mean |Δ_t| over frames in any swap window (each frame counted once);
    - ``peak_across_swaps``: the mean over key changes of the largest |Δ_t| in its window.

    A swap that moves monotonically covers the same distance however it is spread, so its mean
    |Δ| over a fixed window is about distance ÷ window with or without interpolation (a smoother
    that has not arrived by the window's end scores a little lower); interpolation lowers the mean
    when the retrieved label flickers (each flip moves 1/N of the way instead of jumping) and
    lowers the peak always. Values are None where no frame qualifies.
    """
    x = np.asarray(controls, dtype=np.float64)
    if x.ndim != 2 or len(x) != len(keys):
        raise ValueError(f"{len(x)} frames of controls but {len(keys)} keys: one controls vector per key")
    if window < 1:
        raise ValueError(f"window must be at least one frame, not {window}")
    delta = np.abs(np.diff(x, axis=0)).mean(axis=1) if len(x) > 1 and x.shape[1] else np.zeros(max(len(x) - 1, 0))
    in_swap = np.zeros(len(x), dtype=bool)
    peaks: list[float] = []
    for t in range(1, len(x)):
        if keys[t] != keys[t - 1]:
            in_swap[t : t + window] = True
            peaks.append(float(delta[t - 1 : t - 1 + window].max()))
    rest = ~in_swap[1:]

    def mean(v: np.ndarray) -> float | None:
        return float(v.mean()) if v.size else None

    return {"at_rest": mean(delta[rest]), "across_swaps": mean(delta[~rest]), "peak_across_swaps": float(np.mean(peaks)) if peaks else None}
