/**
 * Playing a take back: a clock (play, pause, seek, loop a range, step a frame) and the driver the
 * live session renders characters from (SessionPort.setPlayback). The clock is a pure reducer so
 * looping and the end of the take are tested without animation frames.
 */
import type { PlaybackDriver } from '../session/port';
import type { RigFrame } from '../rig/rigFrame';
import type { ExpressionTrack, Take } from './format';
import { frameIndexAt, labelAt, rigFrameAt } from './playback';

export interface LoopRange {
  readonly startMs: number;
  readonly endMs: number;
}

export interface ClockState {
  readonly positionMs: number;
  readonly playing: boolean;
  readonly loop: LoopRange | null;
  readonly durationMs: number;
}

/** Advance the clock by dtMs of wall time: wraps inside the loop range, stops at the take's end. */
export function advance(c: ClockState, dtMs: number): ClockState {
  if (!c.playing || dtMs <= 0) return c;
  let p = c.positionMs + dtMs;
  if (c.loop && c.loop.endMs > c.loop.startMs) {
    const { startMs, endMs } = c.loop;
    // Entering the range from before it plays on into it; past its end wraps to its start.
    if (c.positionMs <= endMs && p >= endMs) p = startMs + ((p - startMs) % (endMs - startMs));
    return { ...c, positionMs: p };
  }
  if (p >= c.durationMs) return { ...c, positionMs: c.durationMs, playing: false };
  return { ...c, positionMs: p };
}

export function seek(c: ClockState, tMs: number): ClockState {
  return { ...c, positionMs: Math.min(Math.max(0, tMs), c.durationMs) };
}

/** Start playing; at the very end (and not looping) playing starts over from the beginning. */
export function play(c: ClockState): ClockState {
  const atEnd = !c.loop && c.positionMs >= c.durationMs;
  return { ...c, playing: true, positionMs: atEnd ? 0 : c.positionMs };
}

/** A loop range in either drag direction; null when it is too short to loop (< 50 ms). */
export function normaliseLoop(aMs: number, bMs: number, durationMs: number): LoopRange | null {
  const startMs = Math.max(0, Math.min(aMs, bMs));
  const endMs = Math.min(durationMs, Math.max(aMs, bMs));
  return endMs - startMs >= 50 ? { startMs, endMs } : null;
}

export class TakePlayer implements PlaybackDriver {
  private clock: ClockState;
  private lastNowMs: number | null = null;
  private lastIndex = -1;
  private lastRig: RigFrame | null = null;
  /** The track the characters follow (the take's own, an edit in progress, or a re-decoded candidate). */
  track: ExpressionTrack;
  /** Called on every animation frame while the take is shown (the playhead). */
  onPosition: (positionMs: number, playing: boolean) => void = () => {};

  constructor(readonly take: Take) {
    this.track = take.track;
    this.clock = { positionMs: 0, playing: false, loop: null, durationMs: take.durationMs };
  }

  get state(): ClockState {
    return this.clock;
  }

  play() {
    this.clock = play(this.clock);
  }
  pause() {
    this.clock = { ...this.clock, playing: false };
  }
  toggle() {
    if (this.clock.playing) this.pause();
    else this.play();
  }
  seek(tMs: number) {
    this.clock = seek(this.clock, tMs);
  }
  setLoop(loop: LoopRange | null) {
    this.clock = { ...this.clock, loop };
  }
  /** One recorded frame forwards (+1) or backwards (-1), paused. */
  step(direction: 1 | -1) {
    const frames = this.take.frames;
    if (!frames.length) return;
    const i = Math.min(frames.length - 1, Math.max(0, frameIndexAt(this.take, this.clock.positionMs) + direction));
    this.clock = { ...this.clock, playing: false, positionMs: frames[i].tMs };
  }

  frame(nowMs: number) {
    const dt = this.lastNowMs === null ? 0 : Math.min(250, nowMs - this.lastNowMs); // a hidden tab does not jump
    this.lastNowMs = nowMs;
    this.clock = advance(this.clock, dt);
    this.onPosition(this.clock.positionMs, this.clock.playing);
    if (!this.take.frames.length) return null;
    const i = frameIndexAt(this.take, this.clock.positionMs);
    if (i !== this.lastIndex || !this.lastRig) {
      this.lastIndex = i;
      this.lastRig = rigFrameAt(this.take, i);
    }
    // Called every animation frame: the track's binary search, not a scan of its segments.
    const label = labelAt(this, this.clock.positionMs) ?? this.track.segments[this.track.segments.length - 1]?.label ?? 'neutral';
    return { rig: this.lastRig, label, canonical: this.take.recognizer === null };
  }
}
