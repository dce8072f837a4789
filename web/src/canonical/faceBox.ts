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

// fer's crop (training/convert/crop.py fer_box): a square of side 1.08 × the landmark box's width,
// centred horizontally, its centre 0.405 of the box's height below the box top.
const FER_SIDE_PER_WIDTH = 1.08;
const FER_CENTRE_Y = 0.405;

/**
 * fer's square face box, as the two rectangles of one drawImage call (port of crop.py fer_box +
 * grey_crop). Where the box leaves the image the crop stays black (OpenCV replicates the border
 * there; on a face inside the frame the two agree).
 */
export function ferPlacement(landmarks: ArrayLike<number>, widthPx: number, heightPx: number, size: number): CropPlacement | null {
  const tight = cropPlacement(landmarks, widthPx, heightPx, size);
  if (!tight) return null;
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i + 2 < landmarks.length; i += 3) {
    const x = landmarks[i] * widthPx, y = landmarks[i + 1] * heightPx;
    x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
  }
  const side = FER_SIDE_PER_WIDTH * (x1 - x0);
  const cx = (x0 + x1) / 2, cy = y0 + FER_CENTRE_Y * (y1 - y0);
  const bx0 = Math.round(cx - side / 2), by0 = Math.round(cy - side / 2);
  const bx1 = Math.round(cx + side / 2), by1 = Math.round(cy + side / 2);
  if (!(bx1 > bx0 && by1 > by0)) return null;
  const kx = size / (bx1 - bx0), ky = size / (by1 - by0);
  const sx = Math.max(0, bx0), sy = Math.max(0, by0);
  const sw = Math.min(widthPx, bx1) - sx, sh = Math.min(heightPx, by1) - sy;
  if (!(sw > 0 && sh > 0)) return null;
  return { sx, sy, sw, sh, dx: (sx - bx0) * kx, dy: (sy - by0) * ky, dw: sw * kx, dh: sh * ky };
}
