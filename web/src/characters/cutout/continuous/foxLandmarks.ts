/**
 * The fox cutout's landmarks: for every MediaPipe index the stylised characters carry
 * (STYLISED_LANDMARK_INDICES), a fixed point on the fox's neutral artwork moved by the same part
 * matrices the renderer writes, so a database step can compute geometricEq5 (or any landmark
 * feature) of a cutout pose exactly as of a human face. Positions are viewBox px, y down, with the
 * head at rest (no head pose or parallax). Pure and allocation-free.
 *
 * Anchors (landmarks.ts) name own sides; own left is screen-right here.
 */
import { FOX_FACE } from '../art/fox';
import { STYLISED_LANDMARK_ANCHORS, STYLISED_LANDMARK_INDICES, type LandmarkAnchor } from '../../mesh/stylised/landmarks';
import { affineX, affineY } from './affine';
import { createRigPartBuffer, RigPart as P } from './controlRig';
import { foxDeformInto, lidEdgeY } from './foxDeform';
import { LIP_THICKNESS_PX, LOWER_LIP_DEPTH, MOUTH_HALF_WIDTH } from './foxMouthArt';

/** Landmarks in `out`, two numbers (x, y) each, in STYLISED_LANDMARK_INDICES order. */
export const FOX_LANDMARK_COUNT = STYLISED_LANDMARK_INDICES.length;

const ANCHORS: readonly LandmarkAnchor[] = STYLISED_LANDMARK_INDICES.map((mp) => STYLISED_LANDMARK_ANCHORS.get(mp)!);
/** Scratch parts for one call; calls never overlap (no await inside). */
const parts = createRigPartBuffer();

/** The part on own side `side` (+1, own left, is the screen-right part). */
const eyeOf = (side: 1 | -1) => (side === 1 ? P.EyeScreenRight : P.EyeScreenLeft);
const lidOf = (side: 1 | -1) => (side === 1 ? P.LidScreenRight : P.LidScreenLeft);
const browOf = (side: 1 | -1) => (side === 1 ? P.BrowScreenRight : P.BrowScreenLeft);
const upperLipOf = (side: 1 | -1) => (side === 1 ? P.UpperLipScreenRight : P.UpperLipScreenLeft);

function put(out: Float32Array, k: number, m: Float64Array, at: number, x: number, y: number): void {
  out[2 * k] = affineX(m, at, x, y);
  out[2 * k + 1] = affineY(m, at, x, y);
}

/** Mouth-local point → viewBox. */
function putMouth(out: Float32Array, k: number, half: number, x: number, y: number): void {
  const mx = affineX(parts, half, x, y);
  const my = affineY(parts, half, x, y);
  put(out, k, parts, P.Mouth, mx, my);
}

/**
 * Fill `out` (length ≥ 2 · FOX_LANDMARK_COUNT) with the fox's landmark positions at `controls`
 * (FOX_RIG order, clamped as the renderer clamps them).
 */
export function foxLandmarkPositionsInto(controls: ArrayLike<number>, out: Float32Array): Float32Array {
  foxDeformInto(controls, parts);
  const rx = FOX_FACE.eyeRx;
  const ry = FOX_FACE.eyeRy;
  const brow = FOX_FACE.brow;
  const nose = FOX_FACE.nose;
  for (let k = 0; k < ANCHORS.length; k++) {
    const a = ANCHORS[k];
    switch (a.part) {
      case 'lid': {
        // `along` 0 is the inner corner (eye-local +x), 8 the outer; the white is an ellipse.
        const x = rx * (1 - a.along / 4);
        const half = ry * Math.sqrt(Math.max(0, 1 - (x / rx) ** 2));
        // The upper lid is the lid's edge where it has come down over the white, else the white's top.
        const y = a.lid === 'lower' ? half : Math.min(half, Math.max(-half, lidEdgeY(parts, lidOf(a.side), x)));
        put(out, k, parts, eyeOf(a.side), x, y);
        break;
      }
      case 'brow': {
        // Curve parameter from the outer end (0) to the inner end (1); the top edge is half a stroke above.
        const t = 1 - a.along;
        const u = 1 - t;
        const x = u * u * brow.outer[0] + 2 * t * u * brow.control[0] + t * t * brow.inner[0];
        const y = u * u * brow.outer[1] + 2 * t * u * brow.control[1] + t * t * brow.inner[1] - brow.width / 2;
        put(out, k, parts, browOf(a.side), x, y);
        break;
      }
      case 'nose':
        if (a.at === 'bottom') put(out, k, parts, P.Nose, nose.bottomX, nose.bottomY);
        else put(out, k, parts, P.Nose, a.side === 1 ? nose.wingScreenRightX : nose.wingScreenLeftX, nose.wingY);
        break;
      case 'bridge':
        out[2 * k] = FOX_FACE.bridge[0];
        out[2 * k + 1] = FOX_FACE.bridge[1];
        break;
      case 'lip':
        // Inner edges are the lip lines' centres (they meet when the mouth is shut); outer edges a
        // lip's thickness beyond, the lower one riding the lower lip without its crescent's squash.
        if (a.lip === 'upper') putMouth(out, k, P.UpperLipScreenRight, 0, a.edge === 'inner' ? 0 : -LIP_THICKNESS_PX);
        else {
          putMouth(out, k, P.LowerLipScreenRight, 0, LOWER_LIP_DEPTH);
          if (a.edge === 'outer') out[2 * k + 1] += LIP_THICKNESS_PX;
        }
        break;
      case 'mouthCorner':
        putMouth(out, k, upperLipOf(a.side), MOUTH_HALF_WIDTH, 0);
        break;
    }
  }
  return out;
}

/**
 * Lay 2D landmarks from foxLandmarkPositionsInto into a flat [x, y, z] array indexed by MediaPipe
 * landmark (length ≥ 3 · 468), the layout features/geometry.ts reads; z is 0 and other points are
 * left as they were.
 */
export function landmarks2dIntoMeshArray(points: ArrayLike<number>, out: Float64Array): Float64Array {
  for (let k = 0; k < STYLISED_LANDMARK_INDICES.length; k++) {
    const mp = STYLISED_LANDMARK_INDICES[k];
    out[3 * mp] = points[2 * k];
    out[3 * mp + 1] = points[2 * k + 1];
    out[3 * mp + 2] = 0;
  }
  return out;
}
