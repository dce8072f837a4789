/**
 * Head pose from face landmarks (seed 002 §4.2): a perspective-n-point solve, image ≈ K (R X + t).
 * EPnP (4 control points, 3 on a plane; the null space of MᵀM; betas for 1..4 kernel vectors; the
 * candidate with the lowest pixel error) followed by Levenberg–Marquardt on the pixel reprojection
 * error (rotation updated multiplicatively through a Rodrigues vector) and a Gauss–Newton polish.
 * Pure: no DOM, no dependencies.
 *
 * Port of recognition/pose/pnp.py (the reference; it explains each choice), pinned by
 * tests/vectors/pnp.v1.json. Conventions as there: OpenCV's camera frame (x right, y down, z
 * forward), no distortion, camera = row-major [fx, s, cx, 0, fy, cy, 0, 0, 1].
 *
 * Per frame in a worker: a PnpSolver keeps its scratch buffers between solves (they grow with the
 * point count), so a solve allocates only its result unless one is passed in.
 */

/** A planar point set's minimum (EPnP's). */
export const MIN_POINTS = 4;
/** A non-planar set's: with 4 or 5 points EPnP's null space has an arbitrary basis (see the reference). */
export const MIN_POINTS_NON_PLANAR = 6;
const PLANAR_RATIO = 1e-3;
const COLLINEAR_RATIO = 1e-6;
const MAX_ITERATIONS = 50;
const BETA_ITERATIONS = 10;
const JACOBI_SWEEPS = 60;

export interface PnpResult {
  /** Rodrigues vector (axis × angle, radians) of `rotation`. */
  rvec: Float64Array;
  /** Translation, in the object points' unit. */
  tvec: Float64Array;
  /** Object frame → camera frame, row-major 3×3. */
  rotation: Float64Array;
  /** RMS over points of the pixel error. */
  reprojectionRmsPx: number;
  /** Refinement steps (LM iterations, then Gauss–Newton polish); 0 for EPnP alone. */
  iterations: number;
  /** Solved with the planar (3 control point) EPnP. */
  planar: boolean;
}

export function newPnpResult(): PnpResult {
  return { rvec: new Float64Array(3), tvec: new Float64Array(3), rotation: new Float64Array(9), reprojectionRmsPx: 0, iterations: 0, planar: false };
}

// --- rotations ------------------------------------------------------------------------------------

/** exp of a Rodrigues vector into a row-major 3×3 (as cv2.Rodrigues). */
export function rodriguesToRotation(rvec: ArrayLike<number>, out: Float64Array = new Float64Array(9)): Float64Array {
  const x = rvec[0], y = rvec[1], z = rvec[2];
  const theta2 = x * x + y * y + z * z;
  const theta = Math.sqrt(theta2);
  let a: number, b: number;
  if (theta < 1e-4) {
    a = 1 - theta2 / 6;
    b = 0.5 - theta2 / 24;
  } else {
    a = Math.sin(theta) / theta;
    b = (1 - Math.cos(theta)) / theta2;
  }
  // I + a [r]x + b [r]x², with [r]x² = r rᵀ − |r|² I.
  out[0] = 1 + b * (x * x - theta2);
  out[1] = -a * z + b * x * y;
  out[2] = a * y + b * x * z;
  out[3] = a * z + b * x * y;
  out[4] = 1 + b * (y * y - theta2);
  out[5] = -a * x + b * y * z;
  out[6] = -a * y + b * x * z;
  out[7] = a * x + b * y * z;
  out[8] = 1 + b * (z * z - theta2);
  return out;
}

/** log of a row-major rotation; stable up to π (a head pose in OpenCV's frame is near π). */
export function rotationToRodrigues(m: ArrayLike<number>, out: Float64Array = new Float64Array(3)): Float64Array {
  const wx = m[7] - m[5], wy = m[2] - m[6], wz = m[3] - m[1];
  const cos = Math.min(1, Math.max(-1, (m[0] + m[4] + m[8] - 1) / 2));
  const sin = 0.5 * Math.sqrt(wx * wx + wy * wy + wz * wz);
  const theta = Math.atan2(sin, cos);
  if (cos > 0) {
    const f = sin < 1e-8 ? 0.5 * (1 + (theta * theta) / 6) : (0.5 * theta) / sin;
    out[0] = wx * f;
    out[1] = wy * f;
    out[2] = wz * f;
    return out;
  }
  // Above π/2: the symmetric part (1 − cos) n nᵀ, from its largest diagonal entry's column.
  let i = 0;
  let best = -Infinity;
  for (let k = 0; k < 3; k++) {
    const d = m[k * 4] - cos;
    if (d > best) {
      best = d;
      i = k;
    }
  }
  const root = Math.sqrt(best);
  let nx = (0.5 * (m[i] + m[i * 3]) - (i === 0 ? cos : 0)) / root;
  let ny = (0.5 * (m[3 + i] + m[i * 3 + 1]) - (i === 1 ? cos : 0)) / root;
  let nz = (0.5 * (m[6 + i] + m[i * 3 + 2]) - (i === 2 ? cos : 0)) / root;
  let norm = Math.sqrt(nx * nx + ny * ny + nz * nz);
  if (nx * wx + ny * wy + nz * wz < 0) norm = -norm;
  nx /= norm;
  ny /= norm;
  nz /= norm;
  out[0] = theta * nx;
  out[1] = theta * ny;
  out[2] = theta * nz;
  return out;
}

/** The rotation (canonical face frame → OpenCV camera) of a head at these angles; see headAnglesDeg. */
export function rotationFromHeadAngles(yawDeg: number, pitchDeg: number, rollDeg: number, out: Float64Array = new Float64Array(9)): Float64Array {
  const rad = Math.PI / 180;
  const cy = Math.cos(yawDeg * rad), sy = Math.sin(yawDeg * rad);
  const cp = Math.cos(pitchDeg * rad), sp = Math.sin(pitchDeg * rad);
  const cr = Math.cos(rollDeg * rad), sr = Math.sin(rollDeg * rad);
  // H = Ry Rx Rz, then rows 2 and 3 negated (FLIP_YZ).
  out[0] = cy * cr + sy * sp * sr;
  out[1] = -cy * sr + sy * sp * cr;
  out[2] = sy * cp;
  out[3] = -(cp * sr);
  out[4] = -(cp * cr);
  out[5] = sp;
  out[6] = -(-sy * cr + cy * sp * sr);
  out[7] = -(sy * sr + cy * sp * cr);
  out[8] = -(cy * cp);
  return out;
}

/**
 * [yaw, pitch, roll] in degrees of a rotation from MediaPipe's canonical face frame (x to the face's
 * own left, y up, z out of the face) to OpenCV's camera frame; all 0 faces the camera upright.
 * yaw > 0: nose towards image +x; pitch > 0: nose down; roll > 0: counter-clockwise in the image.
 * (H = diag(1, −1, −1) · rotation = Ry(yaw) Rx(pitch) Rz(roll), as recognition/pose/pnp.py.)
 */
export function headAnglesDeg(rotation: ArrayLike<number>): [number, number, number] {
  const deg = 180 / Math.PI;
  // Rows of H: row 0 as is, rows 1 and 2 negated.
  const yaw = Math.atan2(rotation[2], -rotation[8]);
  const pitch = Math.asin(Math.min(1, Math.max(-1, rotation[5])));
  const roll = Math.atan2(-rotation[3], -rotation[4]);
  return [yaw * deg, pitch * deg, roll * deg];
}

// --- small dense linear algebra ---------------------------------------------------------------------

/**
 * Cyclic Jacobi on a symmetric n×n (row-major, destroyed): eigenvalues into `values`, eigenvectors as
 * the columns of `vectors` (unsorted: see sortedOrder).
 */
function jacobiEigen(a: Float64Array, n: number, values: Float64Array, vectors: Float64Array): void {
  vectors.fill(0, 0, n * n);
  for (let i = 0; i < n; i++) vectors[i * n + i] = 1;
  let total = 0;
  for (let i = 0; i < n * n; i++) total += a[i] * a[i];
  for (let sweep = 0; sweep < JACOBI_SWEEPS; sweep++) {
    let off = 0;
    for (let p = 0; p < n; p++) for (let q = p + 1; q < n; q++) off += a[p * n + q] * a[p * n + q];
    if (off <= 1e-34 * total) break; // off-diagonal at rounding level of the matrix
    for (let p = 0; p < n; p++) {
      for (let q = p + 1; q < n; q++) {
        const apq = a[p * n + q];
        if (apq === 0) continue;
        const theta = (a[q * n + q] - a[p * n + p]) / (2 * apq);
        const t = (theta >= 0 ? 1 : -1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const c = 1 / Math.sqrt(t * t + 1);
        const s = t * c;
        for (let k = 0; k < n; k++) {
          const akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (let k = 0; k < n; k++) {
          const apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
        a[p * n + q] = 0;
        a[q * n + p] = 0;
        for (let k = 0; k < n; k++) {
          const vkp = vectors[k * n + p], vkq = vectors[k * n + q];
          vectors[k * n + p] = c * vkp - s * vkq;
          vectors[k * n + q] = s * vkp + c * vkq;
        }
      }
    }
  }
  for (let i = 0; i < n; i++) values[i] = a[i * n + i];
}

/** Indices of `values[0..n)` in ascending order (insertion sort: n ≤ 12). */
function sortedOrder(values: Float64Array, n: number, order: Int32Array): void {
  for (let i = 0; i < n; i++) {
    let j = i;
    while (j > 0 && values[order[j - 1]] > values[i]) {
      order[j] = order[j - 1];
      j--;
    }
    order[j] = i;
  }
}

/** Solves the m×m system a x = b in place (Gaussian elimination, partial pivoting); false if singular. */
function solveLinear(a: Float64Array, b: Float64Array, m: number, x: Float64Array): boolean {
  for (let col = 0; col < m; col++) {
    let pivot = col;
    for (let r = col + 1; r < m; r++) if (Math.abs(a[r * m + col]) > Math.abs(a[pivot * m + col])) pivot = r;
    if (a[pivot * m + col] === 0 || !Number.isFinite(a[pivot * m + col])) return false;
    if (pivot !== col) {
      for (let k = 0; k < m; k++) {
        const tmp = a[col * m + k];
        a[col * m + k] = a[pivot * m + k];
        a[pivot * m + k] = tmp;
      }
      const tb = b[col];
      b[col] = b[pivot];
      b[pivot] = tb;
    }
    for (let r = col + 1; r < m; r++) {
      const f = a[r * m + col] / a[col * m + col];
      if (f === 0) continue;
      for (let k = col; k < m; k++) a[r * m + k] -= f * a[col * m + k];
      b[r] -= f * b[col];
    }
  }
  for (let r = m - 1; r >= 0; r--) {
    let s = b[r];
    for (let k = r + 1; k < m; k++) s -= a[r * m + k] * x[k];
    x[r] = s / a[r * m + r];
  }
  return true;
}

// --- the solver -------------------------------------------------------------------------------------

const PAIRS_3D: readonly (readonly [number, number])[] = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];
const PAIRS_PLANAR: readonly (readonly [number, number])[] = [[0, 1], [0, 2], [1, 2]];

/** A reusable solver: scratch buffers live between calls. */
export class PnpSolver {
  private capacity = 0;
  private alphas = new Float64Array(0); // 4 per point
  private normalised = new Float64Array(0); // 2 per point
  private cam = new Float64Array(0); // 3 per point
  private residuals = new Float64Array(0); // 2 per point
  private trialCost = 0;
  private readonly mtm = new Float64Array(144);
  private readonly evals = new Float64Array(12);
  private readonly evecs = new Float64Array(144);
  private readonly order = new Int32Array(12);
  private readonly kernel = new Float64Array(48); // up to 4 vectors of 12
  private readonly controls = new Float64Array(12);
  private readonly rho = new Float64Array(6);
  private readonly diffs = new Float64Array(72); // [kernel][pair][xyz]
  private readonly dots = new Float64Array(96); // [i][j][pair]
  private readonly lin = new Float64Array(36);
  private readonly normal = new Float64Array(36);
  private readonly rhs = new Float64Array(6);
  private readonly sol = new Float64Array(6);
  private readonly beta = new Float64Array(4);
  private readonly controlsCam = new Float64Array(12);
  private readonly m3 = new Float64Array(9);
  private readonly v3 = new Float64Array(9);
  private readonly e3 = new Float64Array(3);
  private readonly spread = new Float64Array(3);
  private readonly axis = new Int32Array(3);
  private readonly axes = new Float64Array(9);
  private readonly m4 = new Float64Array(16);
  private readonly v4 = new Float64Array(16);
  private readonly e4 = new Float64Array(4);
  private readonly rot = new Float64Array(9);
  private readonly tr = new Float64Array(3);
  private readonly bestRot = new Float64Array(9);
  private readonly bestTr = new Float64Array(3);
  private readonly trialRot = new Float64Array(9);
  private readonly trialTr = new Float64Array(3);
  private readonly stepRot = new Float64Array(9);
  private readonly jtj = new Float64Array(36);
  private readonly jtr = new Float64Array(6);
  private readonly step = new Float64Array(6);
  private readonly row = new Float64Array(6);
  private n = 0;
  private k = 4; // control points

  /** EPnP then Levenberg–Marquardt. objectPoints: x, y, z per point; imagePoints: u, v per point (pixels). */
  solve(objectPoints: ArrayLike<number>, imagePoints: ArrayLike<number>, camera: ArrayLike<number>, out: PnpResult = newPnpResult(), maxIterations = MAX_ITERATIONS): PnpResult {
    this.prepare(objectPoints, imagePoints, camera);
    const planar = this.epnp(objectPoints, imagePoints, camera);
    const iterations = this.refine(objectPoints, imagePoints, camera, maxIterations);
    return this.finish(objectPoints, imagePoints, camera, iterations, planar, out);
  }

  /** EPnP alone (no refinement): the start `solve` refines. */
  solveEpnp(objectPoints: ArrayLike<number>, imagePoints: ArrayLike<number>, camera: ArrayLike<number>, out: PnpResult = newPnpResult()): PnpResult {
    this.prepare(objectPoints, imagePoints, camera);
    const planar = this.epnp(objectPoints, imagePoints, camera);
    return this.finish(objectPoints, imagePoints, camera, 0, planar, out);
  }

  private prepare(obj: ArrayLike<number>, img: ArrayLike<number>, k: ArrayLike<number>): void {
    if (obj.length % 3) throw new Error(`objectPoints must hold x, y, z per point (a length that is a multiple of 3), got ${obj.length}`);
    for (let i = 0; i < obj.length; i++) if (!Number.isFinite(obj[i])) throw new Error('objectPoints contain NaN or infinite values');
    if (img.length % 2) throw new Error(`imagePoints must hold u, v per point (a length that is a multiple of 2), got ${img.length}`);
    for (let i = 0; i < img.length; i++) if (!Number.isFinite(img[i])) throw new Error('imagePoints contain NaN or infinite values');
    if (k.length !== 9) throw new Error(`camera must be a row-major 3x3 (9 values), got ${k.length}`);
    for (let i = 0; i < 9; i++) if (!Number.isFinite(k[i])) throw new Error('camera contains NaN or infinite values');
    if (k[3] !== 0 || k[6] !== 0 || k[7] !== 0 || k[8] !== 1) throw new Error('camera must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]');
    if (!(k[0] > 0) || !(k[4] > 0)) throw new Error(`camera focal lengths must be positive, got fx=${k[0]}, fy=${k[4]}`);
    const n = obj.length / 3;
    if (n !== img.length / 2) throw new Error(`${n} object points but ${img.length / 2} image points`);
    if (n < MIN_POINTS) throw new Error(`a pose needs at least ${MIN_POINTS} points, got ${n}`);
    // Image spread: the 2×2 covariance's eigenvalues in closed form.
    let mu = 0, mv = 0;
    for (let i = 0; i < n; i++) {
      mu += img[2 * i] / n;
      mv += img[2 * i + 1] / n;
    }
    let suu = 0, suv = 0, svv = 0;
    for (let i = 0; i < n; i++) {
      const du = img[2 * i] - mu, dv = img[2 * i + 1] - mv;
      suu += du * du;
      suv += du * dv;
      svv += dv * dv;
    }
    const half = (suu + svv) / 2;
    const root = Math.sqrt(((suu - svv) / 2) ** 2 + suv * suv);
    const large = half + root, small = half - root;
    if (large <= 0 || Math.sqrt(Math.max(small, 0)) <= COLLINEAR_RATIO * Math.sqrt(large)) throw new Error('image points are collinear or coincide: the pose is undetermined');
    if (n > this.capacity) {
      this.capacity = n;
      this.alphas = new Float64Array(4 * n);
      this.normalised = new Float64Array(2 * n);
      this.cam = new Float64Array(3 * n);
      this.residuals = new Float64Array(2 * n);
    }
    this.n = n;
  }

  /** Control points (centroid + one per principal axis, one rms spread away) and every point's alphas. */
  private controlFrame(obj: ArrayLike<number>): void {
    const n = this.n;
    let cx = 0, cy = 0, cz = 0;
    for (let i = 0; i < n; i++) {
      cx += obj[3 * i];
      cy += obj[3 * i + 1];
      cz += obj[3 * i + 2];
    }
    cx /= n;
    cy /= n;
    cz /= n;
    const m3 = this.m3;
    m3.fill(0);
    for (let i = 0; i < n; i++) {
      const d0 = obj[3 * i] - cx, d1 = obj[3 * i + 1] - cy, d2 = obj[3 * i + 2] - cz;
      m3[0] += d0 * d0;
      m3[1] += d0 * d1;
      m3[2] += d0 * d2;
      m3[4] += d1 * d1;
      m3[5] += d1 * d2;
      m3[8] += d2 * d2;
    }
    m3[3] = m3[1];
    m3[6] = m3[2];
    m3[7] = m3[5];
    jacobiEigen(m3, 3, this.e3, this.v3);
    const order = this.order;
    sortedOrder(this.e3, 3, order);
    const spread = this.spread, axis = this.axis;
    for (let r = 0; r < 3; r++) {
      axis[r] = order[2 - r]; // largest first
      spread[r] = Math.sqrt(Math.max(this.e3[axis[r]], 0) / n);
    }
    if (spread[0] === 0) throw new Error('object points all coincide');
    if (spread[1] <= COLLINEAR_RATIO * spread[0]) throw new Error('object points are collinear: the rotation about their line is undetermined');
    const axes = spread[2] < PLANAR_RATIO * spread[0] ? 2 : 3;
    if (axes === 3 && n < MIN_POINTS_NON_PLANAR) throw new Error(`a non-planar point set needs at least ${MIN_POINTS_NON_PLANAR} points, got ${n}`);
    this.k = axes + 1;
    const c = this.controls;
    c[0] = cx;
    c[1] = cy;
    c[2] = cz;
    const ax = this.axes; // unit axes, one per row
    for (let r = 0; r < axes; r++) {
      // The largest component positive, as the reference, so both build the same frame.
      let big = 0;
      for (let x = 1; x < 3; x++) if (Math.abs(this.v3[x * 3 + axis[r]]) > Math.abs(this.v3[big * 3 + axis[r]])) big = x;
      const sign = this.v3[big * 3 + axis[r]] < 0 ? -1 : 1;
      for (let x = 0; x < 3; x++) {
        ax[r * 3 + x] = sign * this.v3[x * 3 + axis[r]];
        c[(r + 1) * 3 + x] = c[x] + spread[r] * ax[r * 3 + x];
      }
    }
    const alphas = this.alphas;
    for (let i = 0; i < n; i++) {
      const d0 = obj[3 * i] - cx, d1 = obj[3 * i + 1] - cy, d2 = obj[3 * i + 2] - cz;
      let sum = 0;
      for (let r = 0; r < axes; r++) {
        const w = (d0 * ax[r * 3] + d1 * ax[r * 3 + 1] + d2 * ax[r * 3 + 2]) / spread[r];
        alphas[4 * i + r + 1] = w;
        sum += w;
      }
      alphas[4 * i] = 1 - sum;
    }
  }

  /** EPnP: best candidate pose into this.rot / this.tr; returns whether the planar path was taken. */
  private epnp(obj: ArrayLike<number>, img: ArrayLike<number>, cam: ArrayLike<number>): boolean {
    const n = this.n;
    this.controlFrame(obj);
    const K = this.k, dim = 3 * K;
    const fx = cam[0], skew = cam[1], cx = cam[2], fy = cam[4], cy = cam[5];
    const nm = this.normalised, alphas = this.alphas;
    for (let i = 0; i < n; i++) {
      const yn = (img[2 * i + 1] - cy) / fy;
      nm[2 * i] = (img[2 * i] - cx - skew * yn) / fx;
      nm[2 * i + 1] = yn;
    }
    // MᵀM from the two rows per point: [α_j, 0, −α_j x] and [0, α_j, −α_j y] per control point j.
    const mtm = this.mtm;
    mtm.fill(0);
    for (let i = 0; i < n; i++) {
      const x = nm[2 * i], y = nm[2 * i + 1];
      for (let a = 0; a < K; a++) {
        const aa = alphas[4 * i + a];
        for (let b = a; b < K; b++) {
          const ab = alphas[4 * i + b] * aa;
          const ra = 3 * a, rb = 3 * b;
          mtm[ra * dim + rb] += ab;
          mtm[(ra + 1) * dim + rb + 1] += ab;
          mtm[ra * dim + rb + 2] -= ab * x;
          mtm[(ra + 1) * dim + rb + 2] -= ab * y;
          mtm[(ra + 2) * dim + rb + 2] += ab * (x * x + y * y);
          if (b !== a) {
            mtm[(ra + 2) * dim + rb] -= ab * x;
            mtm[(ra + 2) * dim + rb + 1] -= ab * y;
          }
        }
      }
    }
    // Only blocks b ≥ a were filled (and a diagonal block only on and above its diagonal): mirror.
    for (let r = 0; r < dim; r++) for (let s = r + 1; s < dim; s++) mtm[s * dim + r] = mtm[r * dim + s];
    jacobiEigen(mtm, dim, this.evals, this.evecs);
    sortedOrder(this.evals, dim, this.order);
    const maxKernel = K;
    for (let v = 0; v < maxKernel; v++) for (let r = 0; r < dim; r++) this.kernel[v * dim + r] = this.evecs[r * dim + this.order[v]];
    const pairs = K === 4 ? PAIRS_3D : PAIRS_PLANAR;
    const P = pairs.length;
    const ctrl = this.controls;
    for (let p = 0; p < P; p++) {
      const [a, b] = pairs[p];
      let s = 0;
      for (let x = 0; x < 3; x++) s += (ctrl[3 * a + x] - ctrl[3 * b + x]) ** 2;
      this.rho[p] = s;
      for (let v = 0; v < maxKernel; v++) for (let x = 0; x < 3; x++) this.diffs[(v * P + p) * 3 + x] = this.kernel[v * dim + 3 * a + x] - this.kernel[v * dim + 3 * b + x];
    }
    for (let i = 0; i < maxKernel; i++) {
      for (let j = 0; j < maxKernel; j++) {
        for (let p = 0; p < P; p++) {
          let s = 0;
          for (let x = 0; x < 3; x++) s += this.diffs[(i * P + p) * 3 + x] * this.diffs[(j * P + p) * 3 + x];
          this.dots[(i * 4 + j) * 6 + p] = s;
        }
      }
    }
    let bestError = Infinity;
    let found = false;
    for (let nk = 1; nk <= maxKernel; nk++) {
      if (!this.initialBetas(nk, P)) continue;
      this.polishBetas(nk, P);
      // Camera-frame control points, then points.
      const cc = this.controlsCam;
      cc.fill(0);
      for (let v = 0; v < nk; v++) for (let r = 0; r < dim; r++) cc[r] += this.beta[v] * this.kernel[v * dim + r];
      const pc = this.cam;
      let zSum = 0;
      for (let i = 0; i < n; i++) {
        for (let x = 0; x < 3; x++) {
          let s = 0;
          for (let j = 0; j < K; j++) s += alphas[4 * i + j] * cc[3 * j + x];
          pc[3 * i + x] = s;
        }
        zSum += pc[3 * i + 2];
      }
      if (zSum < 0) for (let i = 0; i < 3 * n; i++) pc[i] = -pc[i];
      this.absoluteOrientation(obj, pc);
      const error = squaredError(obj, img, cam, this.rot, this.tr, n);
      if (!found || error < bestError) {
        found = true;
        bestError = error;
        this.bestRot.set(this.rot);
        this.bestTr.set(this.tr);
      }
    }
    if (!found || !Number.isFinite(bestError)) throw new Error('no pose puts every object point in front of the camera');
    this.rot.set(this.bestRot);
    this.tr.set(this.bestTr);
    return K === 3;
  }

  /** Linearised betas for nk kernel vectors into this.beta; false when the start is degenerate. */
  private initialBetas(nk: number, P: number): boolean {
    const dots = this.dots, rho = this.rho, beta = this.beta;
    const dot = (i: number, j: number, p: number) => dots[(i * 4 + j) * 6 + p];
    if (nk === 1) {
      let num = 0, den = 0;
      for (let p = 0; p < P; p++) {
        num += Math.sqrt(dot(0, 0, p)) * Math.sqrt(rho[p]);
        den += dot(0, 0, p);
      }
      if (!(den > 0)) return false;
      beta[0] = num / den;
      return true;
    }
    if (nk === 2 || (nk === 3 && P === 6)) {
      // Monomials β_i β_j, i ≤ j, in the reference's order.
      let m = 0;
      for (let i = 0; i < nk; i++) {
        for (let j = i; j < nk; j++) {
          for (let p = 0; p < P; p++) this.lin[p * 6 + m] = dot(i, j, p) * (i === j ? 1 : 2);
          m++;
        }
      }
      if (!this.leastSquares(P, m)) return false;
      // sol in monomial order: square (i, i) sits at index i·nk − i(i−1)/2.
      const at = (i: number, j: number) => this.sol[i * nk - (i * (i - 1)) / 2 + (j - i)];
      beta[0] = Math.sqrt(Math.abs(at(0, 0)));
      for (let i = 1; i < nk; i++) {
        const mag = Math.sqrt(Math.abs(at(i, i)));
        beta[i] = at(0, i) < 0 || Object.is(at(0, i), -0) ? -mag : mag;
      }
      return true;
    }
    for (let i = 0; i < nk; i++) for (let p = 0; p < P; p++) this.lin[p * 6 + i] = dot(0, i, p) * (i === 0 ? 1 : 2);
    if (!this.leastSquares(P, nk)) return false;
    if (this.sol[0] === 0) return false;
    const b1 = Math.sqrt(Math.abs(this.sol[0]));
    beta[0] = b1;
    for (let i = 1; i < nk; i++) beta[i] = this.sol[i] / b1;
    return true;
  }

  /** min |lin · sol − rho| for a P×m lin (row stride 6), by the normal equations. */
  private leastSquares(P: number, m: number): boolean {
    const normal = this.normal, rhs = this.rhs;
    for (let a = 0; a < m; a++) {
      let r = 0;
      for (let p = 0; p < P; p++) r += this.lin[p * 6 + a] * this.rho[p];
      rhs[a] = r;
      for (let b = 0; b < m; b++) {
        let s = 0;
        for (let p = 0; p < P; p++) s += this.lin[p * 6 + a] * this.lin[p * 6 + b];
        normal[a * m + b] = s;
      }
    }
    return solveLinear(normal, rhs, m, this.sol);
  }

  /** Gauss–Newton on Σ_pairs (|Σ_i β_i diff_i|² − rho)². */
  private polishBetas(nk: number, P: number): void {
    const beta = this.beta, diffs = this.diffs, normal = this.normal, rhs = this.rhs, step = this.sol;
    const jac = this.lin; // P × nk, row stride 6
    for (let it = 0; it < BETA_ITERATIONS; it++) {
      for (let a = 0; a < nk; a++) rhs[a] = 0;
      for (let p = 0; p < P; p++) {
        let ex = 0, ey = 0, ez = 0;
        for (let i = 0; i < nk; i++) {
          const o = (i * P + p) * 3;
          ex += beta[i] * diffs[o];
          ey += beta[i] * diffs[o + 1];
          ez += beta[i] * diffs[o + 2];
        }
        const residual = ex * ex + ey * ey + ez * ez - this.rho[p];
        for (let i = 0; i < nk; i++) {
          const o = (i * P + p) * 3;
          jac[p * 6 + i] = 2 * (diffs[o] * ex + diffs[o + 1] * ey + diffs[o + 2] * ez);
          rhs[i] -= jac[p * 6 + i] * residual;
        }
      }
      for (let a = 0; a < nk; a++) {
        for (let b = 0; b < nk; b++) {
          let s = 0;
          for (let p = 0; p < P; p++) s += jac[p * 6 + a] * jac[p * 6 + b];
          normal[a * nk + b] = s;
        }
      }
      if (!solveLinear(normal, rhs, nk, step)) break;
      let stepNorm = 0, betaNorm = 0;
      for (let i = 0; i < nk; i++) {
        beta[i] += step[i];
        stepNorm += step[i] * step[i];
        betaNorm += beta[i] * beta[i];
      }
      if (Math.sqrt(stepNorm) <= 1e-12 * Math.sqrt(betaNorm)) break;
    }
  }

  /** Horn's quaternion method: R, t minimising Σ |R src + t − dst|², into this.rot / this.tr. */
  private absoluteOrientation(src: ArrayLike<number>, dst: Float64Array): void {
    const n = this.n;
    let sx = 0, sy = 0, sz = 0, dx = 0, dy = 0, dz = 0;
    for (let i = 0; i < n; i++) {
      sx += src[3 * i] / n;
      sy += src[3 * i + 1] / n;
      sz += src[3 * i + 2] / n;
      dx += dst[3 * i] / n;
      dy += dst[3 * i + 1] / n;
      dz += dst[3 * i + 2] / n;
    }
    let sxx = 0, sxy = 0, sxz = 0, syx = 0, syy = 0, syz = 0, szx = 0, szy = 0, szz = 0;
    for (let i = 0; i < n; i++) {
      const a0 = src[3 * i] - sx, a1 = src[3 * i + 1] - sy, a2 = src[3 * i + 2] - sz;
      const b0 = dst[3 * i] - dx, b1 = dst[3 * i + 1] - dy, b2 = dst[3 * i + 2] - dz;
      sxx += a0 * b0;
      sxy += a0 * b1;
      sxz += a0 * b2;
      syx += a1 * b0;
      syy += a1 * b1;
      syz += a1 * b2;
      szx += a2 * b0;
      szy += a2 * b1;
      szz += a2 * b2;
    }
    const m = this.m4;
    m[0] = sxx + syy + szz; m[1] = syz - szy; m[2] = szx - sxz; m[3] = sxy - syx;
    m[4] = m[1]; m[5] = sxx - syy - szz; m[6] = sxy + syx; m[7] = szx + sxz;
    m[8] = m[2]; m[9] = m[6]; m[10] = syy - sxx - szz; m[11] = syz + szy;
    m[12] = m[3]; m[13] = m[7]; m[14] = m[11]; m[15] = szz - sxx - syy;
    jacobiEigen(m, 4, this.e4, this.v4);
    let top = 0;
    for (let i = 1; i < 4; i++) if (this.e4[i] > this.e4[top]) top = i;
    const w = this.v4[top], x = this.v4[4 + top], y = this.v4[8 + top], z = this.v4[12 + top];
    const r = this.rot;
    r[0] = 1 - 2 * (y * y + z * z); r[1] = 2 * (x * y - w * z); r[2] = 2 * (x * z + w * y);
    r[3] = 2 * (x * y + w * z); r[4] = 1 - 2 * (x * x + z * z); r[5] = 2 * (y * z - w * x);
    r[6] = 2 * (x * z - w * y); r[7] = 2 * (y * z + w * x); r[8] = 1 - 2 * (x * x + y * y);
    this.tr[0] = dx - (r[0] * sx + r[1] * sy + r[2] * sz);
    this.tr[1] = dy - (r[3] * sx + r[4] * sy + r[5] * sz);
    this.tr[2] = dz - (r[6] * sx + r[7] * sy + r[8] * sz);
  }

  /** JᵀJ (full) and Jᵀr of the pixel residuals at this.rot / this.tr, residuals into this.residuals. */
  private normalEquations(obj: ArrayLike<number>, img: ArrayLike<number>, cam: ArrayLike<number>): void {
    const fx = cam[0], skew = cam[1], cx = cam[2], fy = cam[4], cy = cam[5];
    const R = this.rot, t = this.tr, jtj = this.jtj, jtr = this.jtr, row = this.row;
    jtj.fill(0);
    jtr.fill(0);
    for (let i = 0; i < this.n; i++) {
      const X = obj[3 * i], Y = obj[3 * i + 1], Z = obj[3 * i + 2];
      // p = R X (rotated), c = p + t (camera point).
      const p0 = R[0] * X + R[1] * Y + R[2] * Z, p1 = R[3] * X + R[4] * Y + R[5] * Z, p2 = R[6] * X + R[7] * Y + R[8] * Z;
      const c0 = p0 + t[0], c1 = p1 + t[1], c2 = p2 + t[2];
      const iz = 1 / c2;
      const xn = c0 * iz, yn = c1 * iz;
      const ru = fx * xn + skew * yn + cx - img[2 * i];
      const rv = fy * yn + cy - img[2 * i + 1];
      this.residuals[2 * i] = ru;
      this.residuals[2 * i + 1] = rv;
      for (let uv = 0; uv < 2; uv++) {
        // d(pixel)/d(camera point) for u then v; a row of the Jacobian is [p × d, d]
        // (exp(δ) R X + t moves the camera point by δ × p).
        const d0 = uv === 0 ? fx * iz : 0;
        const d1 = uv === 0 ? skew * iz : fy * iz;
        const d2 = uv === 0 ? -(fx * c0 + skew * c1) * iz * iz : -fy * c1 * iz * iz;
        row[0] = p1 * d2 - p2 * d1;
        row[1] = p2 * d0 - p0 * d2;
        row[2] = p0 * d1 - p1 * d0;
        row[3] = d0;
        row[4] = d1;
        row[5] = d2;
        const r = uv === 0 ? ru : rv;
        for (let j = 0; j < 6; j++) {
          jtr[j] += row[j] * r;
          for (let k = j; k < 6; k++) jtj[j * 6 + k] += row[j] * row[k];
        }
      }
    }
    for (let j = 0; j < 6; j++) for (let k = 0; k < j; k++) jtj[j * 6 + k] = jtj[k * 6 + j];
  }

  /** The step applied to this.rot / this.tr, into this.trialRot / this.trialTr. */
  private trial(): void {
    rodriguesToRotation(this.step, this.stepRot);
    mul3(this.stepRot, this.rot, this.trialRot);
    for (let j = 0; j < 3; j++) this.trialTr[j] = this.tr[j] + this.step[3 + j];
  }

  /**
   * Levenberg–Marquardt (Marquardt's diagonal scaling) on the pixel error from this.rot / this.tr,
   * then Gauss–Newton steps once cost comparisons can no longer tell better from worse.
   */
  private refine(obj: ArrayLike<number>, img: ArrayLike<number>, cam: ArrayLike<number>, maxIterations: number): number {
    const R = this.rot, t = this.tr, jtj = this.jtj, jtr = this.jtr, step = this.step;
    const a = this.normal, b = this.rhs;
    let damping = 1e-3;
    let iterations = 0;
    while (iterations < maxIterations) {
      iterations++;
      this.normalEquations(obj, img, cam);
      let change = Infinity;
      while (damping <= 1e12) {
        a.set(jtj);
        for (let j = 0; j < 6; j++) {
          a[j * 6 + j] += damping * jtj[j * 6 + j];
          b[j] = -jtr[j];
        }
        if (solveLinear(a, b, 6, step)) {
          this.trial();
          change = this.costChange(obj, img, cam, this.trialRot, this.trialTr);
          if (change < 0) break;
        }
        damping *= 10;
      }
      if (!(change < 0)) break; // no step lowers the cost measurably
      damping = Math.max(damping / 10, 1e-12);
      R.set(this.trialRot);
      t.set(this.trialTr);
      if (stepSize(step, t) <= 1e-12 || -change <= 1e-15 * this.trialCost) break;
    }
    // Near the minimum the cost's change is below its rounding (and a damped step can be tiny far
    // from it), the undamped Gauss–Newton step is not: such steps while they keep shrinking.
    let previous = 1e-6;
    while (iterations < maxIterations) {
      this.normalEquations(obj, img, cam);
      a.set(jtj);
      for (let j = 0; j < 6; j++) b[j] = -jtr[j];
      if (!solveLinear(a, b, 6, step)) break;
      const size = stepSize(step, t);
      if (!(size < previous)) break;
      this.trial();
      if (!Number.isFinite(this.costChange(obj, img, cam, this.trialRot, this.trialTr))) break;
      iterations++;
      R.set(this.trialRot);
      t.set(this.trialTr);
      if (size <= 1e-12) break;
      previous = size;
    }
    return iterations;
  }

  /**
   * Σ (r' − r)(r' + r) against this.residuals, the trial's cost into this.trialCost; Infinity when a
   * point is not in front of the camera. Per-point differences stay exact where the two costs round
   * to the same number, so the flat valley of a planar pose converges too.
   */
  private costChange(obj: ArrayLike<number>, img: ArrayLike<number>, cam: ArrayLike<number>, R: ArrayLike<number>, t: ArrayLike<number>): number {
    const fx = cam[0], skew = cam[1], cx = cam[2], fy = cam[4], cy = cam[5];
    let change = 0, cost = 0;
    for (let i = 0; i < this.n; i++) {
      const X = obj[3 * i], Y = obj[3 * i + 1], Z = obj[3 * i + 2];
      const c0 = R[0] * X + R[1] * Y + R[2] * Z + t[0];
      const c1 = R[3] * X + R[4] * Y + R[5] * Z + t[1];
      const c2 = R[6] * X + R[7] * Y + R[8] * Z + t[2];
      if (c2 <= 0) return Infinity;
      const xn = c0 / c2, yn = c1 / c2;
      const du = fx * xn + skew * yn + cx - img[2 * i];
      const dv = fy * yn + cy - img[2 * i + 1];
      const ru = this.residuals[2 * i], rv = this.residuals[2 * i + 1];
      change += (du - ru) * (du + ru) + (dv - rv) * (dv + rv);
      cost += du * du + dv * dv;
    }
    this.trialCost = cost;
    return change;
  }

  private finish(obj: ArrayLike<number>, img: ArrayLike<number>, cam: ArrayLike<number>, iterations: number, planar: boolean, out: PnpResult): PnpResult {
    rotationToRodrigues(this.rot, out.rvec);
    rodriguesToRotation(out.rvec, out.rotation); // one rotation for both fields
    out.tvec.set(this.tr);
    out.reprojectionRmsPx = Math.sqrt(squaredError(obj, img, cam, out.rotation, out.tvec, this.n, true) / this.n);
    out.iterations = iterations;
    out.planar = planar;
    return out;
  }
}

/** Radians of rotation, or translation relative to the distance: the larger. */
function stepSize(step: Float64Array, t: Float64Array): number {
  return Math.max(Math.hypot(step[0], step[1], step[2]), Math.hypot(step[3], step[4], step[5]) / (1 + Math.hypot(t[0], t[1], t[2])));
}

function mul3(a: Float64Array, b: Float64Array, out: Float64Array): void {
  for (let r = 0; r < 3; r++) {
    for (let c = 0; c < 3; c++) out[r * 3 + c] = a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c];
  }
}

/** Sum of squared pixel errors; Infinity when a point is not in front of the camera (unless allowBehind). */
function squaredError(obj: ArrayLike<number>, img: ArrayLike<number>, cam: ArrayLike<number>, R: ArrayLike<number>, t: ArrayLike<number>, n: number, allowBehind = false): number {
  const fx = cam[0], skew = cam[1], cx = cam[2], fy = cam[4], cy = cam[5];
  let sum = 0;
  for (let i = 0; i < n; i++) {
    const X = obj[3 * i], Y = obj[3 * i + 1], Z = obj[3 * i + 2];
    const c0 = R[0] * X + R[1] * Y + R[2] * Z + t[0];
    const c1 = R[3] * X + R[4] * Y + R[5] * Z + t[1];
    const c2 = R[6] * X + R[7] * Y + R[8] * Z + t[2];
    if (c2 <= 0 && !allowBehind) return Infinity;
    const xn = c0 / c2, yn = c1 / c2;
    const du = fx * xn + skew * yn + cx - img[2 * i];
    const dv = fy * yn + cy - img[2 * i + 1];
    sum += du * du + dv * dv;
  }
  return sum;
}

let shared: PnpSolver | null = null;

/** solve with a module-wide solver (its scratch reused); a fresh result unless `out` is given. */
export function solvePnp(objectPoints: ArrayLike<number>, imagePoints: ArrayLike<number>, camera: ArrayLike<number>, out?: PnpResult): PnpResult {
  shared ??= new PnpSolver();
  return shared.solve(objectPoints, imagePoints, camera, out);
}

/** EPnP alone with the module-wide solver. */
export function solveEpnp(objectPoints: ArrayLike<number>, imagePoints: ArrayLike<number>, camera: ArrayLike<number>, out?: PnpResult): PnpResult {
  shared ??= new PnpSolver();
  return shared.solveEpnp(objectPoints, imagePoints, camera, out);
}
