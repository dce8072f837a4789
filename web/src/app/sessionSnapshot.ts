/**
 * What React hears of the live session: one low-rate snapshot of the feed and the recognisers,
 * so per-frame state never goes through React.
 */
import type { SessionSnapshot } from '../session/port';
import type { FrameFeed } from './frameFeed';
import type { RecognizerWiring } from './recognizerWiring';

export function sessionSnapshot(feed: FrameFeed, recognizers: RecognizerWiring, nowMs: number): SessionSnapshot {
  const tracker = feed.tracker;
  return {
    tracker: tracker.status,
    sourceLabel: feed.source?.label ?? null,
    faceCount: feed.latest?.faceCount ?? 0,
    msSinceFace: nowMs - feed.lastFaceMs,
    framesProcessed: feed.framesProcessed,
    droppedFrames: tracker.droppedFrames,
    fps: feed.stats.fps(),
    stages: feed.stats.summary(),
    firstFrameMs: feed.firstFrameMs,
    canonical: recognizers.canonicalStatus,
    canonicalPaused: tracker.canonicalPaused,
    canonicalNote: recognizers.note,
    canonicalModel: tracker.canonicalModelId,
    frameError: feed.frameError(nowMs),
    retarget: tracker.retargetStatus,
    sharedExpression: tracker.sharedExpressionStatus,
  };
}
