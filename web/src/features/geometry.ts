/**
 * Geometric feature blocks on landmarks in crop px — port of recognition/features/geometry.py.
 * Invariant to translation, scale and roll because the crop frame removed them; units crop px or rad.
 *
 * Block `eq5`: eq. 5 lists nine measurements but [0043] defines ten (it also names nose width); the
 * block holds eq. 5's nine in its order, then nose width, so the strict eq. 5 set is the first nine.
 */
import {
  FeatureLandmark as P,
  LEFT_BROW_TOP,
  LEFT_EYE_CONTOUR,
  LEFT_LOWER_LID,
  LEFT_UPPER_LID,
  RIGHT_BROW_TOP,
  RIGHT_EYE_CONTOUR,
  RIGHT_LOWER_LID,
  RIGHT_UPPER_LID,
} from './landmarks';
import { EYES_MID_CROP_PX } from './normalize';

/** Names of the `eq5` block, in order (crop px). */
export const EQ5_NAMES = [
  'left_eyebrow_height',
  'right_eyebrow_height',
  'left_eyelid_height',
  'right_eyelid_height',
  'nose_height',
  'upper_lip_height',
  'lower_lip_height',
  'left_mouth_corner_width',
  'right_mouth_corner_width',
  'nose_width',
] as const;
/** How many of EQ5_NAMES are eq. 5 proper. */
export const EQ5_STRICT_COUNT = 9;

/** Kind of a mesh measurement: 2-D distance, y_b − y_a, x_b − x_a, or atan2(Δy, Δx) in rad. */
export type MeshMeasurementKind = 'dist' | 'dy' | 'dx' | 'angle';

/** Block `mesh`: [name, kind, a, b]; identical to MESH_MEASUREMENTS in geometry.py. */
export const MESH_MEASUREMENTS: readonly (readonly [string, MeshMeasurementKind, number, number])[] = [
  ['mouth_width', 'dist', 61, 291],
  ['mouth_inner_width', 'dist', 78, 308],
  ['mouth_open_inner', 'dist', 13, 14],
  ['mouth_open_outer', 'dist', 0, 17],
  ['mouth_open_inner_right', 'dist', 82, 87],
  ['mouth_open_inner_left', 'dist', 312, 317],
  ['upper_lip_thickness', 'dist', 0, 13],
  ['lower_lip_thickness', 'dist', 14, 17],
  ['mouth_corner_right_raise', 'dy', 61, 14],
  ['mouth_corner_left_raise', 'dy', 291, 14],
  ['mouth_shift_x', 'dx', 2, 13],
  ['mouth_tilt', 'angle', 61, 291],
  ['mouth_corner_right_to_eye', 'dist', 33, 61],
  ['mouth_corner_left_to_eye', 'dist', 263, 291],
  ['mouth_corner_right_to_chin', 'dist', 61, 152],
  ['mouth_corner_left_to_chin', 'dist', 291, 152],
  ['right_eye_open_inner', 'dist', 158, 153],
  ['right_eye_open_mid', 'dist', 159, 145],
  ['right_eye_open_outer', 'dist', 160, 144],
  ['left_eye_open_inner', 'dist', 385, 380],
  ['left_eye_open_mid', 'dist', 386, 374],
  ['left_eye_open_outer', 'dist', 387, 373],
  ['right_eye_width', 'dist', 33, 133],
  ['left_eye_width', 'dist', 362, 263],
  ['right_brow_inner_to_eye', 'dy', 107, 133],
  ['left_brow_inner_to_eye', 'dy', 336, 362],
  ['right_brow_outer_to_eye', 'dy', 70, 33],
  ['left_brow_outer_to_eye', 'dy', 300, 263],
  ['right_brow_mid_to_lid', 'dy', 105, 159],
  ['left_brow_mid_to_lid', 'dy', 334, 386],
  ['brow_inner_gap', 'dist', 107, 336],
  ['brow_lower_inner_gap', 'dist', 55, 285],
  ['right_cheek_to_lower_lid', 'dy', 145, 50],
  ['left_cheek_to_lower_lid', 'dy', 374, 280],
  ['nose_tip_to_upper_lip', 'dy', 1, 0],
  ['nostril_width', 'dist', 98, 327],
  ['chin_to_lower_lip', 'dy', 17, 152],
  ['chin_to_nose_tip', 'dy', 1, 152],
  ['jaw_width', 'dist', 172, 397],
  ['face_width', 'dist', 234, 454],
  ['face_height', 'dist', 10, 152],
];
/** Names of the `mesh` block, in order. */
export const MESH_NAMES: readonly string[] = MESH_MEASUREMENTS.map((m) => m[0]);

function meanY(p: Float64Array, idx: readonly number[]): number {
  let s = 0;
  for (const i of idx) s += p[3 * i + 1];
  return s / idx.length;
}

/** The `eq5` block (EQ5_NAMES, 10 values, crop px) from flat [x, y, z, …] landmarks in crop px. */
export function geometricEq5(landmarksCropPx: Float64Array): Float64Array {
  const p = landmarksCropPx;
  const x = (i: number) => p[3 * i];
  const y = (i: number) => p[3 * i + 1];
  const rightEyeY = meanY(p, RIGHT_EYE_CONTOUR);
  const leftEyeY = meanY(p, LEFT_EYE_CONTOUR);
  const mcx = (x(P.upperLipInner) + x(P.lowerLipInner)) / 2;
  const mcy = (y(P.upperLipInner) + y(P.lowerLipInner)) / 2;
  return Float64Array.of(
    leftEyeY - meanY(p, LEFT_BROW_TOP),
    rightEyeY - meanY(p, RIGHT_BROW_TOP),
    meanY(p, LEFT_LOWER_LID) - meanY(p, LEFT_UPPER_LID),
    meanY(p, RIGHT_LOWER_LID) - meanY(p, RIGHT_UPPER_LID),
    // The eye midpoint is pinned to EYES_MID_CROP_PX by construction.
    y(P.noseBottom) - EYES_MID_CROP_PX[1],
    mcy - y(P.upperLipTop),
    y(P.lowerLipBottom) - mcy,
    Math.hypot(x(P.mouthCornerLeft) - mcx, y(P.mouthCornerLeft) - mcy),
    Math.hypot(x(P.mouthCornerRight) - mcx, y(P.mouthCornerRight) - mcy),
    Math.abs(x(P.noseWingLeft) - x(P.noseWingRight)),
  );
}

/** The `mesh` block (MESH_NAMES, crop px or rad) from flat landmarks in crop px. */
export function meshFeatures(landmarksCropPx: Float64Array): Float64Array {
  const p = landmarksCropPx;
  const out = new Float64Array(MESH_MEASUREMENTS.length);
  MESH_MEASUREMENTS.forEach(([, kind, a, b], k) => {
    const dx = p[3 * b] - p[3 * a];
    const dy = p[3 * b + 1] - p[3 * a + 1];
    out[k] = kind === 'dist' ? Math.hypot(dx, dy) : kind === 'dy' ? dy : kind === 'dx' ? dx : Math.atan2(dy, dx);
  });
  return out;
}
