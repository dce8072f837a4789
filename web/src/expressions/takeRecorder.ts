/**
 * One take from the live session: every tracked frame for `takeMs` into a RecordingBuilder — and
 * on, up to `maxStretch` × as long, until it has `minFrames` (a slow machine tracks fewer per second).
 */
import type { LiveSession } from '../app/liveSession';
import type { BlockName } from '../features';
import { RecordingBuilder } from './recording';

export function recordTake(
  session: Pick<LiveSession, 'addFrameListener'>,
  blocks: readonly BlockName[],
  takeMs: number,
  onFrames: (kept: number) => void = () => {},
  minFrames = 10,
  maxStretch = 3,
): Promise<RecordingBuilder> {
  return new Promise((resolve) => {
    const builder = new RecordingBuilder(blocks);
    const unsubscribe = session.addFrameListener((r) => {
      if (builder.add(r)) onFrames(builder.counts.kept);
    });
    const started = performance.now();
    const finish = () => {
      if (builder.counts.kept < minFrames && performance.now() - started < maxStretch * takeMs) {
        setTimeout(finish, 100);
        return;
      }
      unsubscribe();
      resolve(builder);
    };
    setTimeout(finish, takeMs);
  });
}
