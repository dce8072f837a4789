/**
 * A small three.js view of one canonical-frame face mesh (the demos' side-by-side views): the mesh
 * stage's camera and lights, the semantic face's display fit, and optional per-vertex heat
 * (0 = skin, 1 = red) to show where two models disagree. Draws only when given a new mesh.
 */
import { BufferAttribute, BufferGeometry, DoubleSide, Mesh, MeshStandardMaterial } from 'three';
import { FACE_FIT, computeSmoothNormals, mirroredTriangles } from './landmarkSpace';
import { MeshStage } from './meshStage';
import { canonicalToWorld, displayFit, type DisplayFit } from './semanticFaceGeometry';

const SKIN = [0.91, 0.71, 0.6] as const;
const HOT = [0.95, 0.15, 0.1] as const;

export class FacePreview {
  private readonly stage: MeshStage;
  private readonly geometry = new BufferGeometry();
  private readonly material = new MeshStandardMaterial({ vertexColors: true, roughness: 0.5, metalness: 0, side: DoubleSide });
  private readonly positions: Float32Array;
  private readonly normals: Float32Array;
  private readonly colors: Float32Array;
  private readonly indices: Uint16Array;
  private readonly fit: DisplayFit;

  /** `reference` (cm) fixes the fit, so the views of two models share one scale. */
  constructor(container: HTMLElement, id: string, reference: Float32Array, triangles: Uint16Array) {
    const half = (FACE_FIT.faceHeight * 1.25) / 2;
    this.stage = new MeshStage(container, { characterId: id, halfHeight: half, halfWidth: half * 0.85 });
    this.stage.root.dataset.testid = `face-preview-${id}`;
    const n = reference.length;
    this.positions = new Float32Array(n);
    this.normals = new Float32Array(n);
    this.colors = new Float32Array(n);
    this.indices = mirroredTriangles(triangles);
    this.fit = displayFit(reference);
    this.geometry.setAttribute('position', new BufferAttribute(this.positions, 3));
    this.geometry.setAttribute('normal', new BufferAttribute(this.normals, 3));
    this.geometry.setAttribute('color', new BufferAttribute(this.colors, 3));
    this.geometry.setIndex(new BufferAttribute(this.indices, 1));
    const mesh = new Mesh(this.geometry, this.material);
    mesh.frustumCulled = false;
    this.stage.scene.add(mesh);
    this.show(reference, null);
  }

  get webgl() {
    return this.stage.webgl;
  }

  /** Show `vertices` (cm, canonical frame), mirrored like the characters; `heat` per vertex in [0, 1] or none. */
  show(vertices: Float32Array, heat: Float32Array | null): void {
    canonicalToWorld(vertices, this.fit, true, this.positions);
    computeSmoothNormals(this.positions, this.indices, this.normals);
    for (let i = 0; i < this.colors.length / 3; i++) {
      const h = heat ? Math.min(1, Math.max(0, heat[i])) : 0;
      for (let c = 0; c < 3; c++) this.colors[3 * i + c] = SKIN[c] + (HOT[c] - SKIN[c]) * h;
    }
    this.geometry.attributes.position.needsUpdate = true;
    this.geometry.attributes.normal.needsUpdate = true;
    this.geometry.attributes.color.needsUpdate = true;
    this.stage.setAttr('shown', String(Number(this.stage.root.dataset.shown ?? '0') + 1));
    this.stage.draw();
  }

  resize(w: number, h: number): void {
    this.stage.resize(w, h);
    this.stage.draw();
  }

  dispose(): void {
    this.geometry.dispose();
    this.material.dispose();
    this.stage.dispose();
  }
}
