/**
 * The normalised grey face crop, made with a canvas (the one module here that needs canvas APIs;
 * OffscreenCanvas exists in workers). Pixel parity with OpenCV's crop is not expected (different
 * resampling, and outside the image the canvas is transparent black, read as grey 0, where OpenCV
 * replicates the border); parity is checked on the matrix and on everything computed from a crop.
 */
import type { GreyCrop } from '../features/appearance';
import { CROP_SIZE_PX, type AffinePxToCrop } from '../features/normalize';

/** grey = round(0.299 R + 0.587 G + 0.114 B), the formula recognition/features/crop.py uses. */
export function rgbaToGrey(rgba: ArrayLike<number>, out: Uint8Array = new Uint8Array(rgba.length / 4)): Uint8Array {
  for (let i = 0, j = 0; j < out.length; i += 4, j++) {
    out[j] = Math.floor(0.299 * rgba[i] + 0.587 * rgba[i + 1] + 0.114 * rgba[i + 2] + 0.5);
  }
  return out;
}

let scratch: OffscreenCanvasRenderingContext2D | null = null;

function context(): OffscreenCanvasRenderingContext2D {
  if (!scratch) {
    const ctx = new OffscreenCanvas(CROP_SIZE_PX, CROP_SIZE_PX).getContext('2d', { willReadFrequently: true });
    if (!ctx) throw new Error('OffscreenCanvas 2d context unavailable');
    scratch = ctx;
  }
  return scratch;
}

/** Pixels beyond the crop's preimage kept in a VideoFrame window (bilinear needs 1). */
const WINDOW_MARGIN_PX = 2;

/**
 * The part of `frame` (coded px, even-aligned for 4:2:0 chroma) that the crop samples, or null
 * when the whole frame must be drawn (a visible rect that is not the whole display, rotation or
 * flip metadata, or a crop entirely outside the frame).
 */
export function cropWindow(
  frame: { readonly displayWidth: number; readonly displayHeight: number; readonly visibleRect: DOMRectReadOnly | null; readonly rotation?: number; readonly flip?: boolean },
  m: AffinePxToCrop,
): { x: number; y: number; width: number; height: number } | null {
  const w = frame.displayWidth;
  const h = frame.displayHeight;
  const v = frame.visibleRect;
  if (!v || v.x !== 0 || v.y !== 0 || v.width !== w || v.height !== h || frame.rotation || frame.flip) return null;
  const det = m[0] * m[4] - m[1] * m[3];
  if (!(Math.abs(det) > 0)) return null;
  let x0 = Infinity;
  let y0 = Infinity;
  let x1 = -Infinity;
  let y1 = -Infinity;
  for (const [u, vv] of [[0, 0], [CROP_SIZE_PX, 0], [0, CROP_SIZE_PX], [CROP_SIZE_PX, CROP_SIZE_PX]]) {
    const du = u - m[2];
    const dv = vv - m[5];
    const x = (m[4] * du - m[1] * dv) / det;
    const y = (-m[3] * du + m[0] * dv) / det;
    x0 = Math.min(x0, x);
    y0 = Math.min(y0, y);
    x1 = Math.max(x1, x);
    y1 = Math.max(y1, y);
  }
  const wx0 = Math.max(0, (Math.floor(x0) - WINDOW_MARGIN_PX) & ~1);
  const wy0 = Math.max(0, (Math.floor(y0) - WINDOW_MARGIN_PX) & ~1);
  const wx1 = Math.min(w & ~1, (Math.ceil(x1) + WINDOW_MARGIN_PX + 1) & ~1);
  const wy1 = Math.min(h & ~1, (Math.ceil(y1) + WINDOW_MARGIN_PX + 1) & ~1);
  if (!(wx1 > wx0 && wy1 > wy0) || !Number.isFinite(wx0 + wy0 + wx1 + wy1)) return null;
  return { x: wx0, y: wy0, width: wx1 - wx0, height: wy1 - wy0 };
}

/**
 * The 100×100 grey crop of `source` under `matrixPxToCrop` (image px → crop px, continuous
 * coordinates — the canvas convention, so the matrix goes to setTransform unchanged). Bilinear.
 * Reuses one module-level canvas: call from one thread at a time (the worker).
 *
 * A VideoFrame (YUV) is drawn through a window of the frame around the face (a sub-frame, no
 * copy): the browser then converts ~a quarter of the frame to RGB instead of all of it (measured
 * in headless Chromium, 640×480 I420: 1.9–2.8 ms → 0.3–0.7 ms). Chromium's conversion of the window
 * is not bit-identical to that of the whole frame: about 1 crop pixel in 10 000 per frame differs
 * by one grey level. `wholeFrame: true` keeps the old path.
 */
export function makeCrop(source: CanvasImageSource, matrixPxToCrop: AffinePxToCrop, wholeFrame = false): GreyCrop {
  const ctx = context();
  const m = matrixPxToCrop;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.clearRect(0, 0, CROP_SIZE_PX, CROP_SIZE_PX);
  ctx.imageSmoothingEnabled = true;
  ctx.imageSmoothingQuality = 'low'; // bilinear, like cv2.INTER_LINEAR
  // Canvas order is (a, b, c, d, e, f) with x' = a x + c y + e, y' = b x + d y + f.
  ctx.setTransform(m[0], m[3], m[1], m[4], m[2], m[5]);
  const win = !wholeFrame && typeof VideoFrame !== 'undefined' && source instanceof VideoFrame ? cropWindow(source, m) : null;
  let sub: VideoFrame | null = null;
  try {
    if (win) sub = new VideoFrame(source as VideoFrame, { visibleRect: win });
  } catch {
    sub = null; // a format whose alignment the window misses: draw the whole frame
  }
  if (sub) {
    try {
      ctx.drawImage(sub, win!.x, win!.y);
    } finally {
      sub.close();
    }
  } else {
    ctx.drawImage(source, 0, 0);
  }
  const { data } = ctx.getImageData(0, 0, CROP_SIZE_PX, CROP_SIZE_PX);
  // A fresh array per frame: the crop may be kept by the caller.
  return rgbaToGrey(data);
}
