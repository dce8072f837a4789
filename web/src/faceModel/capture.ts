/**
 * Recorded face data: one FaceLandmarker frame → the 468 mesh vertices in the canonical face frame
 * (cm; x towards the performer's left, y up, z towards the camera) with rigid head motion removed.
 * Port of training/vae/capture.py `canonical_space_vertices` (the reference; both agree on
 * tests/vectors/face_capture.v1.json): a similarity Procrustes fit (Umeyama) of the image points
 * onto MediaPipe's canonical mesh over the 25 vertices expressions barely move, applied to all
 * 468. The facial transformation matrix only checks the fit (`matrixAngleDeg`): it is the pose of
 * a perspective reconstruction and disagrees with image-space points by the viewing angle.
 * No DOM; runs in a worker, in Node and in tests.
 */
import { LANDMARK_COUNT } from './normalize';

/** Vertices expressions barely move: forehead, nose bridge, temples (training/vae/blendweights.py). */
export const STABLE_VERTICES: readonly number[] = [10, 338, 297, 332, 109, 67, 103, 151, 9, 8, 168, 6, 197, 195, 5, 234, 454, 127, 356, 162, 389, 21, 251, 54, 284];
/** A frame whose stable vertices stay further than this (RMS) from the canonical mesh is not usable. */
export const MAX_STABLE_RMS_CM = 1.0;
/** More rotation than this between the fit and the matrix is a wrong fit. */
export const MAX_MATRIX_ANGLE_DEG = 45.0;

/** A frame cannot be converted; the message says what is missing or wrong. */
export class CaptureError extends Error {
  override name = 'CaptureError';
}

export interface CaptureFrame {
  /** ≥ 468 landmarks (x, y, z interleaved), normalised image coordinates of an unmirrored image. */
  readonly landmarks: ArrayLike<number>;
  /** 4 × 4 column-major facial transformation matrix (MediaPipe's Matrix.data). */
  readonly transformMatrix: ArrayLike<number>;
  readonly widthPx: number;
  readonly heightPx: number;
}

export interface CaptureResult {
  /** 468 × 3 cm, canonical frame. */
  readonly vertices: Float32Array;
  /** cm per image pixel. */
  readonly scale: number;
  /** Row-major 3 × 3 rotation image → canonical. */
  readonly rotation: Float64Array;
  readonly translation: Float64Array;
  readonly stableRmsCm: number;
  readonly matrixAngleDeg: number;
  /** Both checks within their limits: keep the frame. */
  readonly usable: boolean;
}

/** Eigen-decomposition of a symmetric 3 × 3 (row-major) by Jacobi rotations: values, vectors as columns. */
function symmetricEigen3(a: Float64Array): { values: Float64Array; vectors: Float64Array } {
  const m = Float64Array.from(a);
  const v = Float64Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1]);
  for (let sweep = 0; sweep < 50; sweep++) {
    const off = m[1] * m[1] + m[2] * m[2] + m[5] * m[5];
    if (off < 1e-30 * (m[0] * m[0] + m[4] * m[4] + m[8] * m[8] + 1e-300)) break;
    for (const [p, q] of [[0, 1], [0, 2], [1, 2]] as const) {
      const apq = m[3 * p + q];
      if (Math.abs(apq) < 1e-300) continue;
      const theta = (m[3 * q + q] - m[3 * p + p]) / (2 * apq);
      const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
      const c = 1 / Math.sqrt(t * t + 1);
      const s = t * c;
      for (let k = 0; k < 3; k++) {
        // m ← Jᵀ m J, columns then rows.
        const mkp = m[3 * k + p];
        const mkq = m[3 * k + q];
        m[3 * k + p] = c * mkp - s * mkq;
        m[3 * k + q] = s * mkp + c * mkq;
      }
      for (let k = 0; k < 3; k++) {
        const mpk = m[3 * p + k];
        const mqk = m[3 * q + k];
        m[3 * p + k] = c * mpk - s * mqk;
        m[3 * q + k] = s * mpk + c * mqk;
      }
      for (let k = 0; k < 3; k++) {
        const vkp = v[3 * k + p];
        const vkq = v[3 * k + q];
        v[3 * k + p] = c * vkp - s * vkq;
        v[3 * k + q] = s * vkp + c * vkq;
      }
    }
  }
  return { values: Float64Array.of(m[0], m[4], m[8]), vectors: v };
}

const det3 = (m: Float64Array) =>
  m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);

/**
 * s, R (row-major), t minimising Σ |s·R·p + t − c|² for matching point sets (n × 3, flat),
 * without reflection (Umeyama 1991, as training/vae/capture.py `similarity_fit`).
 */
export function similarityFit(points: ArrayLike<number>, target: ArrayLike<number>): { s: number; r: Float64Array; t: Float64Array } {
  const n = points.length / 3;
  const mp = [0, 0, 0];
  const mc = [0, 0, 0];
  for (let i = 0; i < n; i++) for (let k = 0; k < 3; k++) {
    mp[k] += points[3 * i + k] / n;
    mc[k] += target[3 * i + k] / n;
  }
  // H = Σ (p − p̄)(c − c̄)ᵀ and the points' variance.
  const h = new Float64Array(9);
  let variance = 0;
  for (let i = 0; i < n; i++) {
    for (let a = 0; a < 3; a++) {
      const pa = points[3 * i + a] - mp[a];
      variance += pa * pa;
      for (let b = 0; b < 3; b++) h[3 * a + b] += pa * (target[3 * i + b] - mc[b]);
    }
  }
  if (variance <= 1e-12) throw new CaptureError('the stable landmarks coincide: no face to fit');
  // H = U Σ Vᵀ from HᵀH = V Σ² Vᵀ, Uᵢ = H Vᵢ / σᵢ; sorted by σ, largest first.
  const hth = new Float64Array(9);
  for (let a = 0; a < 3; a++) for (let b = 0; b < 3; b++) for (let k = 0; k < 3; k++) hth[3 * a + b] += h[3 * k + a] * h[3 * k + b];
  const { values, vectors } = symmetricEigen3(hth);
  const order = [0, 1, 2].sort((i, j) => values[j] - values[i]);
  const sv = order.map((i) => Math.sqrt(Math.max(0, values[i])));
  const vm = new Float64Array(9);
  const um = new Float64Array(9);
  order.forEach((src, col) => {
    for (let r = 0; r < 3; r++) vm[3 * r + col] = vectors[3 * r + src];
  });
  for (let col = 0; col < 3; col++) {
    const sigma = sv[col];
    if (col === 2 && sigma <= 1e-9 * sv[0]) {
      // Flat point set: the third direction is any unit vector orthogonal to the first two.
      um[2] = um[3] * um[7] - um[6] * um[4];
      um[5] = um[6] * um[1] - um[0] * um[7];
      um[8] = um[0] * um[4] - um[3] * um[1];
      continue;
    }
    for (let r = 0; r < 3; r++) {
      let x = 0;
      for (let k = 0; k < 3; k++) x += h[3 * r + k] * vm[3 * k + col];
      um[3 * r + col] = x / sigma;
    }
  }
  // R = V D Uᵀ with d = sign det(V Uᵀ) (no reflection).
  const d = det3(vm) * det3(um) >= 0 ? 1 : -1;
  const dm = [1, 1, d];
  const r = new Float64Array(9);
  for (let a = 0; a < 3; a++) for (let b = 0; b < 3; b++) {
    let x = 0;
    for (let k = 0; k < 3; k++) x += vm[3 * a + k] * dm[k] * um[3 * b + k];
    r[3 * a + b] = x;
  }
  const s = (sv[0] * dm[0] + sv[1] * dm[1] + sv[2] * dm[2]) / variance;
  const t = new Float64Array(3);
  for (let a = 0; a < 3; a++) t[a] = mc[a] - s * (r[3 * a] * mp[0] + r[3 * a + 1] * mp[1] + r[3 * a + 2] * mp[2]);
  return { s, r, t };
}

/**
 * One frame → canonical-frame vertices (see the module docstring). `canonical`: MediaPipe's
 * canonical mesh, 468 × 3 cm (CanonicalFaceMesh.positionsCm). Throws CaptureError for bad input.
 */
export function canonicalSpaceVertices(frame: CaptureFrame, canonical: ArrayLike<number>): CaptureResult {
  const { landmarks: lm, transformMatrix: m, widthPx: w, heightPx: h } = frame;
  if (!lm || lm.length < 3 * LANDMARK_COUNT) throw new CaptureError(`a frame needs at least ${LANDMARK_COUNT} landmarks of [x, y, z], got ${lm ? Math.floor(lm.length / 3) : 0}`);
  if (!(w > 0 && h > 0)) throw new CaptureError(`the frame size ${w} x ${h} px is not usable`);
  if (canonical.length < 3 * LANDMARK_COUNT) throw new CaptureError('the canonical mesh needs 468 vertices');
  if (!m || m.length !== 16) throw new CaptureError('the facial transformation matrix must be 4 x 4 finite numbers');
  for (let i = 0; i < 16; i++) if (!Number.isFinite(m[i])) throw new CaptureError('the facial transformation matrix must be 4 x 4 finite numbers');
  // Step 1: image points in pixels, canonical axes.
  const p = new Float64Array(3 * LANDMARK_COUNT);
  for (let i = 0; i < LANDMARK_COUNT; i++) {
    const x = lm[3 * i];
    const y = lm[3 * i + 1];
    const z = lm[3 * i + 2];
    if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) throw new CaptureError('landmarks must be finite numbers');
    p[3 * i] = x * w;
    p[3 * i + 1] = -y * h;
    p[3 * i + 2] = -z * w;
  }
  // The matrix's rotation: row-major element (r, c) is data[c * 4 + r]; columns scaled to unit length.
  const rm = new Float64Array(9);
  for (let c = 0; c < 3; c++) {
    const norm = Math.hypot(m[4 * c], m[4 * c + 1], m[4 * c + 2]);
    if (norm < 1e-9) throw new CaptureError('the facial transformation matrix has no usable rotation');
    for (let r = 0; r < 3; r++) rm[3 * r + c] = m[4 * c + r] / norm;
  }
  // Step 2: fit on the stable vertices.
  const ps = new Float64Array(3 * STABLE_VERTICES.length);
  const cs = new Float64Array(3 * STABLE_VERTICES.length);
  STABLE_VERTICES.forEach((v, k) => {
    for (let a = 0; a < 3; a++) {
      ps[3 * k + a] = p[3 * v + a];
      cs[3 * k + a] = canonical[3 * v + a];
    }
  });
  const { s, r, t } = similarityFit(ps, cs);
  // Step 3: every vertex.
  const out = new Float32Array(3 * LANDMARK_COUNT);
  const v64 = new Float64Array(3 * LANDMARK_COUNT);
  for (let i = 0; i < LANDMARK_COUNT; i++) {
    for (let a = 0; a < 3; a++) {
      v64[3 * i + a] = s * (r[3 * a] * p[3 * i] + r[3 * a + 1] * p[3 * i + 1] + r[3 * a + 2] * p[3 * i + 2]) + t[a];
      out[3 * i + a] = v64[3 * i + a];
    }
  }
  let sq = 0;
  for (const v of STABLE_VERTICES) for (let a = 0; a < 3; a++) sq += (v64[3 * v + a] - canonical[3 * v + a]) ** 2;
  const stableRmsCm = Math.sqrt(sq / STABLE_VERTICES.length);
  // R maps the image to the canonical frame, the matrix the canonical frame to the camera: R·Rm ≈ I.
  let trace = 0;
  for (let a = 0; a < 3; a++) for (let k = 0; k < 3; k++) trace += r[3 * a + k] * rm[3 * k + a];
  const matrixAngleDeg = (Math.acos(Math.min(1, Math.max(-1, (trace - 1) / 2))) * 180) / Math.PI;
  return {
    vertices: out, scale: s, rotation: r, translation: t, stableRmsCm, matrixAngleDeg,
    usable: stableRmsCm <= MAX_STABLE_RMS_CM && matrixAngleDeg <= MAX_MATRIX_ANGLE_DEG,
  };
}

/** The mean of several frames' vertices (a neutral hold → one neutral mesh). */
export function meanVertices(frames: readonly Float32Array[]): Float32Array {
  if (frames.length === 0) throw new CaptureError('no usable frames to average: hold still facing the camera and try again');
  const out = new Float32Array(frames[0].length);
  for (const f of frames) {
    if (f.length !== out.length) throw new CaptureError('frames of different sizes cannot be averaged');
    for (let i = 0; i < out.length; i++) out[i] += f[i];
  }
  for (let i = 0; i < out.length; i++) out[i] /= frames.length;
  return out;
}
