/**
 * The take timeline: a ruler to scrub (Shift+drag sets a loop range), the expression track as
 * coloured segments (click selects, drag a boundary to move it), an optional candidate track from
 * a re-decode, and the probability plot of the take underneath. Drawn on one canvas; the playhead
 * is fed imperatively (setPosition) so playback never re-renders React.
 */
import { forwardRef, useCallback, useEffect, useImperativeHandle, useRef, useState } from 'react';
import type { ExpressionTrack, Take } from '../../takes/format';
import type { LoopRange } from '../../takes/player';
import { normaliseLoop } from '../../takes/player';
import { labelColour } from '../probabilityHistory';
import { formatTime, hitTest, msToX, tickStepMs, xToMs, zoomView, type TimelineView } from './timelineGeometry';

export interface TimelineHandle {
  setPosition(ms: number): void;
}

interface Props {
  take: Take;
  track: ExpressionTrack;
  /** A re-decoded track waiting to be accepted, drawn under the current one. */
  candidate: ExpressionTrack | null;
  /** Per-frame posteriors to plot (the candidate's when there is one), in `plotLabels` order. */
  posteriors: readonly (readonly number[] | null)[];
  plotLabels: readonly string[];
  loop: LoopRange | null;
  selected: number | null;
  onSeek(ms: number): void;
  onSelect(index: number | null): void;
  /** A boundary drag: `done` false while dragging (preview), true once on release (commit, undoable). */
  onMoveBoundary(index: number, ms: number, done: boolean): void;
  onLoop(range: LoopRange | null): void;
}

const RULER = 18;
const STRIP = 30;
const CAND = 16;
const PLOT = 80;

type Drag = { kind: 'scrub' } | { kind: 'loop'; fromMs: number } | { kind: 'boundary'; index: number } | null;

export const Timeline = forwardRef<TimelineHandle, Props>(function Timeline(props, ref) {
  const { take, track, candidate, posteriors, plotLabels, loop, selected } = props;
  const canvas = useRef<HTMLCanvasElement>(null);
  const position = useRef(0);
  const dirty = useRef(true);
  const [widthPx, setWidthPx] = useState(600);
  const [view, setView] = useState<TimelineView>({ startMs: 0, endMs: Math.max(1, take.durationMs), widthPx: 600 });
  const drag = useRef<Drag>(null);
  const propsRef = useRef(props);
  propsRef.current = props;
  const height = RULER + STRIP + (candidate ? CAND + 2 : 0) + PLOT + 6;

  useImperativeHandle(ref, () => ({
    setPosition(ms: number) {
      if (ms !== position.current) {
        position.current = ms;
        dirty.current = true;
      }
    },
  }));

  // A new take resets the view to all of it.
  useEffect(() => {
    setView((v) => ({ ...v, startMs: 0, endMs: Math.max(1, take.durationMs) }));
  }, [take]);
  useEffect(() => setView((v) => ({ ...v, widthPx })), [widthPx]);
  useEffect(() => {
    dirty.current = true;
  }, [track, candidate, posteriors, loop, selected, view]);

  useEffect(() => {
    const cv = canvas.current;
    if (!cv) return;
    const ro = new ResizeObserver(([e]) => setWidthPx(Math.max(200, Math.floor(e.contentRect.width))));
    ro.observe(cv.parentElement!);
    return () => ro.disconnect();
  }, []);

  const draw = useCallback(() => {
    const cv = canvas.current;
    const ctx = cv?.getContext('2d');
    if (!cv || !ctx) return;
    const w = cv.width;
    ctx.clearRect(0, 0, w, cv.height);
    const x = (t: number) => msToX(view, t);
    // Ruler.
    ctx.fillStyle = 'rgba(255,255,255,0.06)';
    ctx.fillRect(0, 0, w, RULER);
    ctx.fillStyle = 'rgba(255,255,255,0.55)';
    ctx.strokeStyle = 'rgba(255,255,255,0.25)';
    ctx.font = '10px system-ui, sans-serif';
    const step = tickStepMs(view);
    for (let t = Math.ceil(view.startMs / step) * step; t <= view.endMs; t += step) {
      const tx = Math.round(x(t)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(tx, RULER - 5);
      ctx.lineTo(tx, RULER);
      ctx.stroke();
      ctx.fillText(formatTime(t), tx + 2, 10);
    }
    // Loop range.
    if (loop) {
      ctx.fillStyle = 'rgba(120,180,255,0.18)';
      ctx.fillRect(x(loop.startMs), 0, x(loop.endMs) - x(loop.startMs), cv.height);
    }
    const drawTrack = (tr: ExpressionTrack, y: number, h: number, withText: boolean) => {
      tr.segments.forEach((s, i) => {
        const x0 = x(s.startMs);
        const x1 = x(s.endMs);
        if (x1 < 0 || x0 > w) return;
        ctx.fillStyle = labelColour(tr.labels.indexOf(s.label));
        ctx.globalAlpha = s.label === tr.labels[0] ? 0.35 : 0.85;
        ctx.fillRect(x0, y, Math.max(1, x1 - x0), h);
        ctx.globalAlpha = 1;
        if (withText && x1 - x0 > 40) {
          ctx.fillStyle = '#fff';
          ctx.fillText(s.label, Math.max(0, x0) + 4, y + h / 2 + 3);
        }
        if (withText && i === selected) {
          ctx.strokeStyle = '#fff';
          ctx.lineWidth = 2;
          ctx.strokeRect(x0 + 1, y + 1, Math.max(1, x1 - x0 - 2), h - 2);
          ctx.lineWidth = 1;
        }
      });
    };
    drawTrack(track, RULER, STRIP, true);
    let y = RULER + STRIP;
    if (candidate) {
      drawTrack(candidate, y + 2, CAND, false);
      y += CAND + 2;
    }
    // Probability plot.
    const py = y + 4;
    ctx.strokeStyle = 'rgba(255,255,255,0.1)';
    ctx.strokeRect(0.5, py + 0.5, w - 1, PLOT - 1);
    plotLabels.forEach((label, li) => {
      // The same colour as the label's segments.
      const ci = track.labels.indexOf(label);
      ctx.strokeStyle = labelColour(ci >= 0 ? ci : li);
      ctx.lineWidth = li === 0 ? 1 : 1.6;
      ctx.beginPath();
      let pen = false;
      take.frames.forEach((f, k) => {
        const p = posteriors[k];
        if (!p || f.tMs < view.startMs - 100 || f.tMs > view.endMs + 100) {
          pen = false;
          return;
        }
        const px = x(f.tMs);
        const yy = py + PLOT - 2 - p[li] * (PLOT - 4);
        if (pen) ctx.lineTo(px, yy);
        else ctx.moveTo(px, yy);
        pen = true;
      });
      ctx.stroke();
    });
    ctx.lineWidth = 1;
    // Playhead.
    const hx = Math.round(x(position.current)) + 0.5;
    ctx.strokeStyle = '#ff5050';
    ctx.beginPath();
    ctx.moveTo(hx, 0);
    ctx.lineTo(hx, cv.height);
    ctx.stroke();
  }, [view, track, candidate, posteriors, plotLabels, loop, selected, take]);

  useEffect(() => {
    let raf = 0;
    const tick = () => {
      raf = requestAnimationFrame(tick);
      if (!dirty.current) return;
      dirty.current = false;
      draw();
    };
    raf = requestAnimationFrame(tick);
    return () => cancelAnimationFrame(raf);
  }, [draw]);

  const localX = (e: React.PointerEvent | React.WheelEvent) => {
    const r = canvas.current!.getBoundingClientRect();
    return ((e.clientX - r.left) / r.width) * view.widthPx;
  };

  const onPointerDown = (e: React.PointerEvent) => {
    const px = localX(e);
    const r = canvas.current!.getBoundingClientRect();
    const py = e.clientY - r.top;
    canvas.current!.setPointerCapture(e.pointerId);
    const p = propsRef.current;
    if (py < RULER || py > RULER + STRIP) {
      if (e.shiftKey) drag.current = { kind: 'loop', fromMs: xToMs(view, px) };
      else {
        drag.current = { kind: 'scrub' };
        p.onSeek(xToMs(view, px));
      }
      return;
    }
    const hit = hitTest(view, p.track, px);
    if (hit.kind === 'boundary') drag.current = { kind: 'boundary', index: hit.index };
    else {
      p.onSelect(hit.kind === 'segment' ? hit.index : null);
      p.onSeek(xToMs(view, px));
      drag.current = { kind: 'scrub' };
    }
  };
  const onPointerMove = (e: React.PointerEvent) => {
    const d = drag.current;
    const px = localX(e);
    const p = propsRef.current;
    if (!d) {
      const r = canvas.current!.getBoundingClientRect();
      const py = e.clientY - r.top;
      const over = py >= RULER && py <= RULER + STRIP ? hitTest(view, p.track, px) : { kind: 'none' as const };
      canvas.current!.style.cursor = over.kind === 'boundary' ? 'ew-resize' : 'pointer';
      return;
    }
    if (d.kind === 'scrub') p.onSeek(xToMs(view, px));
    else if (d.kind === 'boundary') p.onMoveBoundary(d.index, xToMs(view, px), false);
    else p.onLoop(normaliseLoop(d.fromMs, xToMs(view, px), take.durationMs));
  };
  const onPointerUp = (e: React.PointerEvent) => {
    const d = drag.current;
    drag.current = null;
    if (d?.kind === 'boundary') propsRef.current.onMoveBoundary(d.index, xToMs(view, localX(e)), true);
  };
  const onWheel = (e: React.WheelEvent) => {
    if (!e.ctrlKey && !e.altKey) return;
    setView((v) => zoomView(v, e.deltaY > 0 ? 1.25 : 0.8, xToMs(v, localX(e)), take.durationMs));
  };

  return (
    <div className="take-timeline" data-testid="take-timeline">
      <canvas
        ref={canvas}
        width={widthPx}
        height={height}
        style={{ width: '100%', height }}
        onPointerDown={onPointerDown}
        onPointerMove={onPointerMove}
        onPointerUp={onPointerUp}
        onWheel={onWheel}
        aria-label="Take timeline: ruler, expression track and probabilities"
        data-view-start={view.startMs}
        data-view-end={view.endMs}
      />
      <div className="take-timeline-legend">
        {track.labels.map((l, i) => (
          <span key={l} style={{ color: labelColour(i) }}>■ {l}</span>
        ))}
        <span className="hint">Click a segment to select it · drag a boundary · Shift+drag the ruler to loop · Ctrl+wheel zooms</span>
      </div>
    </div>
  );
});
