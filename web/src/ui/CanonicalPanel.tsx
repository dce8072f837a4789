/**
 * The canonical recogniser live: a bar per expression (the network's probability this frame) and
 * the smoothed probabilities over the last 10 s. Fed imperatively per frame, like the blendshape panel.
 */
import { forwardRef, useImperativeHandle, useRef, useState } from 'react';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import type { CanonicalResult } from '../canonical/result';
import { ProbabilityPlot, type ProbabilityPlotHandle } from './ProbabilityPlot';
import { labelColour } from './probabilityHistory';

export interface CanonicalPanelHandle {
  update(tMs: number, r: CanonicalResult | null | undefined): void;
}

/** `model`: the id of the network in use (data-model, for tests and the curious), or null. */
export const CanonicalPanel = forwardRef<CanonicalPanelHandle, { status: string | null; model?: string | null }>(function CanonicalPanel({ status, model = null }, ref) {
  const bars = useRef<(HTMLDivElement | null)[]>([]);
  const values = useRef<(HTMLSpanElement | null)[]>([]);
  const plot = useRef<ProbabilityPlotHandle>(null);
  const root = useRef<HTMLDivElement>(null);
  const [seen, setSeen] = useState(false);

  useImperativeHandle(ref, () => ({
    update(tMs, r) {
      if (!r) return;
      if (!seen) setSeen(true);
      r.labels.forEach((_, i) => {
        const p = r.probabilities[i];
        const bar = bars.current[i];
        if (bar) bar.style.width = `${(p * 100).toFixed(1)}%`;
        const v = values.current[i];
        if (v) v.textContent = p.toFixed(2);
      });
      root.current?.setAttribute('data-label', r.label);
      plot.current?.push(tMs, r.labels, r.posterior, r.label);
    },
  }));

  return (
    <div className="canonical" ref={root} data-testid="canonical-panel" data-model={model ?? 'none'}>
      {status && <p className="muted" data-testid="canonical-status">{status}</p>}
      {CANONICAL_LABELS.map((label, i) => (
        <div className="canonical-row" key={label} data-label={label}>
          <span className="canonical-name">{label}</span>
          <div className="canonical-track"><div className="canonical-bar" ref={(el) => void (bars.current[i] = el)} style={{ background: labelColour(i) }} /></div>
          <span className="canonical-value" ref={(el) => void (values.current[i] = el)}>–</span>
        </div>
      ))}
      {seen && <ProbabilityPlot ref={plot} />}
    </div>
  );
});
