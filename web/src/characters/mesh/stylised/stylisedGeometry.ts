/**
 * A stylised character's head, built once per page from its design: the vertex arrays (faceParts),
 * one relative morph target per rig control (faceMorphs), skin weights to a root → neck → head
 * skeleton, and a fixed vertex per named landmark. Then the three.js side: a skinned, morphing
 * BufferGeometry, the bones, and the eyeball geometry.
 */
import { BufferAttribute, BufferGeometry, Float32BufferAttribute, SphereGeometry, Uint16BufferAttribute } from 'three';
import type { StylisedDesign } from './design';
import { BROW_COLS, BROW_ROWS_V, FaceBuilder, LID_COLS, LID_OPEN_COLS, LID_ROWS_T, LID_WRAP_COLS, LIP_ROWS_V, MOUTH_COLS, Part } from './faceParts';
import { MorphPass } from './faceMorphs';
import { STYLISED_LANDMARK_ANCHORS, STYLISED_LANDMARK_INDICES, type LandmarkAnchor } from './landmarks';

/** A head's built arrays: computed once per page (headData) and never written after. */
export interface StylisedHeadData {
  readonly id: string;
  readonly position: Float32Array;
  readonly normal: Float32Array;
  readonly color: Float32Array;
  readonly skinIndex: Uint16Array;
  readonly skinWeight: Float32Array;
  readonly index: Uint16Array | Uint32Array;
  /** One relative delta array per rig control, in the rig's control order. */
  readonly morphs: readonly Float32Array[];
  readonly morphNames: readonly string[];
  /** The vertex of each stylised landmark, by MediaPipe index (landmarks.ts). */
  readonly landmarkVertex: ReadonlyMap<number, number>;
  /** Rest positions of the bones in head space. */
  readonly bones: { readonly root: readonly number[]; readonly neck: readonly number[]; readonly head: readonly number[] };
  /** Eyeball centres (own left, own right) in head space. */
  readonly eyeCentres: readonly (readonly number[])[];
}

/** The vertex a landmark anchor names (a fixed index into the head arrays). */
function anchorVertex(b: FaceBuilder, a: LandmarkAnchor): number {
  const rowLength = (cols: number) => cols + 1;
  switch (a.part) {
    case 'lid': {
      // `along` 0 … 8 runs from the inner corner; the inner corner of the own-left eye is at −azimuth.
      const k = LID_WRAP_COLS + LID_OPEN_COLS / 2 + a.side * (2 * a.along - LID_OPEN_COLS / 2);
      const start = b.start(a.lid === 'upper' ? Part.UpperLid : Part.LowerLid, a.side);
      return start + (LID_ROWS_T.length - 1) * rowLength(LID_COLS) + k;
    }
    case 'brow':
      return b.start(Part.Brow, a.side) + (BROW_ROWS_V.length - 1) * rowLength(BROW_COLS) + Math.round(a.along * BROW_COLS);
    case 'lip': {
      const row = a.edge === 'inner' ? 0 : LIP_ROWS_V.length - 1;
      return b.start(a.lip === 'upper' ? Part.UpperLip : Part.LowerLip) + row * rowLength(MOUTH_COLS) + MOUTH_COLS / 2;
    }
    case 'mouthCorner':
      return b.start(Part.UpperLip) + (a.side > 0 ? MOUTH_COLS : 0);
    case 'nose': {
      // The blob vertex pointing closest to the nose's underside, or to its side for a wing.
      const want = a.at === 'bottom' ? [0, -0.8, 0.6] : [(a.side ?? 1) * 0.95, -0.3, 0.1];
      return nearest(b, Part.Nose, (i) => -(b.pa[i] * want[0] + b.pb[i] * want[1] + blobDz(b, i) * want[2]));
    }
    case 'bridge': {
      // The top of the nose: the skin on the centre line level with the top of the eyes.
      const { eye } = b.design;
      const y = eye.y + 0.6 * eye.radius;
      return nearest(b, Part.Skin, (i) => (b.pos[3 * i + 2] > 0 ? Math.hypot(b.pos[3 * i], b.pos[3 * i + 1] - y) : Infinity));
    }
  }
}

/** z of a blob vertex's unit direction (pa, pb hold its x and y). */
function blobDz(b: FaceBuilder, i: number): number {
  return Math.sqrt(Math.max(0, 1 - b.pa[i] ** 2 - b.pb[i] ** 2)) * Math.sign(b.pos[3 * i + 2] - b.noseCentre()[2] || 1);
}

function nearest(b: FaceBuilder, part: number, cost: (i: number) => number): number {
  let best = -1;
  let bestCost = Infinity;
  for (let i = 0; i < b.count; i++) {
    if (b.part[i] !== part) continue;
    const c = cost(i);
    if (c < bestCost) {
      bestCost = c;
      best = i;
    }
  }
  return best;
}

/**
 * The head build as steps: one per part and one per control (a few ms each), so a caller that
 * must stay responsive can hand the thread back between them.
 */
export function* headDataSteps(design: StylisedDesign): Generator<void, StylisedHeadData, void> {
  const b = new FaceBuilder(design);
  for (const add of [() => b.skin(), () => b.neck(), () => b.nose(), () => b.ears(), () => b.lids(), () => b.brows(), () => b.mouthParts(), () => b.blush()]) {
    add();
    yield;
  }
  const morphs: Float32Array[] = [];
  for (const name of design.rig.controlNames) {
    morphs.push(new MorphPass(b).apply(design.morphs[name]));
    yield;
  }
  const landmarkVertex = new Map<number, number>();
  for (const mp of STYLISED_LANDMARK_INDICES) landmarkVertex.set(mp, anchorVertex(b, STYLISED_LANDMARK_ANCHORS.get(mp)!));
  const bones = b.bones();
  const n = b.count;
  const skinIndex = new Uint16Array(n * 4);
  const skinWeight = new Float32Array(n * 4);
  for (let i = 0; i < n; i++) {
    skinIndex.set([0, 1, 2, 0], 4 * i);
    skinWeight.set([b.weights[3 * i], b.weights[3 * i + 1], b.weights[3 * i + 2], 0], 4 * i);
  }
  return {
    id: design.rig.id,
    position: new Float32Array(b.pos),
    normal: new Float32Array(b.nrm),
    color: new Float32Array(b.col),
    skinIndex,
    skinWeight,
    index: n > 65535 ? new Uint32Array(b.idx) : new Uint16Array(b.idx),
    morphs,
    morphNames: design.rig.controlNames,
    landmarkVertex,
    bones: { root: [0, bones.rootY, bones.z], neck: [0, bones.neckY, bones.z], head: [0, bones.headY, 0] },
    eyeCentres: [b.eyeCentre(1), b.eyeCentre(-1)],
  };
}

const cache = new Map<string, StylisedHeadData>();
const pending = new Map<string, Promise<StylisedHeadData>>();

/** Build a design's head without the page cache (tests compare two builds). */
export function buildHeadData(design: StylisedDesign): StylisedHeadData {
  const steps = headDataSteps(design);
  for (;;) {
    const r = steps.next();
    if (r.done) return r.value;
  }
}

/** A design's head arrays, built on first use and kept for the page's life. */
export function headData(design: StylisedDesign): StylisedHeadData {
  let data = cache.get(design.rig.id);
  if (!data) {
    data = buildHeadData(design);
    cache.set(design.rig.id, data);
  }
  return data;
}

/**
 * headData() in slices: after `budgetMs` of steps it awaits `pause` (the page handles input and
 * paints meanwhile). Concurrent callers share one build.
 */
export function prepareHeadData(design: StylisedDesign, pause: () => Promise<void>, budgetMs = 16): Promise<StylisedHeadData> {
  const id = design.rig.id;
  const done = cache.get(id);
  if (done) return Promise.resolve(done);
  let run = pending.get(id);
  if (!run) {
    run = (async () => {
      const steps = headDataSteps(design);
      let since = performance.now();
      let r = steps.next();
      while (!r.done) {
        if (performance.now() - since > budgetMs) {
          await pause();
          since = performance.now();
        }
        r = steps.next();
      }
      // A synchronous headData() may have finished first: keep a single copy.
      const data = cache.get(id) ?? r.value;
      cache.set(id, data);
      pending.delete(id);
      return data;
    })();
    pending.set(id, run);
  }
  return run;
}

/**
 * Head-space positions of the landmark vertices (STYLISED_LANDMARK_INDICES order, x y z
 * interleaved) with the morphs at `controls` and the bones at rest: what a later step projects.
 */
export function landmarkPositionsInto(data: StylisedHeadData, controls: ArrayLike<number>, out: Float32Array): Float32Array {
  STYLISED_LANDMARK_INDICES.forEach((mp, k) => {
    const v = data.landmarkVertex.get(mp)!;
    for (let c = 0; c < 3; c++) {
      let p = data.position[3 * v + c];
      for (let m = 0; m < data.morphs.length; m++) p += (controls[m] ?? 0) * data.morphs[m][3 * v + c];
      out[3 * k + c] = p;
    }
  });
  return out;
}

/**
 * A fresh geometry over `data`: position/normal/color, skinIndex/skinWeight (bones root, neck,
 * head), and one relative morph target per control named after it, so three's
 * Mesh.updateMorphTargets() fills morphTargetDictionary with the rig's control names. Each call
 * copies the arrays, so every geometry owns (and disposes) its buffers.
 */
export function buildHeadGeometry(data: StylisedHeadData): BufferGeometry {
  const g = new BufferGeometry();
  g.setAttribute('position', new Float32BufferAttribute(data.position.slice(), 3));
  g.setAttribute('normal', new Float32BufferAttribute(data.normal.slice(), 3));
  g.setAttribute('color', new Float32BufferAttribute(data.color.slice(), 3));
  g.setAttribute('skinIndex', new Uint16BufferAttribute(data.skinIndex.slice(), 4));
  g.setAttribute('skinWeight', new Float32BufferAttribute(data.skinWeight.slice(), 4));
  g.setIndex(new BufferAttribute(data.index.slice(), 1));
  g.morphAttributes.position = data.morphs.map((m, i) => {
    const a = new Float32BufferAttribute(m.slice(), 3);
    a.name = data.morphNames[i];
    return a;
  });
  g.morphTargetsRelative = true;
  return g;
}

/** Eyeball parts in eye space (+z looks ahead): white, iris and pupil as caps on it, catch-lights. */
export function buildEyeGeometries(design: StylisedDesign): { sclera: BufferGeometry; iris: BufferGeometry; pupil: BufferGeometry; glint: BufferGeometry } {
  const { radius: r, irisDeg, pupilDeg } = design.eye;
  const cap = (radius: number, deg: number) => {
    const s = new SphereGeometry(radius, 40, 8, 0, Math.PI * 2, 0, (deg * Math.PI) / 180);
    // The cap is built round +y; turn it to look along +z.
    s.rotateX(Math.PI / 2);
    return s;
  };
  const glint = new SphereGeometry(0.11 * r, 12, 8);
  glint.translate(0.32 * r, 0.38 * r, 0.88 * r);
  return { sclera: new SphereGeometry(r, 40, 28), iris: cap(r * 1.004, irisDeg), pupil: cap(r * 1.008, pupilDeg), glint };
}
