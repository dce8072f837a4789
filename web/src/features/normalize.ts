/**
 * Face normalisation, seed 000 eq. 1-4 — a faithful port of recognition/features/normalize.py
 * (read its docstring for the spaces and the transform).
 *
 * Spaces: normalised image (MediaPipe: x, y in [0, 1], z scaled like x) → image px
 * (x·width, y·height, z·width; continuous, pixel centres at +0.5) → crop px (same convention in
 * the CROP_SIZE_PX square).
 */
import { LEFT_EYE_CONTOUR, MIN_LANDMARKS, RIGHT_EYE_CONTOUR } from './landmarks';

/** Side of the square face crop, px. */
export const CROP_SIZE_PX = 100;
/** Inter-ocular distance (eye centre to eye centre) in the crop, px (the seed's d̄). */
export const D_BAR_PX = 36;
/** Where the midpoint between the eye centres lands in the crop, px [x, y]. */
export const EYES_MID_CROP_PX = [50, 32] as const;
/** Below this inter-ocular distance in image px the face is degenerate. */
export const MIN_INTEROCULAR_PX = 1;

/** Why no features could be computed; the same strings as Python's FeatureError.reason. */
export type FeatureErrorReason =
  | 'no_face'
  | 'too_few_landmarks'
  | 'non_finite'
  | 'bad_image_size'
  | 'degenerate_eyes'
  | 'bad_blendshapes'
  | 'bad_crop';

/** A failed computation (Python raises FeatureError instead). */
export interface FeatureFailure {
  readonly ok: false;
  readonly reason: FeatureErrorReason;
}

/** One landmark in MediaPipe's normalised image coordinates (the shape of NormalizedLandmark). */
export interface NormalizedPoint {
  readonly x: number;
  readonly y: number;
  readonly z: number;
}

/**
 * Row-major 2×3 affine matrix [m00, m01, m02, m10, m11, m12] taking image px to crop px:
 * crop.x = m00·x + m01·y + m02, crop.y = m10·x + m11·y + m12.
 */
export type AffinePxToCrop = Float64Array;

/** A face mapped into the normalised crop frame (Python: FaceFrame). */
export interface FaceFrame {
  readonly ok: true;
  /** Image px → crop px. */
  readonly matrixPxToCrop: AffinePxToCrop;
  /** Landmarks in crop px, flat [x0, y0, z0, x1, …] (z scaled like x and y). */
  readonly landmarksCropPx: Float64Array;
  /** Eye centres CR / CL in image px [x, y]. */
  readonly eyeRightPx: readonly [number, number];
  readonly eyeLeftPx: readonly [number, number];
  /** In-plane rotation φ, rad (positive = performer's left eye lower in the image). */
  readonly rollRad: number;
  /** d, image px. */
  readonly interocularPx: number;
}

function fail(reason: FeatureErrorReason): FeatureFailure {
  return { ok: false, reason };
}

function contourMeanPx(points: readonly NormalizedPoint[], idx: readonly number[], w: number, h: number): [number, number] {
  let sx = 0;
  let sy = 0;
  for (const i of idx) {
    sx += points[i].x * w;
    sy += points[i].y * h;
  }
  return [sx / idx.length, sy / idx.length];
}

/**
 * Eq. 1-4: the similarity transform to the crop frame and the landmarks in it.
 * @param landmarks ≥ 468 MediaPipe landmarks (normalised image coordinates), or null for no face.
 * @param imageWidthPx width of the image the landmarks refer to.
 * @param imageHeightPx its height.
 * @returns the frame, or a failure: no_face, bad_image_size, too_few_landmarks, non_finite, degenerate_eyes.
 */
export function normalizeFace(
  landmarks: readonly NormalizedPoint[] | null | undefined,
  imageWidthPx: number,
  imageHeightPx: number,
): FaceFrame | FeatureFailure {
  if (landmarks == null) return fail('no_face');
  if (!(Number.isFinite(imageWidthPx) && Number.isFinite(imageHeightPx)) || imageWidthPx <= 0 || imageHeightPx <= 0) {
    return fail('bad_image_size');
  }
  if (landmarks.length < MIN_LANDMARKS) return fail('too_few_landmarks');
  for (const p of landmarks) {
    if (!(Number.isFinite(p.x) && Number.isFinite(p.y) && Number.isFinite(p.z))) return fail('non_finite');
  }
  const w = imageWidthPx;
  const h = imageHeightPx;
  const cr = contourMeanPx(landmarks, RIGHT_EYE_CONTOUR, w, h);
  const cl = contourMeanPx(landmarks, LEFT_EYE_CONTOUR, w, h);
  const dx = cl[0] - cr[0];
  const dy = cl[1] - cr[1];
  const d = Math.hypot(dx, dy);
  if (!(d >= MIN_INTEROCULAR_PX)) return fail('degenerate_eyes');
  const s = D_BAR_PX / d;
  // s·cos φ and s·sin φ straight from the eye vector: no trig round trip (as in Python).
  const a = (s * dx) / d;
  const b = (s * dy) / d;
  const mx = (cr[0] + cl[0]) / 2;
  const my = (cr[1] + cl[1]) / 2;
  const tx = EYES_MID_CROP_PX[0] - (a * mx + b * my);
  const ty = EYES_MID_CROP_PX[1] - (-b * mx + a * my);
  const matrix = Float64Array.of(a, b, tx, -b, a, ty);
  const out = new Float64Array(landmarks.length * 3);
  for (let i = 0; i < landmarks.length; i++) {
    const x = landmarks[i].x * w;
    const y = landmarks[i].y * h;
    out[3 * i] = a * x + b * y + tx;
    out[3 * i + 1] = -b * x + a * y + ty;
    out[3 * i + 2] = s * (landmarks[i].z * w);
  }
  return {
    ok: true,
    matrixPxToCrop: matrix,
    landmarksCropPx: out,
    eyeRightPx: cr,
    eyeLeftPx: cl,
    rollRad: Math.atan2(dy, dx),
    interocularPx: d,
  };
}

/** normalizeFace for landmarks as the landmarker's flat array (x, y, z interleaved, normalised image coordinates). */
export function normalizeFlatFace(landmarks: ArrayLike<number>, imageWidthPx: number, imageHeightPx: number): FaceFrame | FeatureFailure {
  const points: NormalizedPoint[] = [];
  for (let i = 0; i + 2 < landmarks.length; i += 3) points.push({ x: landmarks[i], y: landmarks[i + 1], z: landmarks[i + 2] });
  return normalizeFace(points, imageWidthPx, imageHeightPx);
}
