/**
 * A stylised character's three.js objects, apart from any stage: the skinned head mesh (morph
 * targets named after the rig's controls) on a root → neck → head skeleton, and eyeballs carried
 * by the head bone. The live character poses it from a RigFrame; an offscreen renderer (the
 * expression database) can pose it from key poses directly.
 */
import { Bone, DataTexture, Group, Mesh, MeshBasicMaterial, MeshToonMaterial, NearestFilter, RedFormat, Skeleton, SkinnedMesh, type BufferGeometry } from 'three';
import type { StylisedDesign } from './design';
import { eyeRotation, headBoneRotations } from './framePose';
import { buildEyeGeometries, buildHeadGeometry, type StylisedHeadData } from './stylisedGeometry';

export { FIGURE_POSE, clampPose } from './framePose';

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
    const { neck, head } = headBoneRotations(pitch, yaw, roll);
    this.bones.neck.rotation.set(neck[0], neck[1], neck[2]);
    this.bones.head.rotation.set(head[0], head[1], head[2]);
  }

  /** Gaze in [-1, 1] (+x towards screen-right, +y up). */
  setGaze(x: number, y: number): void {
    for (let i = 0; i < this.eyes.length; i++) {
      const [ex, ey, ez] = eyeRotation(x, y, this.eyeYaw[i]);
      this.eyes[i].rotation.set(ex, ey, ez);
    }
  }

  dispose(): void {
    // The skeleton owns the bone texture the renderer made for it.
    this.head.skeleton.dispose();
    for (const d of this.owned) d.dispose();
    this.owned.length = 0;
    this.object.removeFromParent();
  }
}
