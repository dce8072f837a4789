/**
 * One take from the live session: every tracked frame for `takeMs` into a RecordingBuilder — and
 * on, up to `maxStretch` × as long, until it has `minFrames`. A slow machine tracks fewer frames a
 * second (3x fewer on some laptops of the same kind), and a performer would rather hold an
 * expression a little longer than see the take refused; the panel shows the frames as they come.
 * The expressions panel's takes and "Teach Mimic your face" both record through this.
 */
import type { SessionPort } from '../session/port';
import type { BlockName } from '../features';
import { RecordingBuilder } from './recording';

/** Frames a take needs for training (the server's min_frames_per_expression). */
export const MIN_TAKE_FRAMES = 10;
/** How much longer than asked a take may run to reach MIN_TAKE_FRAMES (1.5 s → up to 15 s). */
export const MAX_TAKE_STRETCH = 10;

export interface TakeOptions {
  /** Called with the frames kept so far, on every kept frame. */
  readonly onFrames?: (kept: number) => void;
  readonly minFrames?: number;
  readonly maxStretch?: number;
  /** Aborting stops the take at once; the promise then resolves with what was kept. */
  readonly signal?: AbortSignal;
}

export function recordTake(
  session: Pick<SessionPort, 'addFrameListener'>,
  blocks: readonly BlockName[],
  takeMs: number,
  { onFrames = () => {}, minFrames = MIN_TAKE_FRAMES, maxStretch = MAX_TAKE_STRETCH, signal }: TakeOptions = {},
): Promise<RecordingBuilder> {
  return new Promise((resolve) => {
    const builder = new RecordingBuilder(blocks);
    const unsubscribe = session.addFrameListener((r) => {
      if (builder.add(r)) onFrames(builder.counts.kept);
    });
    const started = performance.now();
    let timer: ReturnType<typeof setTimeout>;
    const done = () => {
      clearTimeout(timer);
      signal?.removeEventListener('abort', done);
      unsubscribe();
      resolve(builder);
    };
    const finish = () => {
      if (builder.counts.kept < minFrames && performance.now() - started < maxStretch * takeMs) {
        timer = setTimeout(finish, 100);
        return;
      }
      done();
    };
    if (signal?.aborted) return done();
    signal?.addEventListener('abort', done);
    timer = setTimeout(finish, takeMs);
  });
}
