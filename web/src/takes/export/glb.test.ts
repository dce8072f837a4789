// @vitest-environment node
import { describe, expect, it } from 'vitest';
import { GLTFLoader, type GLTF } from 'three/examples/jsm/loaders/GLTFLoader.js';
import type { Mesh, NumberKeyframeTrack, QuaternionKeyframeTrack, SkinnedMesh } from 'three';
import { StylisedPoser } from '../../characters/mesh/stylised/framePose';
import { FENNICK_DESIGN } from '../../characters/mesh/stylised/fennickDesign';
import { GRUMBOLD_DESIGN } from '../../characters/mesh/stylised/grumboldDesign';
import { PIP_DESIGN } from '../../characters/mesh/stylised/pipDesign';
import { createRigScratch, rigFrameAt } from '../playback';
import { CANONICAL_TRIANGLE_COUNT, CANONICAL_VERTEX_COUNT, type CanonicalFaceMesh } from '../../characters/mesh/canonicalMesh';
import { MOCHI_MORPH_TARGETS } from '../../characters/mesh/mochiGeometry';
import { makeTestTake } from '../testTake';
import { GLB_CUTOUT_MESSAGE, glbUnsupportedMessage, hasGlbWriter, takeToGlb } from './glb';

function parse(buffer: ArrayBuffer): Promise<GLTF> {
  return new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
}

/** A canonical-mesh stand-in: the test take's own face layout as "rest" and a fan of valid triangles. */
function fakeFaceMesh(): CanonicalFaceMesh {
  const positionsCm = new Float32Array(CANONICAL_VERTEX_COUNT * 3);
  for (let i = 0; i < CANONICAL_VERTEX_COUNT; i++) {
    positionsCm[3 * i] = 7 * Math.cos(i);
    positionsCm[3 * i + 1] = 9 * Math.sin(i * 0.37);
    positionsCm[3 * i + 2] = 2;
  }
  // Forehead (10) and chin (152) set the fit's scale.
  positionsCm.set([0, 9, 2], 30);
  positionsCm.set([0, -9, 2], 456);
  const triangles = new Uint16Array(CANONICAL_TRIANGLE_COUNT * 3);
  for (let t = 0; t < CANONICAL_TRIANGLE_COUNT; t++) triangles.set([t % 466, (t % 466) + 1, (t % 466) + 2], 3 * t);
  return { vertexCount: CANONICAL_VERTEX_COUNT, triangleCount: CANONICAL_TRIANGLE_COUNT, positionsCm, uvs: new Float32Array(CANONICAL_VERTEX_COUNT * 2), triangles };
}

describe('takeToGlb: Mochi', () => {
  it('parses with GLTFLoader: one keyframe per frame, every morph target, weights and head rotation that move', async () => {
    const take = makeTestTake({ frames: 60, fps: 30, character: { kind: 'mesh', id: 'mochi' } });
    const gltf = await parse(await takeToGlb(take, 'mochi'));
    expect(gltf.animations).toHaveLength(1);
    const clip = gltf.animations[0];
    expect(clip.duration).toBeCloseTo(take.frames[59].tMs / 1000, 3);

    let face: Mesh | null = null;
    gltf.scene.traverse((o) => {
      if ((o as Mesh).isMesh && (o as Mesh).morphTargetDictionary) face = o as Mesh;
    });
    expect(face).not.toBeNull();
    const dict = face!.morphTargetDictionary!;
    expect(Object.keys(dict).sort()).toEqual([...MOCHI_MORPH_TARGETS].sort());

    const weights = clip.tracks.find((t) => t.name.endsWith('.morphTargetInfluences')) as NumberKeyframeTrack;
    expect(weights.times.length).toBe(60);
    const T = MOCHI_MORPH_TARGETS.length;
    expect(weights.values.length).toBe(60 * T);
    // The jaw opens and closes every 2 s: at 0 s closed, at 1 s (frame 30) open.
    const jaw = dict.jawOpen;
    expect(weights.values[jaw]).toBeLessThan(0.05);
    expect(weights.values[30 * T + jaw]).toBeGreaterThan(0.9);
    // The performer smiles in the track's second half (joy); mirrored, the morph sides swap but both rise.
    expect(weights.values[10 * T + dict.mouthSmileLeft]).toBe(0);
    expect(weights.values[50 * T + dict.mouthSmileLeft]).toBeGreaterThan(0.5);

    const rot = clip.tracks.find((t) => t.name === 'Head.quaternion') as QuaternionKeyframeTrack;
    expect(rot.times.length).toBe(60);
    const qy = (i: number) => rot.values[i * 4 + 1];
    // Yaw peaks at 1 s (sin over 4 s): the head quaternion turns about y.
    expect(Math.abs(qy(30))).toBeGreaterThan(Math.abs(qy(0)) + 0.1);
    expect(clip.tracks.some((t) => t.name === 'EyeLeft.quaternion')).toBe(true);
  });

  it('refuses cutouts and empty takes with a message', async () => {
    await expect(takeToGlb(makeTestTake({ frames: 5 }), 'fox')).rejects.toThrow(GLB_CUTOUT_MESSAGE);
    // A mesh character without a GLB writer is told apart from a cutout, with what to do instead.
    await expect(takeToGlb(makeTestTake({ frames: 5 }), 'semantic-face')).rejects.toThrow(glbUnsupportedMessage('semantic-face'));
    expect(glbUnsupportedMessage('semantic-face')).toMatch(/export it as WebM or PNG/);
    expect(['mesh:mochi', 'mesh:face-mesh', 'mesh:pip', 'mesh:grumbold', 'mesh:fennick', 'mesh:semantic-face', 'cutout:fox'].map(hasGlbWriter)).toEqual([true, true, true, true, true, false, false]);
    await expect(takeToGlb(makeTestTake({ frames: 0 }), 'mochi')).rejects.toThrow('this take has no frames: record something first');
  });
});

describe('takeToGlb: face mesh', () => {
  it('holds the canonical topology, motion-shape morph targets and per-frame weights that reproduce the mesh', async () => {
    const take = makeTestTake({ frames: 45, fps: 30, character: { kind: 'mesh', id: 'face-mesh' }, noFaceFrames: [44] });
    const buffer = await takeToGlb(take, 'face-mesh', { loadFaceMesh: async () => fakeFaceMesh() });
    const gltf = await parse(buffer);
    let mesh: Mesh | null = null;
    gltf.scene.traverse((o) => {
      if ((o as Mesh).isMesh) mesh = o as Mesh;
    });
    const g = mesh!.geometry;
    expect(g.getAttribute('position').count).toBe(CANONICAL_VERTEX_COUNT);
    expect(g.getIndex()!.count).toBe(CANONICAL_TRIANGLE_COUNT * 3);
    const K = g.morphAttributes.position!.length;
    expect(K).toBeGreaterThan(4);
    const track = gltf.animations[0].tracks[0] as NumberKeyframeTrack;
    expect(track.times.length).toBe(45);
    expect(track.values.length).toBe(45 * K);
    // Weights change over time, and the no-face frame goes back to the rest mesh (all weights ≈ 0).
    const w = (f: number) => Array.from(track.values.slice(f * K, (f + 1) * K));
    expect(w(0)).not.toEqual(w(30));
    for (const v of w(44)) expect(Math.abs(v)).toBeLessThan(1e-3);
    const rms = (gltf.parser.json.meshes[0].extras as { motionBasisRmsError: number }).motionBasisRmsError;
    // Face height is 1.6 world units: the reconstruction is within a fraction of a millimetre-equivalent.
    expect(rms).toBeLessThan(0.01);
  });
});

describe('takeToGlb: the stylised characters', () => {
  /** The take with a perceptual retarget pose for Pip on its second half (as the tracking worker records it). */
  function retargetedTake() {
    const take = makeTestTake({ frames: 40, fps: 30, character: { kind: 'mesh', id: 'pip' } });
    const c = PIP_DESIGN.rig.controlNames.length;
    const frames = take.frames.map((f, i) =>
      i < 20 || !f.rig ? f : { ...f, rig: { ...f.rig, retarget: { characterId: 'pip', mode: 'perceptual' as const, entry: 7, label: 'surprise' as const, labelSource: 'construction' as const, controls: Array.from({ length: c }, (_, k) => (k % 3) / 4), expressionUsed: true } } },
    );
    return { ...take, frames };
  }

  it('Pip parses with GLTFLoader: a skinned head with the rig controls as morph targets, weights as the live character poses them, bones and eyes that move', async () => {
    const take = retargetedTake();
    const gltf = await parse(await takeToGlb(take, 'pip'));
    let head: SkinnedMesh | null = null;
    gltf.scene.traverse((o) => {
      if ((o as SkinnedMesh).isSkinnedMesh) head = o as SkinnedMesh;
    });
    expect(head).not.toBeNull();
    expect(head!.skeleton.bones.map((b) => b.name)).toEqual(['root', 'neck', 'head']);
    const dict = head!.morphTargetDictionary!;
    const names = PIP_DESIGN.rig.controlNames;
    expect(Object.entries(dict).sort((a, b) => a[1] - b[1]).map(([k]) => k)).toEqual([...names]);

    const clip = gltf.animations[0];
    const weights = clip.tracks.find((t) => t.name.endsWith('.morphTargetInfluences')) as NumberKeyframeTrack;
    const T = names.length;
    expect(weights.times.length).toBe(40);
    // Every frame's weights are what the live character draws (framePose.ts), the retarget pose included.
    const poser = new StylisedPoser(PIP_DESIGN);
    const scratch = createRigScratch();
    for (const i of [0, 10, 19, 20, 30, 39]) {
      const expected = poser.pose(rigFrameAt(take, i, scratch)).controls;
      for (let k = 0; k < T; k++) expect(weights.values[i * T + k], `frame ${i} ${names[k]}`).toBeCloseTo(expected[k], 5);
    }
    // On the retargeted half the pose's controls show (the blinks excepted, which follow the live eyes when untracked).
    const blinks = new Set([PIP_DESIGN.rig.roles.blinkL, PIP_DESIGN.rig.roles.blinkR]);
    const pose = take.frames[30].rig!.retarget!.controls;
    names.forEach((name, k) => {
      if (!blinks.has(name)) expect(weights.values[30 * T + k], name).toBeCloseTo(pose[k], 5);
    });
    for (const name of ['neck.quaternion', 'head.quaternion', 'EyeLeft.quaternion', 'EyeRight.quaternion', 'Pip.position', 'Pip.scale']) {
      expect(clip.tracks.some((t) => t.name === name), name).toBe(true);
    }
    const rot = clip.tracks.find((t) => t.name === 'head.quaternion') as QuaternionKeyframeTrack;
    expect(rot.times.length).toBe(40);
    // Yaw rises over the first second of the test take: the head bone turns about y.
    expect(Math.abs(rot.values[30 * 4 + 1])).toBeGreaterThan(Math.abs(rot.values[1]) + 0.05);
  });

  it('Grumbold and Fennick export too, each with its own controls', async () => {
    for (const design of [GRUMBOLD_DESIGN, FENNICK_DESIGN]) {
      const gltf = await parse(await takeToGlb(makeTestTake({ frames: 6, character: { kind: 'mesh', id: design.rig.id } }), design.rig.id));
      let dict: Record<string, number> | undefined;
      gltf.scene.traverse((o) => {
        if ((o as SkinnedMesh).isSkinnedMesh) dict = (o as SkinnedMesh).morphTargetDictionary;
      });
      expect(Object.keys(dict ?? {}).sort()).toEqual([...design.rig.controlNames].sort());
    }
  });
});

