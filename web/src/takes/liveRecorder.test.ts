import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import type { FrameResult } from '../inference/frameResult';
import type { SessionPort } from '../session/port';
import { fakeFrame } from './testFrames';

const calls: { name: string; args: unknown[] }[] = [];
let failAppends = 0;
vi.mock('./api', () => ({
  takesApi: {
    create: vi.fn(async (body: unknown) => {
      calls.push({ name: 'create', args: [body] });
      return { id: 7 };
    }),
    appendFrames: vi.fn(async (id: number, frames: unknown[]) => {
      calls.push({ name: 'append', args: [id, frames.length] });
      if (failAppends > 0) {
        failAppends--;
        throw new Error('server down');
      }
      return { frameCount: 0 };
    }),
    finish: vi.fn(async (id: number, body: unknown) => {
      calls.push({ name: 'finish', args: [id, body] });
    }),
    remove: vi.fn(async (id: number) => {
      calls.push({ name: 'remove', args: [id] });
    }),
    get: vi.fn(async (id: number) => ({ id, name: 'got', frames: [] })),
    putVideo: vi.fn(),
  },
}));

const { LiveTakeRecorder } = await import('./liveRecorder');

/** Just what the recorder uses of the live session: the source and the result stream. */
function fakeSession(kind: 'camera' | 'video' | 'image' | null = 'camera') {
  const listeners = new Set<(r: FrameResult) => void>();
  const session = {
    currentSource: kind ? { kind, label: 'Cam', widthPx: 640, heightPx: 480, element: {} } : null,
    activeModel: null,
    addResultListener(l: (r: FrameResult) => void) {
      listeners.add(l);
      return () => listeners.delete(l);
    },
  };
  const emit = (r: FrameResult) => listeners.forEach((l) => l(r));
  return { session: session as unknown as SessionPort, emit, listeners };
}

const start = { name: 'T', character: { kind: 'cutout' as const, id: 'fox' }, rehearse: false, keepVideo: false };

describe('LiveTakeRecorder', () => {
  beforeEach(() => {
    calls.length = 0;
    failAppends = 0;
    vi.useFakeTimers();
  });
  afterEach(() => vi.useRealTimers());

  it('sends the new frames to the server every second and finishes the take on stop', async () => {
    const { session, emit } = fakeSession();
    const rec = new LiveTakeRecorder(session);
    await rec.start(start);
    for (let i = 0; i < 30; i++) emit(fakeFrame(1000 + i * 33));
    await vi.advanceTimersByTimeAsync(1000);
    expect(calls.filter((c) => c.name === 'append').map((c) => c.args[1])).toEqual([30]);
    for (let i = 30; i < 45; i++) emit(fakeFrame(1000 + i * 33));
    const take = await rec.stop();
    const appends = calls.filter((c) => c.name === 'append').map((c) => c.args[1]);
    expect(appends).toEqual([30, 15]);
    const finish = calls.find((c) => c.name === 'finish')!;
    expect((finish.args[1] as { durationMs: number }).durationMs).toBeGreaterThan(1400);
    expect(take).toMatchObject({ id: 7 });
    expect(rec.status.mode).toBe('idle');
  });

  it('keeps frames whose upload failed and sends them again with the next second', async () => {
    const { session, emit } = fakeSession();
    const rec = new LiveTakeRecorder(session);
    await rec.start(start);
    failAppends = 1;
    for (let i = 0; i < 10; i++) emit(fakeFrame(1000 + i * 33));
    await vi.advanceTimersByTimeAsync(1000);
    expect(rec.status.uploadError).toContain('server down');
    for (let i = 10; i < 20; i++) emit(fakeFrame(1000 + i * 33));
    await vi.advanceTimersByTimeAsync(1000);
    expect(calls.filter((c) => c.name === 'append').map((c) => c.args[1])).toEqual([10, 20]);
    expect(rec.status.uploadError).toBeNull();
    await rec.stop();
  });

  it('stores nothing while rehearsing', async () => {
    const { session, emit, listeners } = fakeSession();
    const rec = new LiveTakeRecorder(session);
    await rec.start({ ...start, rehearse: true });
    expect(rec.status.mode).toBe('rehearsing');
    for (let i = 0; i < 40; i++) emit(fakeFrame(1000 + i * 33));
    await vi.advanceTimersByTimeAsync(3000);
    expect(rec.status.frames).toBe(40);
    expect(await rec.stop()).toBeNull();
    expect(calls).toEqual([]);
    expect(listeners.size).toBe(0);
  });

  it('says what to do without a source, with a still image, and when nothing was recorded', async () => {
    await expect(new LiveTakeRecorder(fakeSession(null).session).start(start)).rejects.toThrow(/start the camera or open a video/);
    await expect(new LiveTakeRecorder(fakeSession('image').session).start(start)).rejects.toThrow(/still image/);
    const rec = new LiveTakeRecorder(fakeSession().session);
    await rec.start(start);
    await expect(rec.stop()).rejects.toThrow(/Nothing was recorded/);
    // The empty take is not left behind on the server.
    expect(calls.map((c) => c.name)).toEqual(['create', 'remove']);
    expect(rec.status.mode).toBe('idle');
  });

  it('refuses a second start while recording', async () => {
    const rec = new LiveTakeRecorder(fakeSession().session);
    await rec.start(start);
    await expect(rec.start(start)).rejects.toThrow(/already being recorded/);
  });
});
