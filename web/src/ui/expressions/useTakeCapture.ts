/**
 * Recording a take of one expression from the live source, as a small state machine: idle →
 * countdown (seconds left) → recording (frames so far) → idle, with Esc cancelling at any point.
 * A slow machine records on until the take has the frames training needs (expressions/takeRecorder.ts).
 */
import { useRef, useState } from 'react';
import type { ExpressionSet, RecordingData } from '../../api/client';
import { describeTake, featureModeFor, type RecordingBuilder } from '../../expressions/recording';
import { MIN_TAKE_FRAMES, recordTake } from '../../expressions/takeRecorder';
import type { SessionPort } from '../../session/port';

const THUMBS_PER_TAKE = 6;

export type Capture =
  | { readonly phase: 'countdown'; readonly expressionId: number; readonly replaceId: number | null; readonly secondsLeft: number }
  | { readonly phase: 'recording'; readonly expressionId: number; readonly replaceId: number | null; readonly frames: number };

function grabThumbnail(el: HTMLVideoElement | HTMLImageElement | undefined, mirror: boolean): string | null {
  if (!el) return null;
  const w0 = el instanceof HTMLVideoElement ? el.videoWidth : el.naturalWidth;
  const h0 = el instanceof HTMLVideoElement ? el.videoHeight : el.naturalHeight;
  if (!w0 || !h0) return null;
  const c = document.createElement('canvas');
  c.height = 48;
  c.width = Math.round((48 * w0) / h0);
  const ctx = c.getContext('2d');
  if (!ctx) return null;
  if (mirror) {
    ctx.translate(c.width, 0);
    ctx.scale(-1, 1);
  }
  ctx.drawImage(el, 0, 0, c.width, c.height);
  return c.toDataURL('image/jpeg', 0.7);
}

export interface TakeCaptureDeps {
  readonly session: SessionPort;
  readonly set: ExpressionSet | null;
  readonly countdownS: number;
  readonly takeS: number;
  readonly mirror: boolean;
  readonly saveTake: (expressionId: number, replaceId: number | null, data: RecordingData, pics: string[]) => Promise<void>;
  readonly info: (text: string) => void;
  readonly fail: (err: unknown) => void;
  readonly clearMessage: () => void;
}

export function useTakeCapture({ session, set, countdownS, takeS, mirror, saveTake, info, fail, clearMessage }: TakeCaptureDeps) {
  const [capture, setCapture] = useState<Capture | null>(null);
  const cancelCapture = useRef<(() => void) | null>(null);

  /** Count down, then record a take of `expressionId` (replacing take `replaceId` when given). */
  const startCapture = (expressionId: number, replaceId: number | null) => {
    if (!set || capture) return;
    const source = session.currentSource;
    if (!source) return fail(new Error('Start the camera (or open a video) first — or upload clips for this expression.'));
    clearMessage();
    const blocks = set.featureBlocks as RecordingBuilder['blocks'];
    session.setFeatureMode(featureModeFor(blocks)); // now, so not even a countdown of 0 loses frames
    let cancelled = false;
    let timers: ReturnType<typeof setTimeout>[] = [];
    const take = new AbortController();
    cancelCapture.current = () => {
      cancelled = true;
      timers.forEach(clearTimeout);
      take.abort();
      setCapture(null);
      cancelCapture.current = null;
      info('Recording cancelled.');
    };
    const record = async () => {
      if (cancelled) return;
      const pics: string[] = [];
      setCapture({ phase: 'recording', expressionId, replaceId, frames: 0 });
      const takeMs = takeS * 1000;
      for (let k = 0; k < THUMBS_PER_TAKE; k++) {
        timers.push(setTimeout(() => {
          const p = grabThumbnail(session.currentSource?.element, mirror);
          if (p) pics.push(p);
        }, ((k + 0.5) * takeMs) / THUMBS_PER_TAKE));
      }
      // A slow machine (few frames per second) records on until the take has enough frames.
      const builder = await recordTake(session, blocks, takeMs, {
        signal: take.signal,
        onFrames: (kept) => setCapture((c) => (c && c.phase === 'recording' ? { ...c, frames: kept } : c)),
      });
      if (cancelled) return;
      cancelCapture.current = null;
      setCapture(null);
      const counts = builder.counts;
      const text = describeTake(counts, MIN_TAKE_FRAMES);
      if (counts.kept < MIN_TAKE_FRAMES) return fail(new Error(text));
      saveTake(expressionId, replaceId, builder.toRecordingData(), pics).then(() => info(text), fail);
    };
    const tick = (left: number) => {
      if (cancelled) return;
      if (left <= 0) return void record();
      setCapture({ phase: 'countdown', expressionId, replaceId, secondsLeft: left });
      timers.push(setTimeout(() => tick(left - 1), 1000));
    };
    timers = [];
    tick(countdownS);
  };

  /** Esc: stop the countdown or the take now; false when nothing was running. */
  const cancel = (): boolean => {
    if (!cancelCapture.current) return false;
    cancelCapture.current();
    return true;
  };

  return { capture, startCapture, cancel };
}
