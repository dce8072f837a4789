/**
 * "Face mesh": MediaPipe's canonical face topology drawn as a shaded clay mask that follows the
 * live landmarks. Geometry is one BufferGeometry whose position and normal arrays are rewritten in
 * place every frame; before the first tracked frame (or while no face is tracked) it shows the
 * canonical rest mesh so the panel is never empty.
 */
import { BufferAttribute, BufferGeometry, DoubleSide, DynamicDrawUsage, Mesh, MeshStandardMaterial } from 'three';
import type { Character, CharacterDebugState, MountOptions, RigFrame } from '../types';
import { CANONICAL_VERTEX_COUNT, loadCanonicalFaceMesh, type CanonicalFaceMesh } from './canonicalMesh';
import {
  FACE_FIT,
  computeSmoothNormals,
  createFaceMeasure,
  landmarksToWorld,
  mirroredTriangles,
  restMeshToWorld,
} from './landmarkSpace';
import { MeshStage, nextTask, round2 } from './meshStage';

export const FACE_MESH_ID = 'face-mesh';

type MeshState = 'loading' | 'ready' | 'error';

/** Options for tests and previews. */
export interface FaceMeshOptions {
  /** Override the mesh source (default: fetch /models/canonical_face_mesh.json). */
  readonly loadMesh?: () => Promise<CanonicalFaceMesh>;
}

class FaceMeshCharacter implements Character {
  readonly id = FACE_MESH_ID;
  readonly displayName = 'Face mesh';
  readonly kind = 'mesh' as const;

  private stage: MeshStage | null = null;
  private geometry: BufferGeometry | null = null;
  private material: MeshStandardMaterial | null = null;
  private positions: Float32Array | null = null;
  private normals: Float32Array | null = null;
  private indices: Uint16Array | null = null;
  private rest: Float32Array | null = null;
  private restMouth = 0;
  private showingRest = false;
  private readonly measure = createFaceMeasure();
  private meshState: MeshState = 'loading';
  private mouthOpen = 0;
  private faceFound = false;
  /** Bumped on every mount/dispose so a late mesh load cannot attach to a disposed stage. */
  private generation = 0;
  /** Mounted with deferSetup: the mesh's first draw waits for prepare(), which compiles its shaders first. */
  private deferDraw = false;
  /** Settles once the mesh has loaded (or failed to). */
  private loading: Promise<void> = Promise.resolve();

  constructor(private readonly options: FaceMeshOptions = {}) {}

  mount(container: HTMLElement, options: MountOptions = {}): void {
    if (this.stage) this.dispose();
    const generation = ++this.generation;
    this.deferDraw = options.deferSetup === true;
    // Room for the fitted face at its largest plus the head-offset margin.
    const half = (FACE_FIT.faceHeight * FACE_FIT.maxSizeFactor) / 2 + FACE_FIT.maxOffset * 0.5;
    this.stage = new MeshStage(container, { characterId: this.id, halfHeight: half, halfWidth: half * 0.85 });
    this.meshState = 'loading';
    this.writeAttrs();
    if (this.stage.webgl !== 'ok') return;
    const load = this.options.loadMesh ?? (() => loadCanonicalFaceMesh());
    this.loading = load().then(
      (mesh) => {
        if (generation === this.generation) this.attachMesh(mesh);
      },
      (err: unknown) => {
        if (generation !== this.generation || !this.stage) return;
        this.meshState = 'error';
        const text = err instanceof Error ? err.message : String(err);
        console.error(err);
        this.stage.showError(text);
        this.writeAttrs();
      },
    );
  }

  private attachMesh(mesh: CanonicalFaceMesh): void {
    const stage = this.stage!;
    const n = mesh.vertexCount;
    this.positions = new Float32Array(n * 3);
    this.normals = new Float32Array(n * 3);
    this.rest = new Float32Array(n * 3);
    this.indices = mirroredTriangles(mesh.triangles);
    this.restMouth = restMeshToWorld(mesh, this.rest, this.measure).mouthOpenRatio;
    this.positions.set(this.rest);
    computeSmoothNormals(this.positions, this.indices, this.normals);
    this.showingRest = true;
    this.mouthOpen = this.restMouth;

    const geometry = new BufferGeometry();
    const pos = new BufferAttribute(this.positions, 3);
    const nrm = new BufferAttribute(this.normals, 3);
    // Rewritten every frame: tell the driver so it can place the buffers accordingly.
    pos.setUsage(DynamicDrawUsage);
    nrm.setUsage(DynamicDrawUsage);
    geometry.setAttribute('position', pos);
    geometry.setAttribute('normal', nrm);
    geometry.setAttribute('uv', new BufferAttribute(mesh.uvs, 2));
    geometry.setIndex(new BufferAttribute(this.indices, 1));
    this.geometry = geometry;
    // Clay look: soft, slightly warm, no metal. DoubleSide so the inside of the mask shows through
    // the open mouth and eye holes instead of the page.
    this.material = new MeshStandardMaterial({ color: 0xe3c0a6, roughness: 0.55, metalness: 0, side: DoubleSide });
    const face = new Mesh(geometry, this.material);
    // The mesh moves every frame; recomputing its bounding sphere for culling costs more than drawing it.
    face.frustumCulled = false;
    stage.scene.add(face);
    this.meshState = 'ready';
    this.writeAttrs();
    if (!this.deferDraw) stage.draw();
  }

  /** The deferred mount: wait for the mesh, compile its shaders without blocking, then draw it once. */
  async prepare(): Promise<void> {
    const stage = this.stage;
    const generation = this.generation;
    if (!stage || !this.deferDraw) return;
    await this.loading;
    const current = () => generation === this.generation && this.stage === stage;
    if (!current() || this.meshState !== 'ready') return;
    await stage.compile();
    if (!current()) return;
    await nextTask();
    if (!current()) return;
    this.deferDraw = false;
    stage.draw();
  }

  render(rig: RigFrame): void {
    const stage = this.stage;
    if (!stage || stage.webgl !== 'ok') return;
    this.faceFound = rig.faceFound;
    const geometry = this.geometry;
    if (geometry && this.positions && this.normals && this.indices && this.rest) {
      const lm = rig.landmarksScreen;
      if (lm && lm.length >= CANONICAL_VERTEX_COUNT * 3) {
        landmarksToWorld(lm, rig.sourceAspect, this.positions, this.measure, CANONICAL_VERTEX_COUNT);
        this.mouthOpen = this.measure.mouthOpenRatio;
        this.showingRest = false;
        this.upload(geometry);
      } else if (!this.showingRest) {
        this.positions.set(this.rest);
        this.mouthOpen = this.restMouth;
        this.showingRest = true;
        this.upload(geometry);
      }
    }
    this.writeAttrs();
    stage.draw();
  }

  private upload(geometry: BufferGeometry): void {
    computeSmoothNormals(this.positions!, this.indices!, this.normals!);
    geometry.attributes.position.needsUpdate = true;
    geometry.attributes.normal.needsUpdate = true;
  }

  private writeAttrs(): void {
    const stage = this.stage;
    if (!stage) return;
    stage.setNumberAttr('jaw-open', this.mouthOpen);
    stage.setAttr('face-found', this.faceFound ? 'true' : 'false');
    stage.setAttr('mesh', stage.webgl === 'ok' ? this.meshState : 'unavailable');
  }

  resize(widthPx: number, heightPx: number): void {
    if (!this.stage) return;
    this.stage.resize(widthPx, heightPx);
    this.stage.draw();
  }

  debugState(): CharacterDebugState {
    const webgl = this.stage?.webgl ?? 'unavailable';
    return {
      character: this.id,
      webgl,
      jawOpen: round2(this.mouthOpen),
      faceFound: this.faceFound ? 'true' : 'false',
      mesh: webgl === 'ok' ? this.meshState : 'unavailable',
    };
  }

  dispose(): void {
    this.generation++;
    this.geometry?.dispose();
    this.material?.dispose();
    this.stage?.dispose();
    this.stage = null;
    this.geometry = null;
    this.material = null;
    this.positions = this.normals = this.rest = null;
    this.indices = null;
    this.faceFound = false;
    this.mouthOpen = 0;
  }
}

/** The face-mesh character (unmounted). */
export function createFaceMeshCharacter(options?: FaceMeshOptions): Character {
  return new FaceMeshCharacter(options);
}
