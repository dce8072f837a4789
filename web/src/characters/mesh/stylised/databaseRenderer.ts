/**
 * Renders a stylised character's expression-database entries (characters/database/plan.ts): the
 * same StylisedFigure and lights as the live character, posed by an entry's controls, head
 * rotation and gaze, seen by a jittered camera, and the character's landmarks projected from their
 * fixed vertices — morphs and skinning applied, as the GPU draws them — into the image.
 *
 * Occlusion is not tested: a projected landmark says where the face part is, as MediaPipe's
 * landmarks do for a part the head hides (on Pip the inner lid corners sit behind the skin).
 */
import { Color, PerspectiveCamera, Scene, Vector3, WebGLRenderer } from 'three';
import type { DatabaseEntryPlan } from '../../database/plan';
import { addStageLights, fitCameraDistance } from '../meshStage';
import type { StylisedDesign } from './design';
import { STYLISED_LANDMARK_INDICES } from './landmarks';
import { StylisedFigure } from './stylisedFigure';
import type { StylisedHeadData } from './stylisedGeometry';

/** Side of the square render, px: the face box (~60 % of it) is then larger than the 112 px crop. */
export const DATABASE_RENDER_PX = 256;
/** A neutral mid grey behind the character: no colour for a network to key on. */
const BACKDROP = 0x8c8c8c;
const FOV_DEG = 30;

export class DatabaseRenderer {
  readonly sizePx: number;
  readonly canvas: OffscreenCanvas;
  private readonly renderer: WebGLRenderer;
  private readonly scene = new Scene();
  private readonly camera = new PerspectiveCamera(FOV_DEG, 1, 0.1, 50);
  private readonly figure: StylisedFigure;
  private readonly distance: number;
  private readonly halfHeight: number;
  private readonly vertices: readonly number[];
  private readonly v = new Vector3();

  constructor(design: StylisedDesign, data: StylisedHeadData, sizePx = DATABASE_RENDER_PX) {
    this.sizePx = sizePx;
    this.canvas = new OffscreenCanvas(sizePx, sizePx);
    // preserveDrawingBuffer: the page copies the crop out of the canvas after render() returns.
    this.renderer = new WebGLRenderer({ canvas: this.canvas, antialias: false, alpha: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(sizePx, sizePx, false);
    this.renderer.setClearColor(new Color(BACKDROP), 1);
    addStageLights(this.scene);
    this.figure = new StylisedFigure(design, data);
    this.scene.add(this.figure.object);
    const { halfWidth, halfHeight } = design.view;
    this.halfHeight = halfHeight;
    this.distance = fitCameraDistance(1, halfHeight, halfWidth, FOV_DEG);
    this.vertices = STYLISED_LANDMARK_INDICES.map((mp) => data.landmarkVertex.get(mp)!);
  }

  /**
   * Draw `entry` into `canvas` and return its landmarks (x y per STYLISED_LANDMARK_INDICES entry,
   * image px, y down).
   */
  render(entry: Pick<DatabaseEntryPlan, 'controls' | 'head' | 'gaze' | 'camera'>): Float32Array {
    const f = this.figure;
    f.setControls(entry.controls);
    f.setHeadRotation(entry.head.pitchRad, entry.head.yawRad, entry.head.rollRad);
    f.setGaze(entry.gaze.x, entry.gaze.y);
    // Pan moves the camera and its target together, so the face slides in the frame.
    const px = entry.camera.panX * this.halfHeight;
    const py = entry.camera.panY * this.halfHeight;
    this.camera.position.set(px, py, this.distance / entry.camera.zoom);
    this.camera.lookAt(px, py, 0);
    this.camera.updateMatrixWorld();
    this.scene.updateMatrixWorld(true);
    const out = new Float32Array(2 * this.vertices.length);
    const s = this.sizePx;
    this.vertices.forEach((vertex, k) => {
      // getVertexPosition applies the morph targets and the bone transforms, as the shader does.
      f.head.getVertexPosition(vertex, this.v);
      f.head.localToWorld(this.v).project(this.camera);
      out[2 * k] = ((this.v.x + 1) / 2) * s;
      out[2 * k + 1] = ((1 - this.v.y) / 2) * s;
    });
    this.renderer.render(this.scene, this.camera);
    return out;
  }

  dispose(): void {
    this.figure.dispose();
    this.renderer.dispose();
    this.renderer.forceContextLoss();
  }
}
