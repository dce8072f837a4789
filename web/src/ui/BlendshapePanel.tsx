/**
 * 52 live blendshape bars. Bars are updated imperatively (at most 10 times a second) from the
 * session's frame callback; React renders the rows once.
 */
import { forwardRef, useImperativeHandle, useRef } from 'react';
import { BLENDSHAPE_NAMES } from '../geometry/blendshapes';

export interface BlendshapePanelHandle {
  update(scores: Float32Array | null): void;
}

export const BlendshapePanel = forwardRef<BlendshapePanelHandle>(function BlendshapePanel(_props, ref) {
  const bars = useRef<(HTMLDivElement | null)[]>([]);
  const values = useRef<(HTMLSpanElement | null)[]>([]);
  const last = useRef(0);
  useImperativeHandle(ref, () => ({
    update(scores) {
      const now = performance.now();
      if (now - last.current < 100) return;
      last.current = now;
      for (let i = 0; i < BLENDSHAPE_NAMES.length; i++) {
        const v = scores ? scores[i] : 0;
        const bar = bars.current[i];
        if (bar) bar.style.transform = `scaleX(${v.toFixed(3)})`;
        const label = values.current[i];
        if (label) label.textContent = v.toFixed(2);
      }
    },
  }));
  return (
    <div className="blendshapes" data-testid="blendshape-panel">
      {BLENDSHAPE_NAMES.map((name, i) => (
        <div className="bs-row" key={name} title={name}>
          <span className="bs-name">{name}</span>
          <div className="bs-track">
            <div className="bs-bar" ref={(el) => void (bars.current[i] = el)} data-blendshape={name} />
          </div>
          <span className="bs-value" ref={(el) => void (values.current[i] = el)}>0.00</span>
        </div>
      ))}
    </div>
  );
});
