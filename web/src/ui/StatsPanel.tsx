/** fps and per-stage timings (median / 95th percentile over the last frames). */
import type { SessionSnapshot } from '../session/port';

const STAGE_LABELS: Record<string, string> = {
  capture: 'capture (main)',
  queue: 'queue to worker',
  landmarks: 'landmarks',
  pose: 'pose',
  rig: 'rig + smoothing',
  worker: 'worker total',
  'render:cutout': 'render cutout (main)',
  'render:mesh': 'render mesh (main)',
  overlay: 'overlay (main)',
};

export function StatsPanel({ snapshot }: { snapshot: SessionSnapshot | null }) {
  if (!snapshot) return null;
  return (
    <div className="stats" data-testid="stats">
      <div className="stats-head">
        <strong data-testid="fps">{snapshot.fps.toFixed(1)} fps</strong>
        <span>{snapshot.framesProcessed} frames · {snapshot.droppedFrames} dropped</span>
      </div>
      <table>
        <thead>
          <tr>
            <th>stage</th>
            <th>median ms</th>
            <th>p95 ms</th>
          </tr>
        </thead>
        <tbody>
          {snapshot.stages.map((s) => (
            <tr key={s.stage}>
              <td>{STAGE_LABELS[s.stage] ?? s.stage}</td>
              <td>{s.medianMs.toFixed(2)}</td>
              <td>{s.p95Ms.toFixed(2)}</td>
            </tr>
          ))}
        </tbody>
      </table>
    </div>
  );
}
