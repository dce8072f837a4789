/**
 * A take as a GLB for the stylised characters (Pip, Grumbold, Fennick), animated with one keyframe
 * per take frame (LINEAR), posed exactly as the live character poses it (characters/mesh/stylised/
 * framePose.ts): the head mesh with its rig controls as named morph targets and a `weights`
 * channel — the geometric mapping, or the take's retarget pose (seed 001: perceptual, or blended
 * with the live jaw, lids and gaze) — skinned to the same root → neck → head skeleton, the neck and
 * head bones' rotations (head pose, shared as live), each eye's rotation (gaze) and the figure's
 * translation and scale (head offset and size).
 */
import { STYLISED_DESIGNS } from '../../characters/mesh/stylised/stylisedCharacter';
import { StylisedPoser, eyeRotation, headBoneRotations } from '../../characters/mesh/stylised/framePose';
import { buildEyeGeometries, buildHeadGeometry, headData } from '../../characters/mesh/stylised/stylisedGeometry';
import type { Take } from '../format';
import { createRigScratch, rigFrameAt } from '../playback';
import type { Pace } from './chunks';
import { frameTimes, material, primitive, type GeometryLike } from './glbParts';
import { GlbBuilder, quaternionYXZ } from './glbWriter';

/** The stylised characters a GLB can be made for. */
export const STYLISED_GLB_CHARACTERS: readonly string[] = STYLISED_DESIGNS.map((d) => d.rig.id);

/** Node indices of the scene the writer lays out (the animation's channels name them). */
const NODE = { figure: 0, head: 1, root: 2, neck: 3, headBone: 4, eyeLeft: 5, eyeRight: 6 } as const;

/** Column-major 4×4 inverse bind matrices of bones at rest positions `p` (translation only: the rest skeleton is unrotated). */
function inverseBindMatrices(positions: readonly (readonly number[])[]): Float32Array {
  const out = new Float32Array(16 * positions.length);
  positions.forEach((p, k) => {
    out.set([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -p[0], -p[1], -p[2], 1], 16 * k);
  });
  return out;
}

const minus = (a: readonly number[], b: readonly number[]): [number, number, number] => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];

export async function stylisedGlb(take: Take, characterId: string, pace: Pace): Promise<ArrayBuffer> {
  const design = STYLISED_DESIGNS.find((d) => d.rig.id === characterId);
  if (!design) throw new Error(`"${characterId}" is not a stylised character`);
  const data = headData(design);
  const head = buildHeadGeometry(data) as unknown as GeometryLike;
  const eye = buildEyeGeometries(design) as unknown as Record<'sclera' | 'iris' | 'pupil' | 'glint', GeometryLike>;
  try {
    const n = take.frames.length;
    const names = design.rig.controlNames;
    const T = names.length;
    const weights = new Float32Array(n * T);
    const neckRot = new Float32Array(n * 4);
    const headRot = new Float32Array(n * 4);
    const eyeRot = [new Float32Array(n * 4), new Float32Array(n * 4)];
    const figurePos = new Float32Array(n * 3);
    const figureScale = new Float32Array(n * 3);
    // Own left (screen-right) first, as stylisedFigure.ts orders the eyes.
    const eyeYaw = [design.eye.yawRad, -design.eye.yawRad];
    const poser = new StylisedPoser(design);
    const scratch = createRigScratch();
    for (let i = 0; i < n; i++) {
      const rig = rigFrameAt(take, i, scratch);
      const p = poser.pose(rig);
      weights.set(p.controls, i * T);
      const bones = headBoneRotations(rig.headPitchRad, rig.headYawRad, rig.headRollRad);
      quaternionYXZ(bones.neck[0], bones.neck[1], bones.neck[2], neckRot, i * 4);
      quaternionYXZ(bones.head[0], bones.head[1], bones.head[2], headRot, i * 4);
      for (let e = 0; e < 2; e++) {
        const [x, y, z] = eyeRotation(p.gazeX, p.gazeY, eyeYaw[e]);
        quaternionYXZ(x, y, z, eyeRot[e], i * 4);
      }
      figurePos.set([p.x, p.y, 0], i * 3);
      figureScale.fill(p.scale, i * 3, i * 3 + 3);
      if ((i & 15) === 15) await pace.step((0.5 * i) / n);
    }

    const b = new GlbBuilder('Mimic take export');
    b.json.materials = [
      // Skin colours are per vertex (COLOR_0 multiplies the white base).
      material(`${design.rig.displayName} skin`, 0xffffff),
      material(`${design.rig.displayName} sclera`, design.eye.scleraColor),
      material(`${design.rig.displayName} iris`, design.eye.irisColor),
      material(`${design.rig.displayName} pupil`, design.eye.pupilColor),
      material(`${design.rig.displayName} catch-light`, 0xffffff, { emissiveFactor: [1, 1, 1] }),
    ];
    const headMesh = { name: `${design.rig.id}-head`, primitives: [primitive(b, head, 0, true, true)], weights: new Array(T).fill(0), extras: { targetNames: [...names] } };
    await pace.step(0.6);
    const eyeMesh = { name: `${design.rig.id}-eye`, primitives: [primitive(b, eye.sclera, 1, false), primitive(b, eye.iris, 2, false), primitive(b, eye.pupil, 3, false), primitive(b, eye.glint, 4, false)] };
    b.json.meshes = [headMesh, eyeMesh];
    const { root: rb, neck: nb, head: hb } = data.bones;
    const restEye = (k: number) => {
      const q = new Float32Array(4);
      quaternionYXZ(0, eyeYaw[k], 0, q, 0);
      return { mesh: 1, translation: minus(data.eyeCentres[k], hb), rotation: Array.from(q) };
    };
    b.json.nodes = [
      { name: design.rig.displayName, translation: [0, design.view.offsetY, 0], children: [NODE.head, NODE.root] },
      { name: `${design.rig.id}-head`, mesh: 0, skin: 0 },
      { name: 'root', translation: [...rb], children: [NODE.neck] },
      { name: 'neck', translation: minus(nb, rb), children: [NODE.headBone] },
      { name: 'head', translation: minus(hb, nb), children: [NODE.eyeLeft, NODE.eyeRight] },
      { name: 'EyeLeft', ...restEye(0) },
      { name: 'EyeRight', ...restEye(1) },
    ];
    // Bone order = the geometry's skinIndex order (root 0, neck 1, head 2); bound at rest in the figure's space.
    b.json.skins = [{ joints: [NODE.root, NODE.neck, NODE.headBone], skeleton: NODE.root, inverseBindMatrices: b.accessor(inverseBindMatrices([rb, nb, hb]), 'MAT4') }];
    b.json.scenes = [{ name: take.name, nodes: [NODE.figure] }];
    b.json.scene = 0;
    const input = b.accessor(frameTimes(take), 'SCALAR', { minMax: true });
    const sampler = (output: Float32Array, type: 'SCALAR' | 'VEC3' | 'VEC4') => ({ input, output: b.accessor(output, type), interpolation: 'LINEAR' });
    b.json.animations = [
      {
        name: take.name,
        samplers: [sampler(weights, 'SCALAR'), sampler(neckRot, 'VEC4'), sampler(headRot, 'VEC4'), sampler(eyeRot[0], 'VEC4'), sampler(eyeRot[1], 'VEC4'), sampler(figurePos, 'VEC3'), sampler(figureScale, 'VEC3')],
        channels: [
          { sampler: 0, target: { node: NODE.head, path: 'weights' } },
          { sampler: 1, target: { node: NODE.neck, path: 'rotation' } },
          { sampler: 2, target: { node: NODE.headBone, path: 'rotation' } },
          { sampler: 3, target: { node: NODE.eyeLeft, path: 'rotation' } },
          { sampler: 4, target: { node: NODE.eyeRight, path: 'rotation' } },
          { sampler: 5, target: { node: NODE.figure, path: 'translation' } },
          { sampler: 6, target: { node: NODE.figure, path: 'scale' } },
        ],
      },
    ];
    await pace.step(0.9);
    return b.finish();
  } finally {
    head.dispose();
    for (const g of Object.values(eye)) g.dispose();
  }
}
