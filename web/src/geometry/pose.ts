/**
 * Head pose from FaceLandmarker's facial transformation matrix.
 *
 * The matrix (4×4, column-major as delivered in `Matrix.data`) maps MediaPipe's canonical face model
 * (centimetres; x to the image's right, y up, z towards the camera) into camera space. We decompose
 * it as R = Ry(yaw) · Rx(pitch) · Rz(roll) (three.js order 'YXZ', which keeps yaw and pitch
 * independent for a head that mostly faces the camera).
 */

/** Head pose in camera space (unmirrored image), radians and centimetres. */
export interface HeadPoseCamera {
  /** Rotation about camera y: + turns the nose towards the image's right. */
  readonly yawRad: number;
  /** Rotation about camera x: + tips the nose downwards. */
  readonly pitchRad: number;
  /** Rotation about camera z: + is counter-clockwise in the image. */
  readonly rollRad: number;
  /** Translation of the face model origin, centimetres, camera space (z < 0 in front of the camera). */
  readonly translationCm: readonly [number, number, number];
  /** Uniform scale of the transform (≈ 1 for a face of the canonical size). */
  readonly scale: number;
}

const clamp1 = (v: number) => Math.max(-1, Math.min(1, v));

/**
 * Decompose a column-major 4×4 rigid(+uniform scale) transform. Returns null for a matrix with no
 * usable rotation (zero or non-finite scale), instead of returning NaN angles.
 */
export function decomposeFaceMatrix(m: ArrayLike<number>): HeadPoseCamera | null {
  if (m.length < 16) return null;
  // Column-major: element (row r, column c) is m[c * 4 + r].
  const sx = Math.hypot(m[0], m[1], m[2]);
  const sy = Math.hypot(m[4], m[5], m[6]);
  const sz = Math.hypot(m[8], m[9], m[10]);
  const scale = (sx + sy + sz) / 3;
  if (!Number.isFinite(scale) || scale < 1e-9) return null;
  // Only the entries the YXZ decomposition reads.
  const r11 = m[0] / sx, r21 = m[1] / sx, r31 = m[2] / sx;
  const r22 = m[5] / sy;
  const r13 = m[8] / sz, r23 = m[9] / sz, r33 = m[10] / sz;
  const pitch = Math.asin(-clamp1(r23));
  let yaw: number;
  let roll: number;
  if (Math.abs(r23) < 0.9999999) {
    yaw = Math.atan2(r13, r33);
    roll = Math.atan2(r21, r22);
  } else {
    // Gimbal lock (looking straight up or down): fold roll into yaw.
    yaw = Math.atan2(-r31, r11);
    roll = 0;
  }
  return { yawRad: yaw, pitchRad: pitch, rollRad: roll, translationCm: [m[12], m[13], m[14]], scale };
}

/** Build the column-major matrix for a pose (used by tests and by previews). */
export function composeFaceMatrix(pose: Omit<HeadPoseCamera, 'scale'> & { scale?: number }): Float32Array {
  const { yawRad: y, pitchRad: p, rollRad: r } = pose;
  const s = pose.scale ?? 1;
  const cy = Math.cos(y), sy = Math.sin(y);
  const cp = Math.cos(p), sp = Math.sin(p);
  const cr = Math.cos(r), sr = Math.sin(r);
  // R = Ry · Rx · Rz
  const r11 = cy * cr + sy * sp * sr, r12 = -cy * sr + sy * sp * cr, r13 = sy * cp;
  const r21 = cp * sr, r22 = cp * cr, r23 = -sp;
  const r31 = -sy * cr + cy * sp * sr, r32 = sy * sr + cy * sp * cr, r33 = cy * cp;
  const [tx, ty, tz] = pose.translationCm;
  return new Float32Array([
    r11 * s, r21 * s, r31 * s, 0,
    r12 * s, r22 * s, r32 * s, 0,
    r13 * s, r23 * s, r33 * s, 0,
    tx, ty, tz, 1,
  ]);
}
