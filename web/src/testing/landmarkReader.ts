/**
 * Reading a stylised character's landmarks in tests (the named groups of
 * characters/mesh/stylised/landmarks.ts), for the mesh characters (x y z, y up) and the fox cutout
 * (x y, y down) alike: where the brows, lids and mouth corners are for a set of control values.
 */
import { STYLISED_LANDMARK_GROUPS, STYLISED_LANDMARK_INDICES, type StylisedLandmarkGroup } from '../characters/mesh/stylised/landmarks';

export class LandmarkReader {
  /**
   * @param p positions in STYLISED_LANDMARK_INDICES order, `stride` values each
   * @param yDown image convention (the cutout's viewBox) rather than y up (the mesh's head space)
   */
  constructor(
    readonly p: Float32Array,
    private readonly stride: 2 | 3,
    private readonly yDown: boolean,
  ) {}

  x(mp: number): number {
    return this.p[this.stride * STYLISED_LANDMARK_INDICES.indexOf(mp)];
  }
  y(mp: number): number {
    return this.p[this.stride * STYLISED_LANDMARK_INDICES.indexOf(mp) + 1];
  }
  meanY(group: StylisedLandmarkGroup): number {
    const g: readonly number[] = STYLISED_LANDMARK_GROUPS[group];
    return g.reduce((s, mp) => s + this.y(mp), 0) / g.length;
  }
  one(group: StylisedLandmarkGroup): number {
    return STYLISED_LANDMARK_GROUPS[group][0];
  }
  browY(): number {
    return (this.meanY('leftBrowTop') + this.meanY('rightBrowTop')) / 2;
  }
  /** The brow points nearest the nose (along 0.25 of each brow). */
  innerBrowY(): number {
    return (this.y(STYLISED_LANDMARK_GROUPS.leftBrowTop[2]) + this.y(STYLISED_LANDMARK_GROUPS.rightBrowTop[2])) / 2;
  }
  /** Distance between the lids, positive while the eye is open (whichever way y points). */
  lidGap(side: 'left' | 'right'): number {
    const gap = side === 'left' ? this.meanY('leftUpperLid') - this.meanY('leftLowerLid') : this.meanY('rightUpperLid') - this.meanY('rightLowerLid');
    return this.yDown ? -gap : gap;
  }
  mouthWidth(): number {
    return this.x(this.one('mouthCornerLeft')) - this.x(this.one('mouthCornerRight'));
  }
  cornerY(): number {
    return (this.y(this.one('mouthCornerLeft')) + this.y(this.one('mouthCornerRight'))) / 2;
  }
}
