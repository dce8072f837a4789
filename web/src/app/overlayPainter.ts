/**
 * The landmark overlay drawn over the video: points, the face mesh's edges, the head axes, on a
 * canvas kept at the source's resolution so the landmarks' pixel coordinates land where they are.
 */
import type { FrameResult } from '../inference/frameResult';
import type { StageStats } from '../inference/stageStats';
import { MODELS } from '../models/manifest';
import type { Settings } from '../state/settings';
import { drawOverlay, uniqueEdges, type OverlayOptions } from '../ui/overlay';

export class OverlayPainter {
  private ctx: CanvasRenderingContext2D | null = null;
  private options: OverlayOptions = { points: false, mesh: true, axes: true };
  private meshEdges: Uint16Array | null = null;

  constructor() {
    void fetch(MODELS.canonicalFaceMesh.url)
      .then((r) => (r.ok ? r.json() : null))
      .then((j) => {
        if (j && Array.isArray(j.triangles)) this.meshEdges = uniqueEdges(j.triangles);
      })
      .catch(() => {
        // The overlay then shows points and axes only.
      });
  }

  setCanvas(canvas: HTMLCanvasElement | null) {
    this.ctx = canvas?.getContext('2d') ?? null;
  }

  setOptions(settings: Settings) {
    this.options = { points: settings.showPoints, mesh: settings.showMesh, axes: settings.showAxes };
  }

  /** Draw one result (nothing without a canvas); the time it takes goes to `stats` as 'overlay'. */
  draw(r: FrameResult, stats: StageStats) {
    if (!this.ctx) return;
    const t0 = performance.now();
    const cv = this.ctx.canvas;
    if (cv.width !== r.sourceWidthPx || cv.height !== r.sourceHeightPx) {
      cv.width = r.sourceWidthPx;
      cv.height = r.sourceHeightPx;
    }
    drawOverlay(this.ctx, r, this.meshEdges, this.options);
    stats.record('overlay', performance.now() - t0);
  }
}
