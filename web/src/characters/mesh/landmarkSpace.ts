/**
 * Landmarks → world space for the face-mesh character, and smooth normals for its geometry.
 *
 * World space: y up, x to screen-right, z towards the viewer, 1 unit = one source-frame height
 * before fitting. The face is then centred and scaled so it fills the view at any distance from the
 * camera, keeping a damped share of the head's position and size so head motion still reads.
 * Everything here writes into caller-owned arrays: it runs once per frame.
 */
import { LandmarkIndex } from '../../geometry/landmarkGroups';
import type { CanonicalFaceMesh } from './canonicalMesh';

const { foreheadTop: LM_FOREHEAD, chin: LM_CHIN, upperLipInner: LM_UPPER_INNER_LIP, lowerLipInner: LM_LOWER_INNER_LIP } = LandmarkIndex;

/** Fitting constants, in world units. */
export const FACE_FIT = {
  /** Forehead-to-chin height of the displayed face at a typical webcam distance. */
  faceHeight: 1.6,
  /** Forehead-to-chin height, in source-frame heights, that counts as "typical distance". */
  nominalFrameHeight: 0.45,
  /** How much of the apparent size change survives (0 = none, 1 = all): leaning in still reads, without filling the panel. */
  sizeExponent: 0.35,
  minSizeFactor: 0.75,
  maxSizeFactor: 1.3,
  /** Share of the head's offset from the frame centre that survives, and its limit. */
  offsetGain: 0.8,
  maxOffset: 0.6,
} as const;

/** Per-frame measurements, written by landmarksToWorld / restMeshToWorld. */
export interface FaceMeasure {
  /** Forehead (10) to chin (152) distance before fitting, in source-frame heights (cm for the rest mesh). */
  faceHeight: number;
  /** Inner-lip gap (13–14) divided by the face height: ≈0.03 closed, ≈0.3 wide open. */
  mouthOpenRatio: number;
  /** Uniform scale applied after centring. */
  scale: number;
  offsetX: number;
  offsetY: number;
}

/** A FaceMeasure to reuse across frames. */
export function createFaceMeasure(): FaceMeasure {
  return { faceHeight: 0, mouthOpenRatio: 0, scale: 1, offsetX: 0, offsetY: 0 };
}

function dist3(p: ArrayLike<number>, a: number, b: number): number {
  const dx = p[3 * a] - p[3 * b];
  const dy = p[3 * a + 1] - p[3 * b + 1];
  const dz = p[3 * a + 2] - p[3 * b + 2];
  return Math.sqrt(dx * dx + dy * dy + dz * dz);
}

function clamp(v: number, lo: number, hi: number): number {
  return v < lo ? lo : v > hi ? hi : v;
}

/**
 * Convert the first `vertexCount` screen landmarks (x, y in [0, 1], y down, z in x's scale,
 * already mirrored) into fitted world positions in `out` (length ≥ vertexCount·3).
 * Returns `measure`, filled in.
 */
export function landmarksToWorld(
  landmarks: ArrayLike<number>,
  sourceAspect: number,
  out: Float32Array,
  measure: FaceMeasure,
  vertexCount = 468,
): FaceMeasure {
  // A broken aspect would collapse or explode the mesh; square pixels are the least wrong guess.
  const aspect = Number.isFinite(sourceAspect) && sourceAspect > 0 ? sourceAspect : 1;
  let cx = 0;
  let cy = 0;
  let cz = 0;
  for (let i = 0; i < vertexCount; i++) {
    // x and z are in frame-width units; multiplying by the aspect puts all three in frame heights.
    const x = (landmarks[3 * i] - 0.5) * aspect;
    const y = 0.5 - landmarks[3 * i + 1];
    // MediaPipe z decreases towards the camera; world z increases towards the viewer.
    const z = -landmarks[3 * i + 2] * aspect;
    out[3 * i] = x;
    out[3 * i + 1] = y;
    out[3 * i + 2] = z;
    cx += x;
    cy += y;
    cz += z;
  }
  cx /= vertexCount;
  cy /= vertexCount;
  cz /= vertexCount;
  const h = dist3(out, LM_FOREHEAD, LM_CHIN);
  const faceHeight = h > 1e-6 ? h : 1e-6;
  const sizeFactor = clamp(
    Math.pow(faceHeight / FACE_FIT.nominalFrameHeight, FACE_FIT.sizeExponent),
    FACE_FIT.minSizeFactor,
    FACE_FIT.maxSizeFactor,
  );
  const scale = (FACE_FIT.faceHeight * sizeFactor) / faceHeight;
  const offsetX = clamp(cx * FACE_FIT.offsetGain, -FACE_FIT.maxOffset, FACE_FIT.maxOffset);
  const offsetY = clamp(cy * FACE_FIT.offsetGain, -FACE_FIT.maxOffset, FACE_FIT.maxOffset);
  measure.faceHeight = faceHeight;
  measure.mouthOpenRatio = dist3(out, LM_UPPER_INNER_LIP, LM_LOWER_INNER_LIP) / faceHeight;
  measure.scale = scale;
  measure.offsetX = offsetX;
  measure.offsetY = offsetY;
  for (let i = 0; i < vertexCount; i++) {
    out[3 * i] = (out[3 * i] - cx) * scale + offsetX;
    out[3 * i + 1] = (out[3 * i + 1] - cy) * scale + offsetY;
    out[3 * i + 2] = (out[3 * i + 2] - cz) * scale;
  }
  return measure;
}

/**
 * The canonical mesh as the performer's mirror image at rest: x negated (the canonical model has
 * the subject's right eye at -x, the mirrored screen shows it on the right), centred, and scaled
 * to the same face height as live landmarks at typical distance.
 */
export function restMeshToWorld(mesh: CanonicalFaceMesh, out: Float32Array, measure: FaceMeasure): FaceMeasure {
  const p = mesh.positionsCm;
  const n = mesh.vertexCount;
  let cx = 0;
  let cy = 0;
  let cz = 0;
  for (let i = 0; i < n; i++) {
    cx -= p[3 * i];
    cy += p[3 * i + 1];
    cz += p[3 * i + 2];
  }
  cx /= n;
  cy /= n;
  cz /= n;
  const h = dist3(p, LM_FOREHEAD, LM_CHIN);
  const scale = FACE_FIT.faceHeight / h;
  for (let i = 0; i < n; i++) {
    out[3 * i] = (-p[3 * i] - cx) * scale;
    out[3 * i + 1] = (p[3 * i + 1] - cy) * scale;
    out[3 * i + 2] = (p[3 * i + 2] - cz) * scale;
  }
  measure.faceHeight = h;
  measure.mouthOpenRatio = dist3(p, LM_UPPER_INNER_LIP, LM_LOWER_INNER_LIP) / h;
  measure.scale = scale;
  measure.offsetX = 0;
  measure.offsetY = 0;
  return measure;
}

/**
 * Triangles with their winding reversed. Both the rest mesh and live landmarks are shown mirrored
 * (one reflection relative to the canonical model), which turns its counter-clockwise front faces
 * clockwise; reversing restores front faces and outward normals.
 */
export function mirroredTriangles(triangles: ArrayLike<number>): Uint16Array {
  const out = new Uint16Array(triangles.length);
  for (let i = 0; i < triangles.length; i += 3) {
    out[i] = triangles[i];
    out[i + 1] = triangles[i + 2];
    out[i + 2] = triangles[i + 1];
  }
  return out;
}

/**
 * Area-weighted smooth vertex normals into `normals` (same length as positions). Written out here
 * instead of BufferGeometry.computeVertexNormals() because that allocates scratch vectors per call
 * and goes through attribute accessors; this runs every frame.
 */
export function computeSmoothNormals(positions: ArrayLike<number>, indices: ArrayLike<number>, normals: Float32Array): void {
  normals.fill(0);
  for (let t = 0; t < indices.length; t += 3) {
    const a = 3 * indices[t];
    const b = 3 * indices[t + 1];
    const c = 3 * indices[t + 2];
    const ux = positions[b] - positions[a];
    const uy = positions[b + 1] - positions[a + 1];
    const uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a];
    const vy = positions[c + 1] - positions[a + 1];
    const vz = positions[c + 2] - positions[a + 2];
    // The unnormalised cross product weights each face by its area.
    const nx = uy * vz - uz * vy;
    const ny = uz * vx - ux * vz;
    const nz = ux * vy - uy * vx;
    normals[a] += nx;
    normals[a + 1] += ny;
    normals[a + 2] += nz;
    normals[b] += nx;
    normals[b + 1] += ny;
    normals[b + 2] += nz;
    normals[c] += nx;
    normals[c + 1] += ny;
    normals[c + 2] += nz;
  }
  for (let i = 0; i < normals.length; i += 3) {
    const len = Math.sqrt(normals[i] * normals[i] + normals[i + 1] * normals[i + 1] + normals[i + 2] * normals[i + 2]);
    if (len > 0) {
      normals[i] /= len;
      normals[i + 1] /= len;
      normals[i + 2] /= len;
    } else {
      // A vertex no triangle uses still needs a unit normal for the shader.
      normals[i + 2] = 1;
    }
  }
}
