/**
 * Renders a controllable cutout's expression-database entries (characters/database/plan.ts), the
 * counterpart of the mesh characters' DatabaseRenderer: the live CutoutRenderer in control mode,
 * mounted off screen, posed by an entry's controls and gaze, its SVG rasterised onto a canvas, and
 * its landmarks moved by the same deformation as the artwork (foxLandmarkPositionsInto).
 *
 * A flat cutout has no head yaw or pitch to render (its parallax is a few px), so an entry's head
 * roll and camera jitter become one 2D similarity of the whole picture — roll about the neck,
 * zoom about the centre, pan — applied to the pixels and to the landmarks alike.
 */
import { restRigFrame } from '../../../rig/rig';
import type { DatabaseEntryPlan } from '../../database/plan';
import { createControllableCutout } from '../index';
import type { ControllableCutoutCharacter } from '../CutoutRenderer';
import { foxLandmarkPositionsInto } from './foxLandmarks';
import { STYLISED_LANDMARK_INDICES } from '../../mesh/stylised/landmarks';
import { FOX_ART } from '../art/fox';
import type { CutoutLayout } from '../art/types';

type LandmarksInto = (controls: ArrayLike<number>, out: Float32Array) => Float32Array;

/** Every cutout with a continuous rig whose landmarks are known, with its layout. */
const CUTOUTS: Readonly<Record<string, { readonly layout: CutoutLayout; readonly landmarks: LandmarksInto }>> = {
  fox: { layout: FOX_ART.layout, landmarks: foxLandmarkPositionsInto },
};

/** Ids of the cutouts this renderer can draw. */
export const DATABASE_CUTOUT_IDS: readonly string[] = Object.keys(CUTOUTS);

/** The canvas size a cutout's entries are drawn at: its viewBox, one px per unit. */
export function cutoutRenderSize(id: string): { width: number; height: number } {
  const spec = CUTOUTS[id];
  if (!spec) throw new Error(`no database renderer for cutout "${id}"; expected one of ${DATABASE_CUTOUT_IDS.join(', ')}`);
  return { width: spec.layout.viewBoxWidth, height: spec.layout.viewBoxHeight };
}

/** The same neutral grey the mesh renders sit on. */
const BACKDROP = '#8c8c8c';

export class CutoutDatabaseRenderer {
  readonly widthPx: number;
  readonly heightPx: number;
  readonly canvas: OffscreenCanvas;
  private readonly ctx: OffscreenCanvasRenderingContext2D;
  private readonly host: HTMLDivElement;
  private readonly character: ControllableCutoutCharacter;
  private readonly layout: CutoutLayout;
  private readonly landmarksInto: LandmarksInto;
  private readonly points = new Float32Array(2 * STYLISED_LANDMARK_INDICES.length);

  constructor(readonly id: string, doc: Document = document) {
    const spec = CUTOUTS[id];
    if (!spec) throw new Error(`no database renderer for cutout "${id}"; expected one of ${DATABASE_CUTOUT_IDS.join(', ')}`);
    this.layout = spec.layout;
    this.landmarksInto = spec.landmarks;
    this.widthPx = spec.layout.viewBoxWidth;
    this.heightPx = spec.layout.viewBoxHeight;
    this.canvas = new OffscreenCanvas(this.widthPx, this.heightPx);
    this.ctx = this.canvas.getContext('2d', { willReadFrequently: true })!;
    // Laid out at its viewBox size, out of sight: the SVG is read back as markup, never shown.
    this.host = doc.createElement('div');
    this.host.style.cssText = `position:fixed;left:-20000px;top:0;width:${this.widthPx}px;height:${this.heightPx}px`;
    doc.body.appendChild(this.host);
    this.character = createControllableCutout(id);
    this.character.mount(this.host);
  }

  /**
   * Draw `entry` into `canvas`; resolves with its landmarks (x y per STYLISED_LANDMARK_INDICES
   * entry, canvas px, y down).
   */
  async render(entry: Pick<DatabaseEntryPlan, 'controls' | 'head' | 'gaze' | 'camera'>): Promise<Float32Array> {
    this.character.setControls(entry.controls);
    this.character.render(restRigFrame({ gazeX: entry.gaze.x, gazeY: entry.gaze.y }));
    const svg = this.host.querySelector('svg')!.cloneNode(true) as SVGSVGElement;
    svg.setAttribute('width', String(this.widthPx));
    svg.setAttribute('height', String(this.heightPx));
    const url = URL.createObjectURL(new Blob([new XMLSerializer().serializeToString(svg)], { type: 'image/svg+xml' }));
    try {
      const img = new Image();
      img.src = url;
      await img.decode();
      const m = this.similarity(entry);
      const c = this.ctx;
      c.setTransform(1, 0, 0, 1, 0, 0);
      c.fillStyle = BACKDROP;
      c.fillRect(0, 0, this.widthPx, this.heightPx);
      c.setTransform(m[0], m[1], m[2], m[3], m[4], m[5]);
      c.drawImage(img, 0, 0, this.widthPx, this.heightPx);
      c.setTransform(1, 0, 0, 1, 0, 0);
      const p = this.landmarksInto(entry.controls, this.points);
      const out = new Float32Array(p.length);
      for (let k = 0; k < p.length; k += 2) {
        out[k] = m[0] * p[k] + m[2] * p[k + 1] + m[4];
        out[k + 1] = m[1] * p[k] + m[3] * p[k + 1] + m[5];
      }
      return out;
    } finally {
      URL.revokeObjectURL(url);
    }
  }

  /** Canvas order (a, b, c, d, e, f): roll about the neck, zoom about the centre, then pan (fractions of half the height). */
  private similarity(entry: Pick<DatabaseEntryPlan, 'head' | 'camera'>): [number, number, number, number, number, number] {
    // Screen roll: RigFrame's + is counter-clockwise on screen, i.e. a negative canvas angle (y down).
    const r = -entry.head.rollRad;
    const z = entry.camera.zoom;
    const cos = Math.cos(r) * z;
    const sin = Math.sin(r) * z;
    const px = this.layout.headPivotX;
    const py = this.layout.headPivotY;
    const cx = this.widthPx / 2;
    const cy = this.heightPx / 2;
    // x' = z R (x − pivot) + pivot, then about the centre: z (· − c) + c folded into one matrix.
    const tx = cx + z * (px - cx) - (cos * px - sin * py) + entry.camera.panX * cy;
    const ty = cy + z * (py - cy) - (sin * px + cos * py) + entry.camera.panY * cy;
    return [cos, sin, -sin, cos, tx, ty];
  }

  dispose(): void {
    this.character.dispose();
    this.host.remove();
  }
}
