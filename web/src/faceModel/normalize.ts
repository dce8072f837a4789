/**
 * The landmark model's input (port of training/vae/landmarks.py `normalize_landmarks`): the 468
 * face-mesh landmarks as (x, y) with the nose tip (landmark 1) at the origin, the nose length
 * |landmark 1 − landmark 168| = 1, y up and x towards the performer's left (the canonical mesh's
 * frame). Python is the reference; both agree on tests/vectors/face_landmark_input.v1.json.
 * No DOM, no three.js: runs in the face-model worker, in Node and in tests.
 */

/** Landmarks the model reads (the mesh; MediaPipe's 10 iris points are not part of it). */
export const LANDMARK_COUNT = 468;
/** Length of the landmark model's input vector: 468 × (x, y). */
export const LANDMARK_INPUT_SIZE = 2 * LANDMARK_COUNT;
/** The landmark put at the origin (training/vae/topology.py NOSE_TIP). */
export const NOSE_TIP = 1;
/** Between the eyes; |NOSE_TIP − NOSE_BRIDGE| is the unit length (topology.py NOSE_BRIDGE). */
export const NOSE_BRIDGE = 168;

/**
 * (468 × 2) points, x/y interleaved, in any unit with both axes in the same one → `out` (936),
 * nose tip at (0, 0), nose length 1. `yDown`: the input's y grows downwards (image coordinates)
 * and is flipped. Computed in float64 like the reference; a degenerate face (nose tip on the
 * bridge) divides by 1e-9 as Python does, so both give the same (huge) numbers.
 */
export function normalizeLandmarks(points: ArrayLike<number>, yDown: boolean, out = new Float32Array(LANDMARK_INPUT_SIZE)): Float32Array {
  if (points.length < LANDMARK_INPUT_SIZE) throw new Error(`normalizeLandmarks: need ${LANDMARK_COUNT} (x, y) points, got ${Math.floor(points.length / 2)}`);
  const sy = yDown ? -1 : 1;
  const tx = points[2 * NOSE_TIP];
  const ty = sy * points[2 * NOSE_TIP + 1];
  const bx = points[2 * NOSE_BRIDGE] - tx;
  const by = sy * points[2 * NOSE_BRIDGE + 1] - ty;
  const inv = 1 / (Math.sqrt(bx * bx + by * by) + 1e-9);
  for (let i = 0; i < LANDMARK_COUNT; i++) {
    out[2 * i] = (points[2 * i] - tx) * inv;
    out[2 * i + 1] = (sy * points[2 * i + 1] - ty) * inv;
  }
  return out;
}

/**
 * MediaPipe image landmarks (x, y, z interleaved, normalised to the frame: x in widths, y in
 * heights; at least 468 points) → the landmark model's 936-vector. x is scaled by the frame's
 * aspect (width / height) so both axes share a unit; `mirrored` landmarks (the rig's screen
 * orientation) are flipped back first, since the model expects x towards the performer's left as
 * in an unmirrored image. `stride` is 3 for MediaPipe's (x, y, z).
 */
export function landmarkInputFromImage(
  landmarks: ArrayLike<number>,
  aspect: number,
  mirrored: boolean,
  out = new Float32Array(LANDMARK_INPUT_SIZE),
  scratch = new Float64Array(LANDMARK_INPUT_SIZE),
  stride = 3,
): Float32Array {
  if (landmarks.length < stride * LANDMARK_COUNT) throw new Error(`landmarkInputFromImage: need ${LANDMARK_COUNT} landmarks, got ${Math.floor(landmarks.length / stride)}`);
  const a = Number.isFinite(aspect) && aspect > 0 ? aspect : 1;
  for (let i = 0; i < LANDMARK_COUNT; i++) {
    const x = landmarks[stride * i];
    scratch[2 * i] = (mirrored ? 1 - x : x) * a;
    scratch[2 * i + 1] = landmarks[stride * i + 1];
  }
  return normalizeLandmarks(scratch, true, out);
}
