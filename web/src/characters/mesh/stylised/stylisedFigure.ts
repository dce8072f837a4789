/**
 * A stylised character's three.js objects, apart from any stage: the skinned head mesh (morph
 * targets named after the rig's controls) on a root → neck → head skeleton, and eyeballs carried
 * by the head bone. The live character poses it from a RigFrame; an offscreen renderer (the
 * expression database) can pose it from key poses directly.
 */
import { Bone, DataTexture, Group, Mesh, MeshBasicMaterial, MeshToonMaterial, NearestFilter, RedFormat, Skeleton, SkinnedMesh, type BufferGeometry } from 'three';
import type { StylisedDesign } from './design';
import { buildEyeGeometries, buildHeadGeometry, type StylisedHeadData } from './stylisedGeometry';

/** How far head pose moves the figure; damped and clamped so the head never leaves the panel. */
export const FIGURE_POSE = {
  maxAngle: 0.9,
  /** Share of the head rotation the neck bone takes (the head bone turns the rest). */
  neckShare: 0.3,
  offsetGain: 0.6,
  maxOffset: 0.5,
  minScale: 0.85,
  maxScale: 1.2,
  gazeYaw: 0.35,
  gazePitch: 0.25,
} as const;

/** Clamp, with non-finite input at 0 (a bad pose channel must not fling the head). */
export function clampPose(v: number, limit: number): number {
  return Number.isFinite(v) ? Math.max(-limit, Math.min(limit, v)) : 0;
}

/** A four-step toon ramp (shadow, two mids, lit): flat cartoon bands under the stage's lights. */
function toonBands(): DataTexture {
  const t = new DataTexture(new Uint8Array([80, 150, 200, 240]), 4, 1, RedFormat);
  t.magFilter = NearestFilter;
  t.minFilter = NearestFilter;
  t.generateMipmaps = false;
  t.needsUpdate = true;
  return t;
}

export class StylisedFigure {
  /** Everything: position and scale it for head offset and size. */
  readonly object = new Group();
  readonly head: SkinnedMesh;
  readonly bones: { readonly root: Bone; readonly neck: Bone; readonly head: Bone };
  /** Own left, own right. */
  readonly eyes: readonly Group[];
  private readonly eyeYaw: readonly number[];
  private readonly owned: { dispose(): void }[] = [];

  constructor(design: StylisedDesign, data: StylisedHeadData) {
    const bands = toonBands();
    const toon = (color: number) => new MeshToonMaterial({ color, gradientMap: bands });
    const skin = new MeshToonMaterial({ vertexColors: true, gradientMap: bands });
    const geometry = buildHeadGeometry(data);
    const eye = buildEyeGeometries(design);
    const sclera = toon(design.eye.scleraColor);
    const iris = toon(design.eye.irisColor);
    const pupil = toon(design.eye.pupilColor);
    // Catch-lights ignore the lights so they stay crisp white.
    const glint = new MeshBasicMaterial({ color: 0xffffff });
    this.owned.push(bands, skin, geometry, sclera, iris, pupil, glint, ...Object.values<BufferGeometry>(eye));

    this.head = new SkinnedMesh(geometry, skin);
    this.head.name = `${design.rig.id}-head`;
    // Skinning and morphs move vertices past any bounding sphere computed at rest.
    this.head.frustumCulled = false;
    const root = new Bone();
    const neck = new Bone();
    const headBone = new Bone();
    root.name = 'root';
    neck.name = 'neck';
    headBone.name = 'head';
    const [rb, nb, hb] = [data.bones.root, data.bones.neck, data.bones.head];
    root.position.set(rb[0], rb[1], rb[2]);
    neck.position.set(nb[0] - rb[0], nb[1] - rb[1], nb[2] - rb[2]);
    headBone.position.set(hb[0] - nb[0], hb[1] - nb[1], hb[2] - nb[2]);
    for (const b of [root, neck, headBone]) b.rotation.order = 'YXZ';
    root.add(neck);
    neck.add(headBone);
    this.head.add(root);
    this.head.updateMatrixWorld(true);
    // Bone order = the skinIndex order of the geometry (root 0, neck 1, head 2).
    this.head.bind(new Skeleton([root, neck, headBone]));
    this.head.updateMorphTargets();
    this.bones = { root, neck, head: headBone };

    const eyes: Group[] = [];
    const yaw: number[] = [];
    data.eyeCentres.forEach((c, k) => {
      const side = k === 0 ? 1 : -1;
      const g = new Group();
      g.position.set(c[0] - hb[0], c[1] - hb[1], c[2] - hb[2]);
      g.rotation.order = 'YXZ';
      yaw.push(side * design.eye.yawRad);
      g.rotation.y = yaw[k];
      g.add(new Mesh(eye.sclera, sclera), new Mesh(eye.iris, iris), new Mesh(eye.pupil, pupil), new Mesh(eye.glint, glint));
      headBone.add(g);
      eyes.push(g);
    });
    this.eyes = eyes;
    this.eyeYaw = yaw;
    this.object.add(this.head);
    this.object.position.y = design.view.offsetY;
  }

  /** Control values (rig order) onto the morph targets. */
  setControls(values: ArrayLike<number>): void {
    const influences = this.head.morphTargetInfluences!;
    for (let i = 0; i < influences.length; i++) influences[i] = values[i] ?? 0;
  }

  /**
   * Head rotation relative to rest, radians, RigFrame conventions (pitch + = chin up, yaw + = face
   * to screen-right, roll + = counter-clockwise on screen); clamped, shared between neck and head.
   */
  setHeadRotation(pitch: number, yaw: number, roll: number): void {
    const a = FIGURE_POSE.maxAngle;
    const p = -clampPose(pitch, a);
    const y = clampPose(yaw, a);
    const r = clampPose(roll, a);
    const n = FIGURE_POSE.neckShare;
    this.bones.neck.rotation.set(n * p, n * y, n * r);
    this.bones.head.rotation.set((1 - n) * p, (1 - n) * y, (1 - n) * r);
  }

  /** Gaze in [-1, 1] (+x towards screen-right, +y up). */
  setGaze(x: number, y: number): void {
    const gx = clampPose(x, 1) * FIGURE_POSE.gazeYaw;
    const gy = clampPose(y, 1) * FIGURE_POSE.gazePitch;
    for (let i = 0; i < this.eyes.length; i++) this.eyes[i].rotation.set(-gy, this.eyeYaw[i] + gx, 0);
  }

  dispose(): void {
    // The skeleton owns the bone texture the renderer made for it.
    this.head.skeleton.dispose();
    for (const d of this.owned) d.dispose();
    this.owned.length = 0;
    this.object.removeFromParent();
  }
}
