/**
 * "Mochi": a procedural round-headed creature driven by blendshape morph targets (see
 * mochiGeometry.ts) and the rig's head pose and gaze.
 */
import { DataTexture, Group, Mesh, MeshToonMaterial, NearestFilter, RedFormat } from 'three';
import type { Character, CharacterDebugState, MountOptions, RigFrame } from '../types';
import { applyMorphMapping, blinkFromEyeOpen, createMorphMapping, type MorphMapping } from './blendshapeMorphs';
import {
  MOCHI_COLORS,
  buildMochiEyeGeometries,
  buildMochiHeadGeometry,
  mochiEyeCenter,
  mochiEyeYaw,
  mochiHeadData,
  prepareMochiHeadData,
  type MochiHeadData,
} from './mochiGeometry';
import { MeshStage, nextTask, round2 } from './meshStage';

export const MOCHI_ID = 'mochi';

/** How far head pose channels move the head group; pose is damped so the head never leaves the panel. */
const POSE = {
  /** World units per rest-face width of head offset (the head is 2 units wide). */
  offsetGain: 0.6,
  maxOffset: 0.5,
  minScale: 0.85,
  maxScale: 1.2,
  maxAngle: 0.9,
  /** Eyeball rotation at full gaze, radians. */
  gazeYaw: 0.4,
  gazePitch: 0.3,
} as const;

function clamp(v: number, lo: number, hi: number): number {
  return Number.isFinite(v) ? (v < lo ? lo : v > hi ? hi : v) : 0;
}

/** Three-step ramp for the toon shading: shadow, mid, lit (lit below 255 so pastel skin does not blow out to white under the key light). */
function toonRamp(): DataTexture {
  const tex = new DataTexture(new Uint8Array([95, 165, 215]), 3, 1, RedFormat);
  tex.minFilter = NearestFilter;
  tex.magFilter = NearestFilter;
  tex.generateMipmaps = false;
  tex.needsUpdate = true;
  return tex;
}

class MochiCharacter implements Character {
  readonly id = MOCHI_ID;
  readonly displayName = 'Mochi';
  readonly kind = 'mesh' as const;

  private stage: MeshStage | null = null;
  private head: Group | null = null;
  private face: Mesh | null = null;
  private eyes: Group[] = [];
  private mapping: MorphMapping | null = null;
  private mappingMirrored = true;
  private blinkLeft = -1;
  private blinkRight = -1;
  private jawIndex = -1;
  private readonly disposables: { dispose(): void }[] = [];
  private faceFound = false;
  /** Mounted with deferSetup and prepare() has not attached the meshes yet. */
  private setupPending = false;
  /** Bumped on every mount/dispose so a prepare() still running cannot touch a later stage. */
  private generation = 0;
  private preparing: Promise<void> | null = null;

  mount(container: HTMLElement, options: MountOptions = {}): void {
    if (this.stage) this.dispose();
    this.generation++;
    this.preparing = null;
    // Head radius 1 plus ears, the largest headScale and offset.
    this.stage = new MeshStage(container, { characterId: this.id, halfHeight: 1.45, halfWidth: 1.45 });
    this.writeAttrs(0);
    if (this.stage.webgl !== 'ok') return;
    if (options.deferSetup) {
      this.setupPending = true;
      return;
    }
    this.attach(mochiHeadData());
    this.stage.draw();
  }

  /** The deferred mount: geometry built over several tasks, shaders compiled before the first draw, then that draw. */
  prepare(): Promise<void> {
    // Concurrent callers share one run (a second would attach the meshes twice).
    if (this.setupPending) this.preparing ??= this.finishSetup();
    return this.preparing ?? Promise.resolve();
  }

  private async finishSetup(): Promise<void> {
    const stage = this.stage!;
    const generation = this.generation;
    const current = () => this.generation === generation && this.stage === stage;
    const data = await prepareMochiHeadData(nextTask);
    if (!current()) return;
    this.attach(data);
    this.setupPending = false;
    await nextTask();
    if (!current()) return;
    await stage.compile();
    if (!current()) return;
    await nextTask();
    if (!current()) return;
    // Uploads the geometry and morph textures: a task of its own, before the first frame.
    stage.draw();
  }

  /** Build the meshes over the head arrays and add them to the stage's scene. */
  private attach(data: MochiHeadData): void {
    const stage = this.stage!;
    const ramp = toonRamp();
    const skin = new MeshToonMaterial({ vertexColors: true, gradientMap: ramp });
    const sclera = new MeshToonMaterial({ color: MOCHI_COLORS.sclera, gradientMap: ramp });
    const iris = new MeshToonMaterial({ color: MOCHI_COLORS.iris, gradientMap: ramp });
    // The catch-light ignores lighting so it stays a crisp white dot.
    const highlight = new MeshToonMaterial({ color: 0xffffff, emissive: 0xffffff, gradientMap: ramp });
    const headGeometry = buildMochiHeadGeometry(data);
    const eyeGeometries = buildMochiEyeGeometries();
    this.disposables.push(ramp, skin, sclera, iris, highlight, headGeometry, eyeGeometries.sclera, eyeGeometries.iris, eyeGeometries.highlight);

    const head = new Group();
    const face = new Mesh(headGeometry, skin);
    // Mesh reads morph attribute names into morphTargetDictionary / morphTargetInfluences here.
    face.updateMorphTargets();
    head.add(face);
    for (const side of [1, -1] as const) {
      const eye = new Group();
      mochiEyeCenter(side, eye.position);
      eye.rotation.order = 'YXZ';
      eye.rotation.y = mochiEyeYaw(side);
      eye.add(new Mesh(eyeGeometries.sclera, sclera), new Mesh(eyeGeometries.iris, iris), new Mesh(eyeGeometries.highlight, highlight));
      head.add(eye);
      this.eyes.push(eye);
    }
    head.rotation.order = 'YXZ';
    stage.scene.add(head);
    this.head = head;
    this.face = face;
    const dict = face.morphTargetDictionary ?? {};
    this.mapping = createMorphMapping(dict, { mirror: this.mappingMirrored });
    this.blinkLeft = dict.eyeBlinkLeft ?? -1;
    this.blinkRight = dict.eyeBlinkRight ?? -1;
    this.jawIndex = dict.jawOpen ?? -1;
  }

  render(rig: RigFrame): void {
    const stage = this.stage;
    const head = this.head;
    const face = this.face;
    if (!stage || !head || !face || !this.mapping) return;
    const influences = face.morphTargetInfluences!;
    this.faceFound = rig.faceFound;
    if (rig.mirrored !== this.mappingMirrored) {
      // The Mirror setting changed: performer-sided blendshapes now land on the other side.
      this.mappingMirrored = rig.mirrored;
      this.mapping = createMorphMapping(face.morphTargetDictionary ?? {}, { mirror: rig.mirrored });
    }
    applyMorphMapping(this.mapping, rig.blendshapes, influences);
    if (rig.autoBlink) {
      // Auto-blink only exists in the eye-open channels. Morph "Left" is screen-right (see blendshapeMorphs.ts).
      if (this.blinkLeft >= 0) influences[this.blinkLeft] = blinkFromEyeOpen(rig.eyeOpenScreenRight);
      if (this.blinkRight >= 0) influences[this.blinkRight] = blinkFromEyeOpen(rig.eyeOpenScreenLeft);
    }

    // Yaw + turns the face to screen-right (+y rotation), pitch + raises the chin (-x rotation),
    // roll + is counter-clockwise on screen (+z rotation).
    head.rotation.set(
      -clamp(rig.headPitchRad, -POSE.maxAngle, POSE.maxAngle),
      clamp(rig.headYawRad, -POSE.maxAngle, POSE.maxAngle),
      clamp(rig.headRollRad, -POSE.maxAngle, POSE.maxAngle),
    );
    head.position.set(
      clamp(rig.headOffsetX * POSE.offsetGain, -POSE.maxOffset, POSE.maxOffset),
      clamp(rig.headOffsetY * POSE.offsetGain, -POSE.maxOffset, POSE.maxOffset),
      0,
    );
    head.scale.setScalar(clamp(rig.headScale, POSE.minScale, POSE.maxScale) || 1);
    if (!rig.faceFound) {
      // Idle breathing while the performer is away, so the character does not look frozen.
      head.position.y += 0.02 * Math.sin(rig.timestampMs / 700);
    }
    const gazeX = clamp(rig.gazeX, -1, 1);
    const gazeY = clamp(rig.gazeY, -1, 1);
    for (let i = 0; i < this.eyes.length; i++) {
      const side = i === 0 ? 1 : -1;
      this.eyes[i].rotation.set(-gazeY * POSE.gazePitch, mochiEyeYaw(side) + gazeX * POSE.gazeYaw, 0);
    }
    this.writeAttrs(this.jawIndex >= 0 ? influences[this.jawIndex] : 0);
    stage.draw();
  }

  private writeAttrs(jaw: number): void {
    const stage = this.stage;
    if (!stage) return;
    stage.setNumberAttr('jaw-open', jaw);
    stage.setAttr('face-found', this.faceFound ? 'true' : 'false');
  }

  resize(widthPx: number, heightPx: number): void {
    if (!this.stage) return;
    this.stage.resize(widthPx, heightPx);
    this.stage.draw();
  }

  debugState(): CharacterDebugState {
    const influences = this.face?.morphTargetInfluences;
    const state: Record<string, string | number> = {
      character: this.id,
      webgl: this.stage?.webgl ?? 'unavailable',
      jawOpen: round2(influences && this.jawIndex >= 0 ? influences[this.jawIndex] : 0),
      faceFound: this.faceFound ? 'true' : 'false',
    };
    if (influences && this.face?.morphTargetDictionary) {
      for (const [name, index] of Object.entries(this.face.morphTargetDictionary)) state[`morph.${name}`] = round2(influences[index]);
    }
    return state;
  }

  dispose(): void {
    this.generation++;
    this.setupPending = false;
    this.preparing = null;
    for (const d of this.disposables) d.dispose();
    this.disposables.length = 0;
    this.stage?.dispose();
    this.stage = null;
    this.head = null;
    this.face = null;
    this.eyes = [];
    this.mapping = null;
    this.faceFound = false;
  }
}

/** The Mochi character (unmounted). */
export function createMochiCharacter(): Character {
  return new MochiCharacter();
}
