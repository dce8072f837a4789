/** Track edits: every result still covers the take without gaps, is marked edited, and refuses nonsense. */
import { describe, expect, it } from 'vitest';
import type { ExpressionTrack } from './format';
import { deleteSegment, mergeEqualNeighbours, moveBoundary, relabelSegment, segmentAt, trackFromLabels } from './track';
import { validateTrack } from './validate';

const TRACK: ExpressionTrack = {
  labels: ['neutral', 'wink', 'smile'],
  segments: [
    { startMs: 0, endMs: 100, label: 'neutral' },
    { startMs: 100, endMs: 300, label: 'wink' },
    { startMs: 300, endMs: 400, label: 'neutral' },
    { startMs: 400, endMs: 1000, label: 'smile' },
  ],
  origin: 'live',
  modelId: 9,
};
const labelsOf = (t: ExpressionTrack) => t.segments.map((s) => `${s.label}@${s.startMs}-${s.endMs}`);
/** The edit result is a valid track for the same take. */
const valid = (t: ExpressionTrack) => expect(validateTrack(t, 1000)).toEqual(t);

describe('track edits', () => {
  it('finds the segment under the playhead', () => {
    expect([0, 99.9, 100, 350, 999, 1000].map((t) => segmentAt(TRACK, t))).toEqual([0, 0, 1, 2, 3, 3]);
    expect(segmentAt(TRACK, -1)).toBe(-1);
    expect(segmentAt(TRACK, 1001)).toBe(-1);
  });

  it('drags a boundary, clamped so that no segment becomes shorter than a frame', () => {
    const t = moveBoundary(TRACK, 1, 150);
    expect(labelsOf(t)).toEqual(['neutral@0-150', 'wink@150-300', 'neutral@300-400', 'smile@400-1000']);
    expect(t.origin).toBe('edited');
    expect(t.modelId).toBe(9);
    valid(t);
    expect(moveBoundary(TRACK, 1, 5000, 33).segments[1]).toEqual({ startMs: 267, endMs: 300, label: 'wink' });
    expect(moveBoundary(TRACK, 1, -50, 33).segments[0]).toEqual({ startMs: 0, endMs: 33, label: 'neutral' });
    expect(TRACK.segments[1].startMs).toBe(100); // the input is untouched
    expect(() => moveBoundary(TRACK, 0, 10)).toThrow(/start of the take/);
    expect(() => moveBoundary(TRACK, 4, 10)).toThrow(/no segment 4/);
  });

  it('relabels a segment and merges it with equal neighbours', () => {
    const t = relabelSegment(TRACK, 1, 'neutral');
    expect(labelsOf(t)).toEqual(['neutral@0-400', 'smile@400-1000']);
    valid(t);
    expect(() => relabelSegment(TRACK, 1, 'tongue out')).toThrow(/not one of this take's labels/);
  });

  it('deletes a segment: its time goes to the neighbour before it, equal neighbours merge', () => {
    expect(labelsOf(deleteSegment(TRACK, 1))).toEqual(['neutral@0-400', 'smile@400-1000']);
    expect(labelsOf(deleteSegment(TRACK, 3))).toEqual(['neutral@0-100', 'wink@100-300', 'neutral@300-1000']);
    expect(labelsOf(deleteSegment(TRACK, 0))).toEqual(['wink@0-300', 'neutral@300-400', 'smile@400-1000']);
    for (const i of [0, 1, 2, 3]) valid(deleteSegment(TRACK, i));
    const one: ExpressionTrack = { ...TRACK, segments: [{ startMs: 0, endMs: 1000, label: 'neutral' }] };
    expect(() => deleteSegment(one, 0)).toThrow(/only this segment/);
  });

  it('merges equal neighbours', () => {
    const split: ExpressionTrack = {
      ...TRACK,
      segments: [
        { startMs: 0, endMs: 10, label: 'wink' },
        { startMs: 10, endMs: 20, label: 'wink' },
        { startMs: 20, endMs: 1000, label: 'smile' },
      ],
    };
    expect(labelsOf(mergeEqualNeighbours(split))).toEqual(['wink@0-20', 'smile@20-1000']);
  });

  it('builds a track from per-frame labels', () => {
    const t = trackFromLabels([0, 40, 80, 120], ['neutral', 'wink', 'wink', 'neutral'], 160);
    expect(labelsOf(t)).toEqual(['neutral@0-40', 'wink@40-120', 'neutral@120-160']);
    expect(t.labels).toEqual(['neutral', 'wink']);
    expect(validateTrack(t, 160)).toEqual(t);
    expect(() => trackFromLabels([0, 40], ['neutral'], 80)).toThrow(/2 times but 1 labels/);
    expect(() => trackFromLabels([0, 40], ['neutral', 'x'], 40)).toThrow(/must end/);
    expect(() => trackFromLabels([0], ['x'], 10, { labels: ['neutral'] })).toThrow(/not in the track's labels/);
  });
});
