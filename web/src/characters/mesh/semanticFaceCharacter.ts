/**
 * "Semantic face": the seed-003 face model decoded every frame onto MediaPipe's topology (468
 * vertices, the 898 triangles of vae.json) — the identity code from the identity panel, the
 * expression code from the live landmarks (landmark model) or from the 52 blendweight sliders
 * (expression encoder). Decoding runs in the face-model worker; the character draws when a
 * decoded face comes back, so a frame is drawn once. Head rotation comes from the rig.
 * Without the model files it says so on its canvas and in its debugState.
 */
import { BufferAttribute, BufferGeometry, DoubleSide, DynamicDrawUsage, Mesh, MeshStandardMaterial } from 'three';
import { sharedFaceModel, type DecodedFace, type FaceModelClient, type FaceModelStatus } from '../../faceModel/client';
import { effectiveIdentity, semanticFaceControls, type ControlsStore, type SemanticFaceControls } from '../../faceModel/controls';
import type { ExpressionSource, FaceModelInfo } from '../../faceModel/protocol';
import type { Character, CharacterDebugState, RigFrame } from '../types';
import { BLENDSHAPE_NAMES } from '../../geometry/blendshapes';
import { FACE_FIT, computeSmoothNormals, mirroredTriangles } from './landmarkSpace';
import { MeshStage, round2 } from './meshStage';
import { canonicalToWorld, displayFit, faceMetrics, vertexHash, type DisplayFit, type FaceMetrics } from './semanticFaceGeometry';

export const SEMANTIC_FACE_ID = 'semantic-face';

type MeshState = 'loading' | 'ready' | 'missing';
/** Largest head rotation shown, radians (beyond it the mask would turn its open back to the camera). */
const MAX_ANGLE = 0.7;

export interface SemanticFaceOptions {
  /** Default: the page's shared face-model worker and controls. */
  readonly client?: FaceModelClient;
  readonly controls?: ControlsStore;
}

const clamp = (v: number, lo: number, hi: number) => (v < lo ? lo : v > hi ? hi : v);

class SemanticFaceCharacter implements Character {
  readonly id = SEMANTIC_FACE_ID;
  readonly displayName = 'Semantic face';
  readonly kind = 'mesh' as const;

  private stage: MeshStage | null = null;
  private geometry: BufferGeometry | null = null;
  private material: MeshStandardMaterial | null = null;
  private mesh: Mesh | null = null;
  private positions: Float32Array | null = null;
  private normals: Float32Array | null = null;
  private frontIndices: Uint16Array | null = null;
  private mirroredIndices: Uint16Array | null = null;
  private fit: DisplayFit | null = null;
  private info: FaceModelInfo | null = null;
  private meshState: MeshState = 'loading';
  private modelMessage = 'loading';
  private mirrored = true;
  private faceFound = false;
  private controls: SemanticFaceControls;
  private readonly unsubscribe: (() => void)[] = [];
  private lastVertices: Float32Array | null = null;
  /** The live face's last expression code: an identity change re-decodes it even when no frame comes. */
  private lastLiveCode: Float32Array | null = null;
  private readonly metrics: FaceMetrics = { jawOpen: 0, lipGapMm: 0, widthCm: 0, heightCm: 0 };
  private hash = '';
  private decoded = 0;
  private lastTimings: DecodedFace['timings'] | null = null;
  private expressionFrom: 'landmarks' | 'blendshapes' | 'sliders' = 'landmarks';
  private readonly onFace = (f: DecodedFace) => this.showFace(f, null);
  /** Timestamp of the rig frame whose landmarks the face on screen was decoded from (data-rig-ms). */
  private shownRigMs: number | null = null;
  private readonly client: FaceModelClient;
  private readonly store: ControlsStore;

  constructor(options: SemanticFaceOptions = {}) {
    this.client = options.client ?? sharedFaceModel();
    this.store = options.controls ?? semanticFaceControls;
    this.controls = this.store.get();
  }

  mount(container: HTMLElement): void {
    if (this.stage) this.dispose();
    const half = (FACE_FIT.faceHeight * FACE_FIT.maxSizeFactor) / 2;
    this.stage = new MeshStage(container, { characterId: this.id, halfHeight: half, halfWidth: half * 0.85 });
    this.meshState = 'loading';
    this.writeAttrs();
    if (this.stage.webgl !== 'ok') return;
    this.unsubscribe.push(this.client.onStatus((s) => this.onStatus(s)));
    this.unsubscribe.push(this.store.subscribe((c) => this.onControls(c)));
    void this.client.start();
  }

  private onStatus(s: FaceModelStatus): void {
    if (!this.stage) return;
    if (s.kind === 'ready' && !this.info) {
      this.attach(s.info);
    } else if (s.kind === 'unavailable' && this.meshState !== 'missing') {
      this.meshState = 'missing';
      this.modelMessage = s.message;
      // Said on the canvas; no console error: a missing optional model is a state, not a crash.
      this.stage.showError(s.message);
      this.writeAttrs();
    }
  }

  private attach(info: FaceModelInfo): void {
    const stage = this.stage!;
    if (!info.triangles) {
      this.meshState = 'missing';
      this.modelMessage = 'Semantic face model unavailable: its vae.json has no triangles; export it again with python -m training.vae.export';
      stage.showError(this.modelMessage);
      this.writeAttrs();
      return;
    }
    this.info = info;
    const n = info.nVertices;
    this.fit = displayFit(info.reference);
    this.positions = new Float32Array(n * 3);
    this.normals = new Float32Array(n * 3);
    this.frontIndices = Uint16Array.from(info.triangles);
    this.mirroredIndices = mirroredTriangles(info.triangles);
    const geometry = new BufferGeometry();
    const pos = new BufferAttribute(this.positions, 3);
    const nrm = new BufferAttribute(this.normals, 3);
    pos.setUsage(DynamicDrawUsage);
    nrm.setUsage(DynamicDrawUsage);
    geometry.setAttribute('position', pos);
    geometry.setAttribute('normal', nrm);
    geometry.setIndex(new BufferAttribute(this.mirrored ? this.mirroredIndices : this.frontIndices, 1));
    this.geometry = geometry;
    // Skin: warm, soft, a touch of sheen; DoubleSide so the mouth and eye holes show the inside.
    this.material = new MeshStandardMaterial({ color: 0xe8b49a, roughness: 0.48, metalness: 0, side: DoubleSide, emissive: 0x2a0f08, emissiveIntensity: 0.25 });
    this.mesh = new Mesh(geometry, this.material);
    this.mesh.rotation.order = 'YXZ';
    this.mesh.frustumCulled = false;
    stage.scene.add(this.mesh);
    this.meshState = 'ready';
    this.modelMessage = `ready (${info.preset}: ${info.nId}-number identity, ${info.nExp}-number expression${info.hasLandmarkModel ? '' : ', no landmark model'})`;
    this.showVertices(info.reference);
    this.onControls(this.controls);
  }

  private onControls(c: SemanticFaceControls): void {
    const prev = this.controls;
    this.controls = c;
    const info = this.info;
    if (!info) return;
    this.client.setIdentity(effectiveIdentity(c, info.nId));
    // Sliders (or a live face that is not tracked yet) redraw now; a tracked face redraws with its next frame.
    if (c.drive === 'sliders') {
      this.expressionFrom = 'sliders';
      // Sliders show the face front on; the live head pose comes back with the live face.
      this.mesh?.rotation.set(0, 0, 0);
      this.client.offerLive({ kind: 'weights', weights: c.weights.slice() }, this.onFace);
    } else if (this.lastLiveCode && prev.drive === 'live') {
      this.client.offerLive({ kind: 'code', zExp: this.lastLiveCode.slice() }, this.onFace);
    } else {
      // Live, but no face decoded yet (or just back from the sliders): the identity at rest until one is.
      this.lastLiveCode = null;
      this.expressionFrom = info.hasLandmarkModel ? 'landmarks' : 'blendshapes';
      this.client.offerLive({ kind: 'weights', weights: new Float32Array(BLENDSHAPE_NAMES.length) }, this.onFace);
    }
  }

  render(rig: RigFrame): void {
    const stage = this.stage;
    if (!stage || stage.webgl !== 'ok') return;
    this.faceFound = rig.faceFound;
    if (rig.mirrored !== this.mirrored) this.setMirrored(rig.mirrored);
    const info = this.info;
    if (!info || this.controls.drive !== 'live') {
      this.writeAttrs();
      return;
    }
    const mesh = this.mesh;
    if (mesh && rig.faceFound) {
      mesh.rotation.set(-clamp(rig.headPitchRad, -MAX_ANGLE, MAX_ANGLE), clamp(rig.headYawRad, -MAX_ANGLE, MAX_ANGLE), clamp(rig.headRollRad, -MAX_ANGLE, MAX_ANGLE));
    }
    const lm = rig.landmarksScreen;
    if (!rig.faceFound || !lm) return this.writeAttrs();
    let source: ExpressionSource;
    if (info.hasLandmarkModel) {
      this.expressionFrom = 'landmarks';
      // A copy: it is transferred to the worker, and the rig frame is not ours.
      source = { kind: 'landmarks', landmarks: lm.slice(0, info.nVertices * 3), aspect: rig.sourceAspect, mirrored: rig.mirrored };
    } else {
      // An export without the landmark model still follows the face, through the blendshapes.
      this.expressionFrom = 'blendshapes';
      source = { kind: 'weights', weights: Float32Array.from(BLENDSHAPE_NAMES, (n) => rig.blendshapes[n]) };
    }
    // The decode is asynchronous and skips frames when busy: remember which frame each face came from.
    const rigMs = rig.timestampMs;
    this.client.offerLive(source, (f) => this.showFace(f, rigMs));
  }

  private setMirrored(mirrored: boolean): void {
    this.mirrored = mirrored;
    if (this.geometry && this.frontIndices && this.mirroredIndices) {
      this.geometry.setIndex(new BufferAttribute(mirrored ? this.mirroredIndices : this.frontIndices, 1));
      if (this.lastVertices) this.showVertices(this.lastVertices);
    }
  }

  private showFace(f: DecodedFace, rigMs: number | null): void {
    if (!this.stage || !this.info) return;
    this.decoded++;
    this.pendingRigMs = rigMs;
    this.lastTimings = f.timings;
    if (this.controls.drive === 'live' && this.expressionFrom !== 'sliders') this.lastLiveCode = f.zExp;
    // Drawn in the next animation frame with the page's other drawing, once even if two faces land in it.
    const first = this.pendingFace === null;
    this.pendingFace = f.vertices;
    if (first) this.raf = requestAnimationFrame(this.drawPending);
  }

  private pendingFace: Float32Array | null = null;
  private pendingRigMs: number | null = null;
  private raf = 0;
  private readonly drawPending = () => {
    const v = this.pendingFace;
    this.pendingFace = null;
    if (!v) return;
    this.shownRigMs = this.pendingRigMs;
    this.showVertices(v);
  };

  private showVertices(v: Float32Array): void {
    const stage = this.stage;
    if (!stage || !this.positions || !this.normals || !this.geometry || !this.fit) return;
    this.lastVertices = v;
    canonicalToWorld(v, this.fit, this.mirrored, this.positions);
    const idx = this.mirrored ? this.mirroredIndices! : this.frontIndices!;
    computeSmoothNormals(this.positions, idx, this.normals);
    this.geometry.attributes.position.needsUpdate = true;
    this.geometry.attributes.normal.needsUpdate = true;
    faceMetrics(v, this.metrics);
    this.hash = vertexHash(v);
    this.writeAttrs();
    stage.draw();
  }

  private writeAttrs(): void {
    const stage = this.stage;
    if (!stage) return;
    stage.setNumberAttr('jaw-open', this.metrics.jawOpen);
    stage.setNumberAttr('lip-gap-mm', this.metrics.lipGapMm);
    stage.setAttr('rig-ms', this.shownRigMs === null ? '' : String(this.shownRigMs));
    stage.setNumberAttr('width-cm', this.metrics.widthCm);
    stage.setNumberAttr('height-cm', this.metrics.heightCm);
    stage.setAttr('vertex-hash', this.hash);
    stage.setAttr('face-found', this.faceFound ? 'true' : 'false');
    stage.setAttr('mesh', stage.webgl === 'ok' ? this.meshState : 'unavailable');
    stage.setAttr('drive', this.controls.drive);
    stage.setAttr('expression-from', this.expressionFrom);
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
      mesh: webgl === 'ok' ? this.meshState : 'unavailable',
      model: this.modelMessage,
      drive: this.controls.drive,
      expressionFrom: this.expressionFrom,
      faceFound: this.faceFound ? 'true' : 'false',
      jawOpen: round2(this.metrics.jawOpen),
      lipGapMm: round2(this.metrics.lipGapMm),
      widthCm: round2(this.metrics.widthCm),
      heightCm: round2(this.metrics.heightCm),
      vertexHash: this.hash,
      decodedFrames: this.decoded,
      decodeMs: this.lastTimings ? round2(this.lastTimings.totalMs) : 0,
    };
  }

  dispose(): void {
    for (const u of this.unsubscribe.splice(0)) u();
    cancelAnimationFrame(this.raf);
    this.pendingFace = null;
    this.geometry?.dispose();
    this.material?.dispose();
    this.stage?.dispose();
    this.stage = null;
    this.geometry = null;
    this.material = null;
    this.mesh = null;
    this.positions = this.normals = null;
    this.info = null;
    this.lastVertices = null;
    this.lastLiveCode = null;
    this.faceFound = false;
  }
}

/** The semantic face character (unmounted). */
export function createSemanticFaceCharacter(options?: SemanticFaceOptions): Character {
  return new SemanticFaceCharacter(options);
}
