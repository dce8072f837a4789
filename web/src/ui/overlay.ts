/**
 * Tracking overlay on a canvas over the preview: landmark points, the tessellated mesh and head-pose
 * axes. Drawn in image coordinates; the canvas is mirrored by CSS together with the video.
 */
import type { FrameResult } from '../inference/frameResult';

export interface OverlayOptions {
  readonly points: boolean;
  readonly mesh: boolean;
  readonly axes: boolean;
}

/** MediaPipe's geometry pipeline uses a perspective camera with a 63° vertical field of view. */
const VERTICAL_FOV_RAD = (63 * Math.PI) / 180;

/** Project a camera-space point (cm) to normalised image coordinates. */
export function projectToImage(x: number, y: number, z: number, aspect: number): [number, number] {
  const f = 1 / Math.tan(VERTICAL_FOV_RAD / 2);
  const ndcX = (f * x) / -z / aspect;
  const ndcY = (f * y) / -z;
  return [(ndcX + 1) / 2, (1 - ndcY) / 2];
}

/** Each triangle edge once (shared edges are drawn twice otherwise): ~1,360 lines instead of 2,694. */
export function uniqueEdges(triangles: ArrayLike<number>): Uint16Array {
  const seen = new Set<number>();
  const out: number[] = [];
  for (let t = 0; t + 2 < triangles.length; t += 3) {
    for (const [a, b] of [[triangles[t], triangles[t + 1]], [triangles[t + 1], triangles[t + 2]], [triangles[t + 2], triangles[t]]]) {
      const key = a < b ? a * 65536 + b : b * 65536 + a;
      if (seen.has(key)) continue;
      seen.add(key);
      out.push(a, b);
    }
  }
  return Uint16Array.from(out);
}

export function drawOverlay(
  ctx: CanvasRenderingContext2D,
  result: FrameResult | null,
  edges: Uint16Array | null,
  opts: OverlayOptions,
) {
  const { width: w, height: h } = ctx.canvas;
  ctx.clearRect(0, 0, w, h);
  if (!result) return;
  ctx.lineWidth = Math.max(1, w / 640);
  // Boxes of every face; the tracked one is highlighted so a crowd is easy to read.
  result.faceBoxes.forEach(([x0, y0, x1, y1], i) => {
    const tracked = i === result.faceIndex;
    ctx.strokeStyle = tracked ? 'rgba(120, 255, 160, 0.8)' : 'rgba(255, 255, 255, 0.4)';
    ctx.setLineDash(tracked ? [] : [6, 4]);
    ctx.strokeRect(x0 * w, y0 * h, (x1 - x0) * w, (y1 - y0) * h);
  });
  ctx.setLineDash([]);
  const lm = result.landmarks;
  if (!lm) return;
  if (opts.mesh && edges) {
    ctx.strokeStyle = 'rgba(120, 220, 255, 0.45)';
    ctx.beginPath();
    for (let e = 0; e < edges.length; e += 2) {
      const a = edges[e] * 3, b = edges[e + 1] * 3;
      ctx.moveTo(lm[a] * w, lm[a + 1] * h);
      ctx.lineTo(lm[b] * w, lm[b + 1] * h);
    }
    ctx.stroke();
  }
  if (opts.points) {
    ctx.fillStyle = 'rgba(255, 230, 90, 0.9)';
    const r = Math.max(1, w / 500);
    for (let i = 0; i < lm.length; i += 3) ctx.fillRect(lm[i] * w - r / 2, lm[i + 1] * h - r / 2, r, r);
  }
  if (opts.axes && result.transformMatrix) {
    const m = result.transformMatrix;
    const aspect = w / h;
    const o = projectToImage(m[12], m[13], m[14], aspect);
    const axisCm = 6;
    const colours = ['#ff5a5a', '#5aff7a', '#5aa0ff'];
    ctx.lineWidth = Math.max(2, w / 240);
    for (let k = 0; k < 3; k++) {
      const p = projectToImage(m[12] + m[k * 4] * axisCm, m[13] + m[k * 4 + 1] * axisCm, m[14] + m[k * 4 + 2] * axisCm, aspect);
      ctx.strokeStyle = colours[k];
      ctx.beginPath();
      ctx.moveTo(o[0] * w, o[1] * h);
      ctx.lineTo(p[0] * w, p[1] * h);
      ctx.stroke();
    }
  }
}
