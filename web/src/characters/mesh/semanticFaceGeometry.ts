/**
 * Canonical-frame face meshes (cm; x performer's left, y up, z out of the face) → the mesh stage's
 * world space, plus the measurements the semantic face reports. The fit (centre, scale) comes from
 * the model's reference mesh once, not from each decoded face, so a bigger identity or an opening
 * jaw shows as a bigger or longer face instead of being scaled away. Writes into caller-owned arrays.
 */
import { FACE_FIT } from './landmarkSpace';

/** Centre and scale taking the reference mesh to the stage's typical face height. */
export interface DisplayFit {
  readonly cx: number;
  readonly cy: number;
  readonly cz: number;
  readonly scale: number;
}

const FOREHEAD = 10;
const CHIN = 152;
const UPPER_LIP_INNER = 13;
const LOWER_LIP_INNER = 14;

function dist(p: ArrayLike<number>, a: number, b: number): number {
  return Math.hypot(p[3 * a] - p[3 * b], p[3 * a + 1] - p[3 * b + 1], p[3 * a + 2] - p[3 * b + 2]);
}

/** The fit for a reference mesh (nVertices × 3 cm). */
export function displayFit(reference: ArrayLike<number>): DisplayFit {
  const n = reference.length / 3;
  let cx = 0;
  let cy = 0;
  let cz = 0;
  for (let i = 0; i < n; i++) {
    cx += reference[3 * i];
    cy += reference[3 * i + 1];
    cz += reference[3 * i + 2];
  }
  const h = dist(reference, FOREHEAD, CHIN);
  return { cx: cx / n, cy: cy / n, cz: cz / n, scale: FACE_FIT.faceHeight / (h > 1e-6 ? h : 1) };
}

/**
 * Vertices (cm) → world positions in `out`. `mirrored`: x negated, so the performer's left shows on
 * screen-left as in a mirror (draw with mirroredTriangles then, to keep front faces front).
 */
export function canonicalToWorld(v: ArrayLike<number>, fit: DisplayFit, mirrored: boolean, out: Float32Array): Float32Array {
  const sx = mirrored ? -fit.scale : fit.scale;
  for (let i = 0; i < v.length; i += 3) {
    out[i] = (v[i] - fit.cx) * sx;
    out[i + 1] = (v[i + 1] - fit.cy) * fit.scale;
    out[i + 2] = (v[i + 2] - fit.cz) * fit.scale;
  }
  return out;
}

export interface FaceMetrics {
  /** Inner-lip gap (13–14) over the forehead–chin height (10–152): ≈0.03 closed, ≈0.3 wide open. */
  jawOpen: number;
  /** Inner-lip gap (13–14), mm. */
  lipGapMm: number;
  /** Bounding box of the vertices, cm. */
  widthCm: number;
  heightCm: number;
}

/** Measure one decoded face (cm) into `out`. */
export function faceMetrics(v: ArrayLike<number>, out: FaceMetrics = { jawOpen: 0, lipGapMm: 0, widthCm: 0, heightCm: 0 }): FaceMetrics {
  let x0 = Infinity;
  let x1 = -Infinity;
  let y0 = Infinity;
  let y1 = -Infinity;
  for (let i = 0; i < v.length; i += 3) {
    if (v[i] < x0) x0 = v[i];
    if (v[i] > x1) x1 = v[i];
    if (v[i + 1] < y0) y0 = v[i + 1];
    if (v[i + 1] > y1) y1 = v[i + 1];
  }
  const h = dist(v, FOREHEAD, CHIN);
  const gap = dist(v, UPPER_LIP_INNER, LOWER_LIP_INNER);
  out.jawOpen = h > 1e-6 ? gap / h : 0;
  out.lipGapMm = 10 * gap;
  out.widthCm = x1 - x0;
  out.heightCm = y1 - y0;
  return out;
}

/**
 * A short hash of the vertices at 0.01 mm (FNV-1a over the rounded integers): equal for equal
 * meshes, different as soon as any vertex moves visibly. For tests and the debug state.
 */
export function vertexHash(v: ArrayLike<number>): string {
  let h = 0x811c9dc5;
  for (let i = 0; i < v.length; i++) {
    const q = Math.round(v[i] * 1000) | 0;
    h ^= q & 0xff;
    h = Math.imul(h, 0x01000193);
    h ^= (q >>> 8) & 0xff;
    h = Math.imul(h, 0x01000193);
    h ^= (q >>> 16) & 0xffff;
    h = Math.imul(h, 0x01000193);
  }
  return (h >>> 0).toString(16).padStart(8, '0');
}
