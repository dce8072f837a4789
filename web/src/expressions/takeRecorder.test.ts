import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import type { FrameResult } from '../inference/frameResult';
import { MAX_TAKE_STRETCH, MIN_TAKE_FRAMES, recordTake } from './takeRecorder';
import { frame } from './testFrames';

/** A session whose frames the test delivers by hand. */
function fakeSession() {
  const listeners = new Set<(r: FrameResult) => void>();
  return {
    addFrameListener(l: (r: FrameResult) => void) {
      listeners.add(l);
      return () => listeners.delete(l);
    },
    deliver(r: FrameResult) {
      for (const l of listeners) l(r);
    },
    get listening() {
      return listeners.size;
    },
  };
}

describe('recordTake', () => {
  beforeEach(() => vi.useFakeTimers());
  afterEach(() => vi.useRealTimers());

  it('ends after the asked length when the frames came in time', async () => {
    const s = fakeSession();
    const kept: number[] = [];
    const take = recordTake(s, ['eq5'], 1500, { onFrames: (n) => kept.push(n) });
    for (let i = 0; i < 12; i++) {
      s.deliver(frame(i * 100));
      await vi.advanceTimersByTimeAsync(100);
    }
    await vi.advanceTimersByTimeAsync(400);
    const b = await take;
    expect(b.counts.kept).toBe(12);
    expect(kept.at(-1)).toBe(12);
    expect(s.listening).toBe(0);
  });

  it('records on past the asked length on a slow machine until it has the frames training needs', async () => {
    const s = fakeSession();
    let done = false;
    const take = recordTake(s, ['eq5'], 1500).then((b) => ((done = true), b));
    // Two frames a second: 1.5 s gives 3, so the take holds on for about 5 s.
    for (let i = 0; i < MIN_TAKE_FRAMES - 1; i++) {
      s.deliver(frame(i * 500));
      await vi.advanceTimersByTimeAsync(500);
    }
    expect(done).toBe(false);
    s.deliver(frame(5000));
    await vi.advanceTimersByTimeAsync(200);
    expect(done).toBe(true);
    expect((await take).counts.kept).toBe(MIN_TAKE_FRAMES);
  });

  it('gives up after maxStretch × the length with what it has (no face in view)', async () => {
    const s = fakeSession();
    const take = recordTake(s, ['eq5'], 1000);
    s.deliver(frame(0, { face: false }));
    await vi.advanceTimersByTimeAsync(MAX_TAKE_STRETCH * 1000 + 200);
    const b = await take;
    expect(b.counts).toMatchObject({ kept: 0, noFace: 1 });
    expect(s.listening).toBe(0);
  });

  it('stops at once when aborted (the panel cancels a take with Esc)', async () => {
    const s = fakeSession();
    const abort = new AbortController();
    const take = recordTake(s, ['eq5'], 1500, { signal: abort.signal });
    s.deliver(frame(0));
    abort.abort();
    const b = await take;
    expect(b.counts.kept).toBe(1);
    expect(s.listening).toBe(0);
    s.deliver(frame(100));
    expect(b.counts.kept).toBe(1);
  });
});
