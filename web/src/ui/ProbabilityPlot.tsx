/**
 * Live plot of every expression's probability over the last ~10 s, with the decided label as a
 * coloured strip underneath and the current label in words. Fed imperatively per frame (never
 * through React state), redrawn at most once per animation frame.
 */
import { forwardRef, useEffect, useImperativeHandle, useRef, useState } from 'react';
import { labelColour, ProbabilityHistory } from './probabilityHistory';

export interface ProbabilityPlotHandle {
  push(tMs: number, labels: readonly string[], posterior: ArrayLike<number>, label: string): void;
  clear(): void;
}

const STRIP_PX = 10;

export const ProbabilityPlot = forwardRef<ProbabilityPlotHandle, { thresholds?: Readonly<Record<string, number>> }>(function ProbabilityPlot(
  { thresholds = {} },
  ref,
) {
  const canvas = useRef<HTMLCanvasElement>(null);
  const history = useRef(new ProbabilityHistory());
  const labelEl = useRef<HTMLSpanElement>(null);
  const [labels, setLabels] = useState<string[]>([]);
  const dirty = useRef(false);
  const thresholdsRef = useRef(thresholds);
  thresholdsRef.current = thresholds;

  useImperativeHandle(ref, () => ({
    push(tMs, ls, posterior, label) {
      const before = history.current.labels.join('|');
      history.current.push(tMs, ls, posterior, label);
      if (history.current.labels.join('|') !== before) setLabels(history.current.labels);
      if (labelEl.current && labelEl.current.textContent !== label) {
        labelEl.current.textContent = label;
        labelEl.current.style.color = labelColour(ls.indexOf(label));
        labelEl.current.dataset.label = label;
      }
      dirty.current = true;
    },
    clear() {
      history.current.clear();
      dirty.current = true;
    },
  }));

  useEffect(() => {
    let raf = 0;
    const draw = () => {
      raf = requestAnimationFrame(draw);
      const cv = canvas.current;
      if (!cv || !dirty.current) return;
      dirty.current = false;
      const ctx = cv.getContext('2d');
      if (!ctx) return;
      const w = cv.width;
      const h = cv.height;
      const plotH = h - STRIP_PX - 2;
      ctx.clearRect(0, 0, w, h);
      const h0 = history.current;
      const entries = h0.all;
      const ls = h0.labels;
      if (!entries.length) return;
      const tEnd = entries[entries.length - 1].tMs;
      const x = (t: number) => w - ((tEnd - t) / h0.windowMs) * w;
      const y = (p: number) => plotH - p * plotH;
      ctx.strokeStyle = 'rgba(255,255,255,0.12)';
      ctx.lineWidth = 1;
      for (const p of [0.25, 0.5, 0.75]) {
        ctx.beginPath();
        ctx.moveTo(0, y(p));
        ctx.lineTo(w, y(p));
        ctx.stroke();
      }
      ls.forEach((label, i) => {
        ctx.strokeStyle = labelColour(i);
        const th = thresholdsRef.current[label];
        if (i > 0 && th !== undefined) {
          ctx.setLineDash([3, 4]);
          ctx.globalAlpha = 0.5;
          ctx.beginPath();
          ctx.moveTo(0, y(th));
          ctx.lineTo(w, y(th));
          ctx.stroke();
          ctx.setLineDash([]);
          ctx.globalAlpha = 1;
        }
        ctx.lineWidth = i === 0 ? 1 : 1.8;
        ctx.beginPath();
        entries.forEach((e, k) => (k ? ctx.lineTo(x(e.tMs), y(e.posterior[i])) : ctx.moveTo(x(e.tMs), y(e.posterior[i]))));
        ctx.stroke();
      });
      for (const s of h0.segments()) {
        ctx.fillStyle = labelColour(ls.indexOf(s.label));
        const x0 = x(s.startMs);
        ctx.fillRect(x0, h - STRIP_PX, Math.max(1, x(s.endMs) - x0 + 1), STRIP_PX);
      }
    };
    raf = requestAnimationFrame(draw);
    return () => cancelAnimationFrame(raf);
  }, []);

  return (
    <div className="prob-plot" data-testid="probability-plot">
      <div className="prob-plot-head">
        Now: <span ref={labelEl} className="prob-label" data-testid="current-label">—</span>
      </div>
      <canvas ref={canvas} width={320} height={120} aria-label="Probability of each expression over the last 10 seconds" />
      <div className="prob-legend">
        {labels.map((l, i) => (
          <span key={l} style={{ color: labelColour(i) }}>■ {l}</span>
        ))}
      </div>
    </div>
  );
});
