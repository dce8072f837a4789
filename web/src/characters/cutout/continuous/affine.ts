/**
 * 2D affine matrices packed six to a slot in one Float64Array, in SVG's order [a b c d e f]
 * (x' = a·x + c·y + e, y' = b·x + d·y + f), the layout motion.ts's transform buffer uses, so a
 * renderer can hand any slot straight to TransformWriter.setFrom. Nothing here allocates.
 */

export function setAffine(out: Float64Array, at: number, a: number, b: number, c: number, d: number, e: number, f: number): void {
  out[at] = a;
  out[at + 1] = b;
  out[at + 2] = c;
  out[at + 3] = d;
  out[at + 4] = e;
  out[at + 5] = f;
}

/** Rotation by `rad` (SVG: + is clockwise on screen) and uniform scale `s`, both about (px, py). */
export function setRotateScaleAbout(out: Float64Array, at: number, rad: number, s: number, px: number, py: number): void {
  const cos = Math.cos(rad) * s;
  const sin = Math.sin(rad) * s;
  setAffine(out, at, cos, sin, -sin, cos, px - (cos * px - sin * py), py - (sin * px + cos * py));
}

/** x' of point (x, y) through the slot at `at`. */
export function affineX(m: Float64Array, at: number, x: number, y: number): number {
  return m[at] * x + m[at + 2] * y + m[at + 4];
}

/** y' of point (x, y) through the slot at `at`. */
export function affineY(m: Float64Array, at: number, x: number, y: number): number {
  return m[at + 1] * x + m[at + 3] * y + m[at + 5];
}

/** Clamp to [0, 1]; NaN lands on 0 (`v > 0` is false for NaN), so one bad control cannot stick a part. */
export function unit(v: number): number {
  return v > 0 ? (v < 1 ? v : 1) : 0;
}
