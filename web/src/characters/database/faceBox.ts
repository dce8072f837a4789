/**
 * Where a character's face crop is cut, so the network sees a character framed as it sees a
 * human. The human crop (canonical/faceBox.ts cropPlacement) is the box of all 478 landmarks: the
 * face oval from hairline to chin. A character carries only the landmark groups the features
 * use (eyes, brows, nose, lips), so its box is theirs widened by the margins those same groups
 * leave inside the human box on MediaPipe's canonical face (measured, not tuned). Pure.
 */
import { STYLISED_LANDMARK_INDICES } from '../mesh/stylised/landmarks';

/** How far the full face box reaches past the landmark groups' box, in that box's width / height. */
export interface FrameMargins {
  readonly left: number;
  readonly right: number;
  readonly top: number;
  readonly bottom: number;
}

/** [x0, y0, x1, y1] in image px (y down). */
export type Box = readonly [number, number, number, number];

function boxOf(xy: ArrayLike<number>, stride: number, indices: Iterable<number>, flipY: boolean): Box {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const i of indices) {
    const x = xy[stride * i];
    const y = flipY ? -xy[stride * i + 1] : xy[stride * i + 1];
    if (x < x0) x0 = x;
    if (x > x1) x1 = x;
    if (y < y0) y0 = y;
    if (y > y1) y1 = y;
  }
  return [x0, y0, x1, y1];
}

/**
 * The margins on the canonical face (`positionsCm`: x y z per vertex, y up, as
 * canonicalMesh.ts parses it): the face's box against the box of STYLISED_LANDMARK_INDICES.
 */
export function humanFrameMargins(positionsCm: ArrayLike<number>): FrameMargins {
  const count = Math.floor(positionsCm.length / 3);
  if (STYLISED_LANDMARK_INDICES.some((i) => i >= count)) throw new Error(`the canonical face has ${count} vertices; the landmark groups need ${Math.max(...STYLISED_LANDMARK_INDICES) + 1}`);
  const all = boxOf(positionsCm, 3, Array.from({ length: count }, (_, i) => i), true);
  const groups = boxOf(positionsCm, 3, STYLISED_LANDMARK_INDICES, true);
  const w = groups[2] - groups[0];
  const h = groups[3] - groups[1];
  if (!(w > 0 && h > 0)) throw new Error('the canonical face\'s landmark groups span no area');
  return { left: (groups[0] - all[0]) / w, right: (all[2] - groups[2]) / w, top: (groups[1] - all[1]) / h, bottom: (all[3] - groups[3]) / h };
}

/** The face box of a character from its landmarks (`xy`: x y per STYLISED_LANDMARK_INDICES entry, px). */
export function characterFaceBox(xy: ArrayLike<number>, margins: FrameMargins): Box {
  const [x0, y0, x1, y1] = boxOf(xy, 2, STYLISED_LANDMARK_INDICES.map((_, k) => k), false);
  const w = x1 - x0;
  const h = y1 - y0;
  return [x0 - margins.left * w, y0 - margins.top * h, x1 + margins.right * w, y1 + margins.bottom * h];
}

/** The box as two landmarks (normalised image coordinates, x y z each), the form cropPlacement reads. */
export function boxAsLandmarks(box: Box, widthPx: number, heightPx: number): Float32Array {
  return Float32Array.of(box[0] / widthPx, box[1] / heightPx, 0, box[2] / widthPx, box[3] / heightPx, 0);
}
