/**
 * The normalised grey face crop, made with a canvas (the one module here that needs canvas APIs;
 * OffscreenCanvas exists in workers). Pixel parity with OpenCV's crop is not expected (different
 * resampling, and outside the image the canvas is transparent black, read as grey 0, where OpenCV
 * replicates the border); parity is checked on the matrix and on everything computed from a crop.
 */
import type { GreyCrop } from './appearance';
import { CROP_SIZE_PX, type AffinePxToCrop } from './normalize';

/** grey = round(0.299 R + 0.587 G + 0.114 B), the formula recognition/features/crop.py uses. */
export function rgbaToGrey(rgba: ArrayLike<number>, out: Uint8Array = new Uint8Array(rgba.length / 4)): Uint8Array {
  for (let i = 0, j = 0; j < out.length; i += 4, j++) {
    out[j] = Math.floor(0.299 * rgba[i] + 0.587 * rgba[i + 1] + 0.114 * rgba[i + 2] + 0.5);
  }
  return out;
}

let scratch: OffscreenCanvasRenderingContext2D | null = null;

/**
 * The 100×100 grey crop of `source` under `matrixPxToCrop` (image px → crop px, continuous
 * coordinates — the canvas convention, so the matrix goes to setTransform unchanged). Bilinear.
 * Reuses one module-level canvas: call from one thread at a time (the worker).
 */
export function makeCrop(source: CanvasImageSource, matrixPxToCrop: AffinePxToCrop): GreyCrop {
  if (!scratch) {
    const ctx = new OffscreenCanvas(CROP_SIZE_PX, CROP_SIZE_PX).getContext('2d', { willReadFrequently: true });
    if (!ctx) throw new Error('OffscreenCanvas 2d context unavailable');
    scratch = ctx;
  }
  const ctx = scratch;
  const m = matrixPxToCrop;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.clearRect(0, 0, CROP_SIZE_PX, CROP_SIZE_PX);
  ctx.imageSmoothingEnabled = true;
  ctx.imageSmoothingQuality = 'low'; // bilinear, like cv2.INTER_LINEAR
  // Canvas order is (a, b, c, d, e, f) with x' = a x + c y + e, y' = b x + d y + f.
  ctx.setTransform(m[0], m[3], m[1], m[4], m[2], m[5]);
  ctx.drawImage(source, 0, 0);
  const { data } = ctx.getImageData(0, 0, CROP_SIZE_PX, CROP_SIZE_PX);
  return rgbaToGrey(data);
}
