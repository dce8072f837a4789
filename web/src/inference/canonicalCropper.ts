/**
 * The canonical network's face crop, cut in the tracking worker (where the frame is) and sent to
 * the canonical worker: the only per-frame cost the network adds to tracking. Box crops (face-api,
 * fer) are RGBA from one drawImage; the aligned crop (user-trained CNNs) is the recogniser's
 * 100 × 100 grey crop.
 */
import { makeCrop } from './crop';
import { normalizeFlatFace } from '../features/normalize';
import { cropPlacement, ferPlacement } from '../canonical/faceBox';
import type { CanonicalModelInfo, CropPixels } from '../canonical/modelInfo';

/** Cuts the network's crop out of a frame (in the tracking worker, where the frame is). */
export class CanonicalCropper {
  private readonly ctx: OffscreenCanvasRenderingContext2D | null = null;
  readonly size: number;

  constructor(private readonly info: Pick<CanonicalModelInfo, 'size' | 'boxScale' | 'crop'>) {
    this.size = info.size;
    if (info.crop === 'aligned') return;
    const canvas = new OffscreenCanvas(info.size, info.size);
    const ctx = canvas.getContext('2d', { willReadFrequently: true });
    if (!ctx) throw new Error('no 2D canvas in this worker');
    this.ctx = ctx;
  }

  /** The crop's pixels, or null when the landmarks give no box. */
  crop(image: CanvasImageSource, landmarks: ArrayLike<number>, widthPx: number, heightPx: number): CropPixels | null {
    const { size } = this.info;
    if (this.info.crop === 'aligned') {
      const frame = normalizeFlatFace(landmarks, widthPx, heightPx);
      if (!frame.ok) return null;
      return { data: makeCrop(image, frame.matrixPxToCrop), size, channels: 1 };
    }
    const p = this.info.crop === 'fer-box' ? ferPlacement(landmarks, widthPx, heightPx, size) : cropPlacement(landmarks, widthPx, heightPx, size, this.info.boxScale);
    if (!p) return null;
    const ctx = this.ctx!;
    ctx.fillStyle = '#000';
    ctx.fillRect(0, 0, size, size);
    ctx.imageSmoothingQuality = 'high';
    // A VideoFrame is drawn through a window around the box (no copy), so the browser converts only
    // that part of the frame to RGB (see inference/crop.ts makeCrop for the measurement).
    const sub = videoWindow(image, p.sx, p.sy, p.sw, p.sh);
    if (sub) {
      try {
        ctx.drawImage(sub.frame, p.sx - sub.x, p.sy - sub.y, p.sw, p.sh, p.dx, p.dy, p.dw, p.dh);
      } finally {
        sub.frame.close();
      }
    } else {
      ctx.drawImage(image, p.sx, p.sy, p.sw, p.sh, p.dx, p.dy, p.dw, p.dh);
    }
    return { data: ctx.getImageData(0, 0, size, size).data, size, channels: 4 };
  }
}

/** An even-aligned sub-frame of a plain VideoFrame holding the rectangle, or null (draw the whole image). */
function videoWindow(image: CanvasImageSource, x: number, y: number, w: number, h: number): { frame: VideoFrame; x: number; y: number } | null {
  if (typeof VideoFrame === 'undefined' || !(image instanceof VideoFrame)) return null;
  const meta = image as VideoFrame & { readonly rotation?: number; readonly flip?: boolean };
  const v = image.visibleRect;
  const fw = image.displayWidth, fh = image.displayHeight;
  if (!v || v.x !== 0 || v.y !== 0 || v.width !== fw || v.height !== fh || meta.rotation || meta.flip) return null;
  const x0 = Math.max(0, Math.floor(x) & ~1), y0 = Math.max(0, Math.floor(y) & ~1);
  const x1 = Math.min(fw & ~1, (Math.ceil(x + w) + 1) & ~1), y1 = Math.min(fh & ~1, (Math.ceil(y + h) + 1) & ~1);
  if (!(x1 > x0 && y1 > y0)) return null;
  try {
    return { frame: new VideoFrame(image, { visibleRect: { x: x0, y: y0, width: x1 - x0, height: y1 - y0 } }), x: x0, y: y0 };
  } catch {
    return null;
  }
}
