import { describe, expect, it } from 'vitest';
import type { ExpressionTrack } from '../../takes/format';
import { BOUNDARY_GRAB_PX, formatTime, hitTest, msToX, tickStepMs, xToMs, zoomView } from './timelineGeometry';

const view = { startMs: 0, endMs: 10_000, widthPx: 1000 };
const track: ExpressionTrack = {
  labels: ['neutral', 'smile'],
  segments: [
    { startMs: 0, endMs: 3000, label: 'neutral' },
    { startMs: 3000, endMs: 6000, label: 'smile' },
    { startMs: 6000, endMs: 10_000, label: 'neutral' },
  ],
  origin: 'live',
  modelId: null,
};

describe('timeline geometry', () => {
  it('maps time to pixels and back', () => {
    expect(msToX(view, 2500)).toBe(250);
    expect(xToMs(view, 250)).toBe(2500);
    expect(xToMs(view, -20)).toBe(0);
    expect(xToMs(view, 5000)).toBe(10_000);
  });

  it('grabs a boundary near it and the segment elsewhere', () => {
    expect(hitTest(view, track, 300 + BOUNDARY_GRAB_PX - 1)).toEqual({ kind: 'boundary', index: 1 });
    expect(hitTest(view, track, 601)).toEqual({ kind: 'boundary', index: 2 });
    expect(hitTest(view, track, 450)).toEqual({ kind: 'segment', index: 1 });
    expect(hitTest(view, track, 1000)).toEqual({ kind: 'segment', index: 2 });
  });

  it('never offers the ends of the take as boundaries', () => {
    expect(hitTest(view, track, 0)).toEqual({ kind: 'segment', index: 0 });
  });

  it('zooms around the pointer and stays inside the take', () => {
    const z = zoomView(view, 0.5, 5000, 10_000);
    expect(z.endMs - z.startMs).toBe(5000);
    expect(z.startMs).toBe(2500);
    const edge = zoomView(view, 0.5, 0, 10_000);
    expect(edge.startMs).toBe(0);
    const out = zoomView(z, 10, 5000, 10_000);
    expect(out).toMatchObject({ startMs: 0, endMs: 10_000 });
  });

  it('spaces ruler ticks for readability', () => {
    expect(tickStepMs(view)).toBe(1000);
    expect(tickStepMs({ ...view, endMs: 60_000 })).toBe(5000);
  });

  it('formats positions as m:ss.t', () => {
    expect(formatTime(0)).toBe('0:00.0');
    expect(formatTime(75_340)).toBe('1:15.3');
  });
});
