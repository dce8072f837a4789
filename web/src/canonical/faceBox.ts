/**
 * Where a canonical network's face crop comes from: the tight bounding box of the MediaPipe
 * landmarks (optionally scaled about its centre), rounded to whole pixels and clipped, then
 * zero-padded to a centred square the way face-api's padToSquare does and resized. Port of
 * training/convert/crop.py, expressed as the two rectangles of one drawImage call.
 */

export interface CropPlacement {
  /** Source rectangle in image pixels (whole pixels, inside the image). */
  readonly sx: number;
  readonly sy: number;
  readonly sw: number;
  readonly sh: number;
  /** Destination rectangle in the size × size crop (the rest stays black). */
  readonly dx: number;
  readonly dy: number;
  readonly dw: number;
  readonly dh: number;
}

/**
 * @param landmarks 478 × (x, y, z) in normalised image coordinates.
 * @returns the placement, or null when the box is empty (no usable face).
 */
export function cropPlacement(landmarks: ArrayLike<number>, widthPx: number, heightPx: number, size: number, scale = 1): CropPlacement | null {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i + 2 < landmarks.length; i += 3) {
    const x = landmarks[i] * widthPx;
    const y = landmarks[i + 1] * heightPx;
    if (!Number.isFinite(x) || !Number.isFinite(y)) return null;
    if (x < x0) x0 = x;
    if (x > x1) x1 = x;
    if (y < y0) y0 = y;
    if (y > y1) y1 = y;
  }
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const hw = ((x1 - x0) / 2) * scale, hh = ((y1 - y0) / 2) * scale;
  // Python's round() is half-to-even; boxes landing exactly on .5 are rare enough to ignore.
  const bx0 = Math.max(0, Math.round(cx - hw)), by0 = Math.max(0, Math.round(cy - hh));
  const bx1 = Math.min(widthPx, Math.round(cx + hw)), by1 = Math.min(heightPx, Math.round(cy + hh));
  if (!(bx1 > bx0 && by1 > by0)) return null;
  const fw = bx1 - bx0, fh = by1 - by0;
  const side = Math.max(fw, fh);
  // padToSquare: Math.round(diff / 2) after the face, the rest before it.
  const beforeX = side - fw - Math.round((side - fw) * 0.5);
  const beforeY = side - fh - Math.round((side - fh) * 0.5);
  const k = size / side;
  return { sx: bx0, sy: by0, sw: fw, sh: fh, dx: beforeX * k, dy: beforeY * k, dw: fw * k, dh: fh * k };
}

/** RGBA bytes of a size × size crop → NHWC float32 RGB 0..255 (the model normalises inside). */
export function rgbaToNhwc(rgba: ArrayLike<number>, out: Float32Array): Float32Array {
  const n = out.length / 3;
  for (let i = 0; i < n; i++) {
    out[i * 3] = rgba[i * 4];
    out[i * 3 + 1] = rgba[i * 4 + 1];
    out[i * 3 + 2] = rgba[i * 4 + 2];
  }
  return out;
}
