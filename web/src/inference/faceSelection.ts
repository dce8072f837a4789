/** Choosing one face among several, and their bounding boxes. Pure: used by the worker and tests. */
import { LANDMARK_COUNT } from '../geometry/landmarkGroups';
import type { FaceSelection } from './protocol';

export type Box = readonly [x0: number, y0: number, x1: number, y1: number];

/** Bounding box of a face's landmarks, normalised image coordinates. */
export function landmarkBox(landmarks: ArrayLike<number>): Box {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  const n = Math.min(landmarks.length / 3, LANDMARK_COUNT);
  for (let i = 0; i < n; i++) {
    const x = landmarks[i * 3], y = landmarks[i * 3 + 1];
    if (x < x0) x0 = x;
    if (x > x1) x1 = x;
    if (y < y0) y0 = y;
    if (y > y1) y1 = y;
  }
  return [x0, y0, x1, y1];
}

/**
 * Index of the face to track. Screen sides assume the mirrored preview (image-right = screen-left).
 * Returns -1 for no faces.
 */
export function selectFace(boxes: readonly Box[], rule: FaceSelection, aspect: number, mirrored = true): number {
  if (boxes.length === 0) return -1;
  let best = 0;
  let bestScore = -Infinity;
  boxes.forEach(([x0, y0, x1, y1], i) => {
    const cx = (x0 + x1) / 2;
    const cy = (y0 + y1) / 2;
    const screenX = mirrored ? 1 - cx : cx;
    let score: number;
    switch (rule) {
      case 'largest':
        score = (x1 - x0) * aspect * (y1 - y0);
        break;
      case 'central':
        score = -Math.hypot((cx - 0.5) * aspect, cy - 0.5);
        break;
      case 'screenLeft':
        score = -screenX;
        break;
      case 'screenRight':
        score = screenX;
        break;
    }
    if (score > bestScore) {
      bestScore = score;
      best = i;
    }
  });
  return best;
}
