/**
 * A take as a GLB (glTF 2.0 binary) for the mesh characters, animated with one keyframe per take
 * frame (LINEAR), so DCC tools and engines replay exactly what the app showed:
 *
 * - Mochi: its head mesh with all its ARKit-named morph targets and a `weights` channel (the same
 *   influences the live character computes: blendshapeMorphs' mapping and gains, auto-blink), the
 *   head node's `rotation` (yaw/pitch/roll), `translation` (head offset) and `scale`, and each
 *   eye's `rotation` (gaze). Pose limits are the ones mochiCharacter.ts applies.
 * - Face mesh: MediaPipe's canonical topology at rest (fitted as the character fits it) and the
 *   take's per-frame meshes as K "motion shape" morph targets with their weights (motionBasis.ts);
 *   head rotation and position are part of the landmarks, so the node itself does not move.
 * - Pip, Grumbold, Fennick: stylisedGlb.ts (skinned head, rig controls as morph targets, the
 *   retarget pose a take recorded).
 * Cutouts are 2D artwork: they get a clear error instead.
 */
import { MESH_CHARACTERS } from '../../characters/mesh';
import { MOCHI_ID } from '../../characters/mesh/mochiCharacter';
import { FACE_MESH_ID } from '../../characters/mesh/faceMeshCharacter';
import { applyMorphMapping, blinkFromEyeOpen, createMorphMapping } from '../../characters/mesh/blendshapeMorphs';
import { MOCHI_COLORS, buildMochiEyeGeometries, buildMochiHeadGeometry, mochiEyeCenter, mochiEyeYaw } from '../../characters/mesh/mochiGeometry';
import { CANONICAL_VERTEX_COUNT, loadCanonicalFaceMesh, type CanonicalFaceMesh } from '../../characters/mesh/canonicalMesh';
import { computeSmoothNormals, createFaceMeasure, landmarksToWorld, mirroredTriangles, restMeshToWorld } from '../../characters/mesh/landmarkSpace';
import type { Take } from '../format';
import { createRigScratch, rigFrameAt } from '../playback';
import { Pace } from './chunks';
import { GlbBuilder, linearColor, quaternionYXZ } from './glbWriter';
import { frameTimes, material, primitive, type GeometryLike } from './glbParts';
import { STYLISED_GLB_CHARACTERS, stylisedGlb } from './stylisedGlb';
import { fitMotionBasis } from './motionBasis';

/** Characters a GLB can be made for. */
export const GLB_CHARACTERS: readonly string[] = [MOCHI_ID, FACE_MESH_ID, ...STYLISED_GLB_CHARACTERS];

export const GLB_CUTOUT_MESSAGE = 'GLB export is for mesh characters; choose Mochi, Face mesh, Pip, Grumbold or Fennick (cutouts are 2D artwork: export them as WebM or PNG).';

/** A mesh character whose GLB writer does not exist yet: what to do instead. */
export const glbUnsupportedMessage = (characterId: string) =>
  `GLB export is written for Mochi, Face mesh, Pip, Grumbold and Fennick; "${characterId}" has no GLB writer yet: export it as WebM or PNG, or choose one of those.`;

/** Whether `kind:id` (the export picker's value) has a GLB writer. */
export const hasGlbWriter = (character: string) => GLB_CHARACTERS.some((id) => character === `mesh:${id}`);

/** Motion shapes for the face mesh (more: closer to the live mesh, bigger file). */
export const FACE_MESH_SHAPES = 24;

/** Kept equal to mochiCharacter.ts's POSE (private there): the GLB must move as the app did. */
const MOCHI_POSE = { offsetGain: 0.6, maxOffset: 0.5, minScale: 0.85, maxScale: 1.2, maxAngle: 0.9, gazeYaw: 0.4, gazePitch: 0.3 } as const;

export interface GlbOptions {
  /** The canonical face mesh (default: fetched from the app's models folder). */
  readonly loadFaceMesh?: () => Promise<CanonicalFaceMesh>;
}

const clamp = (v: number, lo: number, hi: number) => (Number.isFinite(v) ? (v < lo ? lo : v > hi ? hi : v) : 0);

async function mochiGlb(take: Take, pace: Pace): Promise<ArrayBuffer> {
  const n = take.frames.length;
  const head = buildMochiHeadGeometry() as unknown as GeometryLike;
  const eyes = buildMochiEyeGeometries() as unknown as Record<'sclera' | 'iris' | 'highlight', GeometryLike>;
  try {
    const b = new GlbBuilder('Mimic take export');
    const targetNames = (head.morphAttributes.position ?? []).map((m) => m.name);
    const dict: Record<string, number> = Object.fromEntries(targetNames.map((name, i) => [name, i]));
    const T = targetNames.length;

    // Per-frame channels, computed exactly as MochiCharacter.render does.
    const weights = new Float32Array(n * T);
    const headRot = new Float32Array(n * 4);
    const headPos = new Float32Array(n * 3);
    const headScale = new Float32Array(n * 3);
    const eyeRot = [new Float32Array(n * 4), new Float32Array(n * 4)];
    const influences = new Array<number>(T).fill(0);
    const scratch = createRigScratch();
    let mapping = createMorphMapping(dict, { mirror: true });
    let mirrored = true;
    for (let i = 0; i < n; i++) {
      const rig = rigFrameAt(take, i, scratch);
      if (rig.mirrored !== mirrored) {
        mirrored = rig.mirrored;
        mapping = createMorphMapping(dict, { mirror: mirrored });
      }
      applyMorphMapping(mapping, rig.blendshapes, influences);
      if (rig.autoBlink) {
        // Morph "Left" is the character's own left = screen-right (blendshapeMorphs.ts).
        if (dict.eyeBlinkLeft !== undefined) influences[dict.eyeBlinkLeft] = blinkFromEyeOpen(rig.eyeOpenScreenRight);
        if (dict.eyeBlinkRight !== undefined) influences[dict.eyeBlinkRight] = blinkFromEyeOpen(rig.eyeOpenScreenLeft);
      }
      for (let t = 0; t < T; t++) weights[i * T + t] = influences[t];
      const a = MOCHI_POSE.maxAngle;
      quaternionYXZ(-clamp(rig.headPitchRad, -a, a), clamp(rig.headYawRad, -a, a), clamp(rig.headRollRad, -a, a), headRot, i * 4);
      headPos[i * 3] = clamp(rig.headOffsetX * MOCHI_POSE.offsetGain, -MOCHI_POSE.maxOffset, MOCHI_POSE.maxOffset);
      headPos[i * 3 + 1] = clamp(rig.headOffsetY * MOCHI_POSE.offsetGain, -MOCHI_POSE.maxOffset, MOCHI_POSE.maxOffset);
      if (!rig.faceFound) headPos[i * 3 + 1] += 0.02 * Math.sin(rig.timestampMs / 700); // idle breathing, as live
      headScale.fill(clamp(rig.headScale, MOCHI_POSE.minScale, MOCHI_POSE.maxScale) || 1, i * 3, i * 3 + 3);
      const gx = clamp(rig.gazeX, -1, 1);
      const gy = clamp(rig.gazeY, -1, 1);
      for (let e = 0; e < 2; e++) {
        const side = e === 0 ? 1 : -1;
        quaternionYXZ(-gy * MOCHI_POSE.gazePitch, mochiEyeYaw(side) + gx * MOCHI_POSE.gazeYaw, 0, eyeRot[e], i * 4);
      }
      if ((i & 15) === 15) await pace.step((0.5 * i) / n);
    }

    b.json.materials = [
      // Skin colours are per vertex (COLOR_0 multiplies the white base).
      material('Mochi skin', 0xffffff),
      material('Mochi sclera', MOCHI_COLORS.sclera),
      material('Mochi iris', MOCHI_COLORS.iris),
      material('Mochi highlight', 0xffffff, { emissiveFactor: [1, 1, 1] }),
    ];
    const faceMesh = { name: 'MochiHead', primitives: [primitive(b, head, 0, true)], weights: new Array(T).fill(0), extras: { targetNames } };
    await pace.step(0.6);
    const eyeMesh = { name: 'MochiEye', primitives: [primitive(b, eyes.sclera, 1, false), primitive(b, eyes.iris, 2, false), primitive(b, eyes.highlight, 3, false)] };
    b.json.meshes = [faceMesh, eyeMesh];
    const eyeNode = (side: 1 | -1, name: string) => {
      const c = { x: 0, y: 0, z: 0, set(x: number, y: number, z: number) { this.x = x; this.y = y; this.z = z; return this; } };
      // mochiEyeCenter only calls set(); a plain object stands in for three's Vector3.
      mochiEyeCenter(side, c as unknown as Parameters<typeof mochiEyeCenter>[1]);
      const r = new Float32Array(4);
      quaternionYXZ(0, mochiEyeYaw(side), 0, r, 0);
      return { name, mesh: 1, translation: [c.x, c.y, c.z], rotation: Array.from(r) };
    };
    b.json.nodes = [
      { name: 'Mochi', children: [1] },
      { name: 'Head', children: [2, 3, 4] },
      { name: 'Face', mesh: 0 },
      // Side +1 is the character's own left (screen-right), as in mochiCharacter.ts.
      eyeNode(1, 'EyeLeft'),
      eyeNode(-1, 'EyeRight'),
    ];
    b.json.scenes = [{ name: take.name, nodes: [0] }];
    b.json.scene = 0;
    const input = b.accessor(frameTimes(take), 'SCALAR', { minMax: true });
    const samplers = [
      { input, output: b.accessor(weights, 'SCALAR'), interpolation: 'LINEAR' },
      { input, output: b.accessor(headRot, 'VEC4'), interpolation: 'LINEAR' },
      { input, output: b.accessor(headPos, 'VEC3'), interpolation: 'LINEAR' },
      { input, output: b.accessor(headScale, 'VEC3'), interpolation: 'LINEAR' },
      { input, output: b.accessor(eyeRot[0], 'VEC4'), interpolation: 'LINEAR' },
      { input, output: b.accessor(eyeRot[1], 'VEC4'), interpolation: 'LINEAR' },
    ];
    b.json.animations = [
      {
        name: take.name,
        samplers,
        channels: [
          { sampler: 0, target: { node: 2, path: 'weights' } },
          { sampler: 1, target: { node: 1, path: 'rotation' } },
          { sampler: 2, target: { node: 1, path: 'translation' } },
          { sampler: 3, target: { node: 1, path: 'scale' } },
          { sampler: 4, target: { node: 3, path: 'rotation' } },
          { sampler: 5, target: { node: 4, path: 'rotation' } },
        ],
      },
    ];
    await pace.step(0.9);
    return b.finish();
  } finally {
    head.dispose();
    eyes.sclera.dispose();
    eyes.iris.dispose();
    eyes.highlight.dispose();
  }
}

async function faceMeshGlb(take: Take, options: GlbOptions, pace: Pace): Promise<ArrayBuffer> {
  const mesh = await (options.loadFaceMesh ?? (() => loadCanonicalFaceMesh()))();
  const V = CANONICAL_VERTEX_COUNT;
  const dims = V * 3;
  const n = take.frames.length;
  const measure = createFaceMeasure();
  const rest = new Float32Array(dims);
  restMeshToWorld(mesh, rest, measure);
  const tris = mirroredTriangles(mesh.triangles);
  const normals = new Float32Array(dims);
  computeSmoothNormals(rest, tris, normals);

  // Offsets from the rest mesh per frame; frames without landmarks show the rest mesh (as live).
  const offsets = new Float32Array(n * dims);
  const world = new Float32Array(dims);
  const scratch = createRigScratch();
  for (let i = 0; i < n; i++) {
    const rig = rigFrameAt(take, i, scratch);
    const lm = rig.landmarksScreen;
    if (lm && lm.length >= dims) {
      landmarksToWorld(lm, rig.sourceAspect, world, measure, V);
      const row = i * dims;
      for (let k = 0; k < dims; k++) offsets[row + k] = world[k] - rest[k];
    }
    if ((i & 7) === 7) await pace.step((0.1 * i) / n);
  }
  pace.phase(0.1, 0.9);
  const basis = await fitMotionBasis(offsets, n, dims, FACE_MESH_SHAPES, pace);
  pace.phase(0.9, 1);

  const b = new GlbBuilder('Mimic take export');
  b.json.materials = [{ name: 'Face clay', doubleSided: true, pbrMetallicRoughness: { baseColorFactor: linearColor(0xe3c0a6), metallicFactor: 0, roughnessFactor: 0.55 } }];
  const targets = [];
  for (let k = 0; k < basis.count; k++) {
    targets.push({ POSITION: b.accessor(basis.shapes.subarray(k * dims, (k + 1) * dims), 'VEC3', { minMax: true, target: 'vertex' }) });
  }
  const targetNames = targets.map((_, k) => `motion${String(k).padStart(2, '0')}`);
  b.json.meshes = [
    {
      name: 'FaceMesh',
      primitives: [
        {
          attributes: {
            POSITION: b.accessor(rest, 'VEC3', { minMax: true, target: 'vertex' }),
            NORMAL: b.accessor(normals, 'VEC3', { target: 'vertex' }),
            TEXCOORD_0: b.accessor(mesh.uvs, 'VEC2', { target: 'vertex' }),
          },
          indices: b.accessor(tris, 'SCALAR', { target: 'index' }),
          material: 0,
          mode: 4,
          targets,
        },
      ],
      weights: new Array(basis.count).fill(0),
      extras: { targetNames, motionBasisRmsError: basis.rmsError },
    },
  ];
  b.json.nodes = [{ name: 'FaceMesh', mesh: 0 }];
  b.json.scenes = [{ name: take.name, nodes: [0] }];
  b.json.scene = 0;
  const input = b.accessor(frameTimes(take), 'SCALAR', { minMax: true });
  b.json.animations = [
    {
      name: take.name,
      samplers: [{ input, output: b.accessor(basis.weights, 'SCALAR'), interpolation: 'LINEAR' }],
      channels: [{ sampler: 0, target: { node: 0, path: 'weights' } }],
    },
  ];
  return b.finish();
}

/** The GLB bytes of `take` on mesh character `characterId`. Throws a user-facing message for cutouts and unknown ids. */
export async function takeToGlb(take: Take, characterId: string, options: GlbOptions = {}, pace: Pace = new Pace()): Promise<ArrayBuffer> {
  if (take.frames.length === 0) throw new Error('this take has no frames: record something first');
  if (characterId === MOCHI_ID) return mochiGlb(take, pace);
  if (characterId === FACE_MESH_ID) return faceMeshGlb(take, options, pace);
  if (STYLISED_GLB_CHARACTERS.includes(characterId)) return stylisedGlb(take, characterId, pace);
  throw new Error(MESH_CHARACTERS.some((c) => c.id === characterId) ? glbUnsupportedMessage(characterId) : GLB_CUTOUT_MESSAGE);
}
