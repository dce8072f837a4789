import { describe, expect, it } from 'vitest';
import { advance, normaliseLoop, play, seek, TakePlayer, type ClockState } from './player';
import { makeTestTake } from './testTake';

const clock = (over: Partial<ClockState> = {}): ClockState => ({ positionMs: 0, playing: true, loop: null, durationMs: 1000, ...over });

describe('take clock', () => {
  it('advances only while playing', () => {
    expect(advance(clock(), 40).positionMs).toBe(40);
    expect(advance(clock({ playing: false }), 40).positionMs).toBe(0);
  });

  it('stops at the end of the take instead of running past it', () => {
    const c = advance(clock({ positionMs: 990 }), 40);
    expect(c.positionMs).toBe(1000);
    expect(c.playing).toBe(false);
  });

  it('wraps inside a loop range and keeps playing', () => {
    const c = advance(clock({ positionMs: 390, loop: { startMs: 200, endMs: 400 } }), 30);
    expect(c.positionMs).toBeCloseTo(220);
    expect(c.playing).toBe(true);
  });

  it('plays into a loop range from before it', () => {
    const c = advance(clock({ positionMs: 100, loop: { startMs: 200, endMs: 400 } }), 150);
    expect(c.positionMs).toBe(250);
  });

  it('starts over when play is pressed at the end', () => {
    expect(play(clock({ positionMs: 1000, playing: false })).positionMs).toBe(0);
    expect(play(clock({ positionMs: 500, playing: false })).positionMs).toBe(500);
  });

  it('clamps seeks to the take', () => {
    expect(seek(clock(), -5).positionMs).toBe(0);
    expect(seek(clock(), 5000).positionMs).toBe(1000);
  });

  it('accepts a loop dragged either way and refuses a sliver', () => {
    expect(normaliseLoop(600, 200, 1000)).toEqual({ startMs: 200, endMs: 600 });
    expect(normaliseLoop(200, 220, 1000)).toBeNull();
    expect(normaliseLoop(900, 1400, 1000)).toEqual({ startMs: 900, endMs: 1000 });
  });
});

describe('TakePlayer', () => {
  const take = makeTestTake({ frames: 60, fps: 30 });

  it('drives the characters with the frame and label at the playhead', () => {
    const p = new TakePlayer(take);
    p.seek(take.frames[45].tMs + 1);
    const f = p.frame(0)!;
    expect(f.rig.timestampMs).toBeCloseTo(take.frames[45].tMs);
    const seg = take.track.segments.find((s) => take.frames[45].tMs >= s.startMs && take.frames[45].tMs < s.endMs)!;
    expect(f.label).toBe(seg.label);
  });

  it('moves with wall time while playing and holds while paused', () => {
    const p = new TakePlayer(take);
    p.frame(1000);
    p.play();
    p.frame(1100);
    expect(p.state.positionMs).toBeCloseTo(100);
    p.pause();
    p.frame(1500);
    expect(p.state.positionMs).toBeCloseTo(100);
  });

  it('steps one recorded frame at a time', () => {
    const p = new TakePlayer(take);
    p.step(1);
    expect(p.state.positionMs).toBe(take.frames[1].tMs);
    p.step(1);
    p.step(-1);
    expect(p.state.positionMs).toBe(take.frames[1].tMs);
    p.step(-1);
    p.step(-1);
    expect(p.state.positionMs).toBe(0);
  });

  it('follows a replaced track (an edit or a re-decode) at once', () => {
    const p = new TakePlayer(take);
    p.track = { ...take.track, segments: [{ startMs: 0, endMs: take.durationMs, label: take.track.labels[1] }] };
    expect(p.frame(0)!.label).toBe(take.track.labels[1]);
  });
});
