/**
 * Procedural geometry for "Mochi", a round-headed creature: one merged, vertex-coloured head mesh
 * (skin, ears, nose, blush, mouth, brows, eyelids) carrying morph targets named after the ARKit /
 * MediaPipe blendshapes, plus eyeball geometry that the character rotates for gaze.
 *
 * Morph targets use the character's OWN sides (ARKit convention): "...Left" moves the side at +x,
 * which is screen-right because the character faces the viewer. blendshapeMorphs.ts does the
 * performer→character mirroring. Deltas are relative (morphTargetsRelative), computed by moving
 * each part in the face plane and re-projecting onto the head so features slide over the skin
 * instead of cutting through it.
 */
import { BufferAttribute, BufferGeometry, Float32BufferAttribute, Matrix3, Matrix4, Sphere, SphereGeometry, Vector3 } from 'three';

/** Every morph target the head mesh carries, in influence-index order. */
export const MOCHI_MORPH_TARGETS = [
  'jawOpen',
  'mouthSmileLeft',
  'mouthSmileRight',
  'mouthFrownLeft',
  'mouthFrownRight',
  'mouthStretchLeft',
  'mouthStretchRight',
  'mouthPucker',
  'mouthFunnel',
  'mouthLeft',
  'mouthRight',
  'mouthRollLower',
  'cheekPuff',
  'cheekSquintLeft',
  'cheekSquintRight',
  'eyeBlinkLeft',
  'eyeBlinkRight',
  'eyeWideLeft',
  'eyeWideRight',
  'eyeSquintLeft',
  'eyeSquintRight',
  'browInnerUp',
  'browDownLeft',
  'browDownRight',
  'browOuterUpLeft',
  'browOuterUpRight',
  'noseSneerLeft',
  'noseSneerRight',
] as const;

export type MochiMorphTarget = (typeof MOCHI_MORPH_TARGETS)[number];

/** Head ellipsoid radii. */
const RX = 1;
const RY = 0.92;
const RZ = 0.9;
const MOUTH_Y = -0.38;
const MOUTH_W = 0.27;
const MOUTH_H = 0.035;
const MOUTH_LIFT = 0.02;
const JAW_DROP = 0.22;
const EYE_X = 0.34;
const EYE_Y = 0.1;
/** Eyeball radius; the lids sit on a slightly larger sphere so a half-closed lid's chord clears the iris. */
export const MOCHI_EYE_RADIUS = 0.17;
const LID_RADIUS = 0.215;
const EYE_YAW = 0.22;
const DEG = Math.PI / 180;
/** Lid edge angles from the eye's top pole towards its front, radians. */
const UPPER_LID = { start: -30 * DEG, rest: 52 * DEG, blink: 101 * DEG, wide: 34 * DEG, squint: 66 * DEG };
const LOWER_LID = { start: 210 * DEG, rest: 142 * DEG, blink: 97 * DEG, wide: 150 * DEG, squint: 120 * DEG };

/** Where each eyeball sits in head space, and its outward turn (side +1 = character's left, screen-right). */
export function mochiEyeCenter(side: 1 | -1, out: Vector3): Vector3 {
  return out.set(side * EYE_X, EYE_Y, surfaceZ(side * EYE_X, EYE_Y) - 0.07);
}
export function mochiEyeYaw(side: 1 | -1): number {
  return side * EYE_YAW;
}

export const MOCHI_COLORS = {
  skin: 0xf9d2b0,
  earInner: 0xf4a7a3,
  nose: 0xe58f86,
  blush: 0xf79aa4,
  mouth: 0x5a1f2e,
  tongue: 0xe0707a,
  teeth: 0xf6f1e7,
  brow: 0x4a3024,
  lid: 0xf3c39f,
  lash: 0x3a2520,
  sclera: 0xffffff,
  iris: 0x2b1d19,
} as const;

function surfaceZ(x: number, y: number): number {
  const q = 1 - (x / RX) ** 2 - (y / RY) ** 2;
  return q > 0 ? RZ * Math.sqrt(q) : 0;
}

function smoothstep(e0: number, e1: number, x: number): number {
  const t = Math.min(1, Math.max(0, (x - e0) / (e1 - e0)));
  return t * t * (3 - 2 * t);
}

/** How much a head vertex follows the jaw (lower front of the face). */
function jawWeight(y: number, z: number): number {
  return smoothstep(-0.34, -0.65, y) * smoothstep(-0.3, 0.35, z / RZ);
}

/** z of the head surface after a full jaw drop at (x, y): the mouth must stay in front of it. */
function jawOpenSurfaceZ(x: number, y: number): number {
  let y0 = y;
  // Invert y0 - drop·w(y0) = y by fixed-point iteration; w is smooth and small-sloped, so it converges fast.
  for (let i = 0; i < 8; i++) y0 = y + JAW_DROP * jawWeight(y0, surfaceZ(x, y0));
  return surfaceZ(x, y0);
}

function gauss(dx: number, dy: number, sigma: number): number {
  return Math.exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
}

const enum Part {
  Head,
  Ear,
  Nose,
  Blush,
  Mouth,
  Brow,
  UpperLid,
  LowerLid,
}

/** Geometry under construction: flat arrays plus per-vertex part parameters for the morph pass. */
class Builder {
  readonly pos: number[] = [];
  readonly nrm: number[] = [];
  readonly col: number[] = [];
  readonly idx: number[] = [];
  readonly part: Part[] = [];
  /** Part-specific parameters (e.g. grid u, v) and side (+1 = +x, -1 = -x, 0 = centre). */
  readonly u: number[] = [];
  readonly v: number[] = [];
  readonly side: number[] = [];

  get count(): number {
    return this.part.length;
  }

  vertex(p: Part, x: number, y: number, z: number, nx: number, ny: number, nz: number, color: number, u = 0, v = 0, side = 0): void {
    this.pos.push(x, y, z);
    const l = Math.hypot(nx, ny, nz) || 1;
    this.nrm.push(nx / l, ny / l, nz / l);
    this.col.push(((color >> 16) & 255) / 255, ((color >> 8) & 255) / 255, (color & 255) / 255);
    this.part.push(p);
    this.u.push(u);
    this.v.push(v);
    this.side.push(side);
  }

  /** Triangulate a (rows+1)×(cols+1) vertex grid starting at `start`, facing along the vertex normals. */
  grid(start: number, rows: number, cols: number): void {
    const first = this.idx.length;
    for (let r = 0; r < rows; r++) {
      for (let c = 0; c < cols; c++) {
        const a = start + r * (cols + 1) + c;
        const b = a + 1;
        const d = a + cols + 1;
        const e = d + 1;
        this.idx.push(a, b, d, b, e, d);
      }
    }
    this.orient(first);
  }

  /** Flip triangles from index `first` on if they face against their vertex normals (front faces must face out). */
  orient(first: number): void {
    let dot = 0;
    for (let t = first; t < this.idx.length; t += 3) {
      const [a, b, c] = [this.idx[t], this.idx[t + 1], this.idx[t + 2]];
      const ux = this.pos[3 * b] - this.pos[3 * a];
      const uy = this.pos[3 * b + 1] - this.pos[3 * a + 1];
      const uz = this.pos[3 * b + 2] - this.pos[3 * a + 2];
      const vx = this.pos[3 * c] - this.pos[3 * a];
      const vy = this.pos[3 * c + 1] - this.pos[3 * a + 1];
      const vz = this.pos[3 * c + 2] - this.pos[3 * a + 2];
      dot += (uy * vz - uz * vy) * this.nrm[3 * a] + (uz * vx - ux * vz) * this.nrm[3 * a + 1] + (ux * vy - uy * vx) * this.nrm[3 * a + 2];
    }
    if (dot < 0) {
      for (let t = first; t < this.idx.length; t += 3) {
        const tmp = this.idx[t + 1];
        this.idx[t + 1] = this.idx[t + 2];
        this.idx[t + 2] = tmp;
      }
    }
  }

  /** Append a three.js geometry transformed by `matrix`. */
  geometry(p: Part, geom: BufferGeometry, matrix: Matrix4, color: number, side = 0): void {
    const start = this.count;
    const normalMatrix = new Matrix3().getNormalMatrix(matrix);
    const pa = geom.getAttribute('position');
    const na = geom.getAttribute('normal');
    const v = new Vector3();
    const n = new Vector3();
    for (let i = 0; i < pa.count; i++) {
      v.fromBufferAttribute(pa, i).applyMatrix4(matrix);
      n.fromBufferAttribute(na, i).applyMatrix3(normalMatrix);
      this.vertex(p, v.x, v.y, v.z, n.x, n.y, n.z, color, 0, 0, side);
    }
    const index = geom.getIndex();
    if (!index) throw new Error('mochiGeometry: expected indexed source geometry');
    const first = this.idx.length;
    for (let i = 0; i < index.count; i++) this.idx.push(start + index.getX(i));
    // A mirroring matrix (negative determinant) turns the winding inside out.
    if (matrix.determinant() < 0) this.orient(first);
  }
}

function addHead(b: Builder): void {
  // Seam at the back (phiStart -π/2 puts u = 0 at -z) so duplicated seam vertices never face the camera.
  const sphere = new SphereGeometry(1, 64, 48, -Math.PI / 2);
  b.geometry(Part.Head, sphere, new Matrix4().makeScale(RX, RY, RZ), MOCHI_COLORS.skin);
  sphere.dispose();
}

function addEars(b: Builder): void {
  const outer = new SphereGeometry(0.27, 24, 16);
  const inner = new SphereGeometry(0.16, 20, 12);
  for (const side of [1, -1] as const) {
    const rot = new Matrix4().makeRotationZ(-side * 0.55);
    const place = (x: number, y: number, z: number, sz: number) =>
      new Matrix4().makeTranslation(x, y, z).multiply(rot).multiply(new Matrix4().makeScale(1, 1, sz));
    b.geometry(Part.Ear, outer, place(side * 0.66, 0.74, -0.12, 0.45), MOCHI_COLORS.skin, side);
    b.geometry(Part.Ear, inner, place(side * 0.68, 0.76, -0.04, 0.3), MOCHI_COLORS.earInner, side);
  }
  outer.dispose();
  inner.dispose();
}

function addNose(b: Builder): void {
  const nose = new SphereGeometry(0.065, 20, 14);
  const y = -0.12;
  b.geometry(Part.Nose, nose, new Matrix4().makeTranslation(0, y, surfaceZ(0, y) - 0.01).multiply(new Matrix4().makeScale(1.25, 0.85, 0.8)), MOCHI_COLORS.nose);
  nose.dispose();
}

/** A vertex on the head surface at (x, y), lifted `lift` along the surface normal. */
function onSurface(b: Builder, p: Part, x: number, y: number, lift: number, color: number, u: number, v: number, side: number): void {
  const z = surfaceZ(x, y);
  const nx = x / (RX * RX);
  const ny = y / (RY * RY);
  const nz = z / (RZ * RZ);
  const l = Math.hypot(nx, ny, nz);
  b.vertex(p, x + (lift * nx) / l, y + (lift * ny) / l, z + (lift * nz) / l, nx, ny, nz, color, u, v, side);
}

function addBlush(b: Builder): void {
  const segments = 24;
  for (const side of [1, -1] as const) {
    const start = b.count;
    const cx = side * 0.56;
    const cy = -0.2;
    // Rows: centre (radius 0) and rim; a 2-row grid keeps triangulation uniform with the other parts.
    for (let r = 0; r <= 1; r++) {
      for (let s = 0; s <= segments; s++) {
        const a = (s / segments) * Math.PI * 2;
        onSurface(b, Part.Blush, cx + r * 0.1 * Math.cos(a), cy + r * 0.075 * Math.sin(a), 0.006, MOCHI_COLORS.blush, 0, 0, side);
      }
    }
    b.grid(start, 1, segments);
  }
}

const MOUTH_COLS = 24;
const MOUTH_ROWS = 8;
function mouthBase(u: number, v: number): [number, number] {
  return [u * MOUTH_W, MOUTH_Y + MOUTH_LIFT * u * u + v * MOUTH_H * Math.sqrt(Math.max(0, 1 - u * u))];
}

function addMouth(b: Builder): void {
  const start = b.count;
  for (let r = 0; r <= MOUTH_ROWS; r++) {
    const v = -1 + (2 * r) / MOUTH_ROWS;
    for (let c = 0; c <= MOUTH_COLS; c++) {
      const u = -1 + (2 * c) / MOUTH_COLS;
      const [x, y] = mouthBase(u, v);
      const color = v > 0.55 ? MOCHI_COLORS.teeth : v < -0.45 ? MOCHI_COLORS.tongue : MOCHI_COLORS.mouth;
      onSurface(b, Part.Mouth, x, y, 0.012, color, u, v, Math.sign(u));
    }
  }
  b.grid(start, MOUTH_ROWS, MOUTH_COLS);
}

const BROW_COLS = 12;
function browBase(side: number, u: number, v: number): [number, number] {
  const x = side * (0.15 + 0.37 * u);
  const y = 0.42 + 0.05 * Math.sin(Math.PI * u) - 0.03 * u + v * 0.03 * (1 - 0.4 * u);
  return [x, y];
}

function addBrows(b: Builder): void {
  for (const side of [1, -1] as const) {
    const start = b.count;
    for (let r = 0; r <= 2; r++) {
      const v = r - 1;
      for (let c = 0; c <= BROW_COLS; c++) {
        const u = c / BROW_COLS;
        const [x, y] = browBase(side, u, v);
        onSurface(b, Part.Brow, x, y, 0.015, MOCHI_COLORS.brow, u, v, side);
      }
    }
    b.grid(start, 2, BROW_COLS);
  }
}

const LID_ROWS = 10;
const LID_COLS = 18;
const scratchEye = new Vector3();
/** Lid vertex position at pole angle phi and around-angle a, for the eye on `side`. */
function lidPoint(side: 1 | -1, radius: number, phi: number, a: number, out: Vector3): Vector3 {
  const dx = Math.sin(phi) * Math.sin(a);
  const dy = Math.cos(phi);
  const dz = Math.sin(phi) * Math.cos(a);
  const yaw = mochiEyeYaw(side);
  const c = mochiEyeCenter(side, scratchEye);
  return out.set(c.x + radius * (dx * Math.cos(yaw) + dz * Math.sin(yaw)), c.y + radius * dy, c.z + radius * (-dx * Math.sin(yaw) + dz * Math.cos(yaw)));
}

function lidRadius(p: Part): number {
  // The lower lid sits just inside the upper one so the two overlap cleanly when closed.
  return p === Part.UpperLid ? LID_RADIUS : LID_RADIUS * 0.985;
}

function addLids(b: Builder): void {
  const pt = new Vector3();
  const c = new Vector3();
  for (const side of [1, -1] as const) {
    mochiEyeCenter(side, c);
    for (const [p, lid] of [[Part.UpperLid, UPPER_LID], [Part.LowerLid, LOWER_LID]] as const) {
      const start = b.count;
      for (let r = 0; r <= LID_ROWS; r++) {
        // The last row sits just short of the edge so the lash colour is a thin line, not a gradient
        // smeared over a whole row when the lid stretches shut.
        const t = r < LID_ROWS ? (r / (LID_ROWS - 1)) * 0.95 : 1;
        const phi = lid.start + t * (lid.rest - lid.start);
        for (let k = 0; k <= LID_COLS; k++) {
          const a = (-90 + (180 * k) / LID_COLS) * DEG;
          lidPoint(side, lidRadius(p), phi, a, pt);
          const color = t === 1 ? MOCHI_COLORS.lash : MOCHI_COLORS.lid;
          b.vertex(p, pt.x, pt.y, pt.z, pt.x - c.x, pt.y - c.y, pt.z - c.z, color, t, a, side);
        }
      }
      b.grid(start, LID_ROWS, LID_COLS);
    }
  }
}

type Delta = [number, number, number];

/** Move a surface-riding vertex to (x+dx, y+dy) and back onto the surface, plus `forward` extra z. */
function slide(x: number, y: number, z: number, dx: number, dy: number, lift: number, forward = 0): Delta {
  const nx = x + dx;
  const ny = y + dy;
  return [dx, dy, surfaceZ(nx, ny) + lift - z + forward];
}

function mouthDelta(target: MochiMorphTarget, u: number, v: number, x: number, y: number, z: number): Delta | null {
  const env = Math.pow(Math.max(0, 1 - u * u), 0.6);
  const sLeft = smoothstep(0.1, 1, u);
  const sRight = smoothstep(0.1, 1, -u);
  switch (target) {
    case 'jawOpen': {
      const dy = v < 0 ? -0.3 * -v * env : 0.05 * v * env;
      // Stay in front of the dropped chin, which juts out further than the undeformed head.
      const nz = Math.max(surfaceZ(x, y + dy), jawOpenSurfaceZ(x, y + dy)) + 0.02;
      return [0, dy, nz - z];
    }
    case 'mouthSmileLeft':
      return slide(x, y, z, 0.04 * sLeft, 0.1 * sLeft, 0.012);
    case 'mouthSmileRight':
      return slide(x, y, z, -0.04 * sRight, 0.1 * sRight, 0.012);
    case 'mouthFrownLeft':
      return slide(x, y, z, 0, -0.09 * sLeft, 0.012);
    case 'mouthFrownRight':
      return slide(x, y, z, 0, -0.09 * sRight, 0.012);
    case 'mouthStretchLeft':
      return slide(x, y, z, 0.07 * Math.max(0, u), -0.015 * sLeft, 0.012);
    case 'mouthStretchRight':
      return slide(x, y, z, 0.07 * Math.min(0, u), -0.015 * sRight, 0.012);
    case 'mouthPucker':
      // Small, round and pushed forward; the lift covers the lips bulging with the skin around them.
      return slide(x, y, z, -0.55 * x, -(y - MOUTH_Y) * 0.2 + v * 0.012 * env, 0.012, 0.07 * env);
    case 'mouthFunnel':
      return slide(x, y, z, -0.35 * x, v * 0.09 * Math.sqrt(Math.max(0, 1 - u * u)), 0.012, 0.05 * env);
    case 'mouthLeft':
      return slide(x, y, z, 0.12, 0.01, 0.012);
    case 'mouthRight':
      return slide(x, y, z, -0.12, 0.01, 0.012);
    case 'mouthRollLower':
      return slide(x, y, z, 0, v < 0 ? 0.6 * MOUTH_H * -v * env : 0, 0.012);
    case 'cheekPuff':
      return slide(x, y, z, -0.15 * x, 0, 0.012, 0.02);
    default:
      return null;
  }
}

function cheekPuffDelta(x: number, y: number, z: number, nx: number, ny: number, nz: number): Delta | null {
  if (z <= 0) return null;
  const g = gauss(Math.abs(x) - 0.5, y + 0.3, 0.2);
  return g < 1e-3 ? null : [0.13 * g * nx, 0.13 * g * ny, 0.13 * g * nz];
}

function headDelta(target: MochiMorphTarget, x: number, y: number, z: number, nx: number, ny: number, nz: number): Delta | null {
  switch (target) {
    case 'jawOpen': {
      const w = jawWeight(y, z);
      return w > 0 ? [0, -JAW_DROP * w, 0] : null;
    }
    case 'cheekPuff':
      return cheekPuffDelta(x, y, z, nx, ny, nz);
    case 'mouthPucker': {
      const g = gauss(x, y - MOUTH_Y, 0.13);
      return z > 0 && g > 1e-3 ? [0, 0, 0.05 * g] : null;
    }
    default:
      return null;
  }
}

function blushDelta(target: MochiMorphTarget, side: number, x: number, y: number, z: number, nx: number, ny: number, nz: number): Delta | null {
  const mine = (left: MochiMorphTarget, right: MochiMorphTarget) => target === (side > 0 ? left : right);
  if (mine('cheekSquintLeft', 'cheekSquintRight')) return slide(x, y, z, 0, 0.05, 0.006);
  if (mine('mouthSmileLeft', 'mouthSmileRight')) return slide(x, y, z, 0, 0.04, 0.006);
  if (target === 'cheekPuff') return cheekPuffDelta(x, y, z, nx, ny, nz);
  return null;
}

function browDelta(target: MochiMorphTarget, side: number, u: number, x: number, y: number, z: number): Delta | null {
  const mine = (left: MochiMorphTarget, right: MochiMorphTarget) => target === (side > 0 ? left : right);
  if (target === 'browInnerUp') return slide(x, y, z, 0, 0.1 * Math.pow(1 - u, 1.3), 0.015);
  if (mine('browDownLeft', 'browDownRight')) return slide(x, y, z, -side * 0.035 * (1 - u), -0.05 - 0.06 * (1 - u), 0.015);
  if (mine('browOuterUpLeft', 'browOuterUpRight')) return slide(x, y, z, 0, 0.1 * Math.pow(u, 1.2), 0.015);
  return null;
}

const scratchLid = new Vector3();
function lidDelta(target: MochiMorphTarget, p: Part, side: 1 | -1, t: number, a: number, x: number, y: number, z: number): Delta | null {
  const lid = p === Part.UpperLid ? UPPER_LID : LOWER_LID;
  const mine = (left: MochiMorphTarget, right: MochiMorphTarget) => target === (side > 0 ? left : right);
  let edge: number;
  if (mine('eyeBlinkLeft', 'eyeBlinkRight')) edge = lid.blink;
  else if (mine('eyeWideLeft', 'eyeWideRight')) edge = lid.wide;
  else if (mine('eyeSquintLeft', 'eyeSquintRight')) edge = lid.squint;
  else if (p === Part.LowerLid && mine('cheekSquintLeft', 'cheekSquintRight')) edge = (lid.rest + lid.squint) / 2;
  else return null;
  lidPoint(side, lidRadius(p), lid.start + t * (edge - lid.start), a, scratchLid);
  return [scratchLid.x - x, scratchLid.y - y, scratchLid.z - z];
}

function noseDelta(target: MochiMorphTarget, x: number): Delta | null {
  if (target !== 'noseSneerLeft' && target !== 'noseSneerRight') return null;
  const side = target === 'noseSneerLeft' ? 1 : -1;
  // The sneering side lifts more, which tilts the nose a little.
  return [0, 0.025 * (1 + Math.max(-0.8, Math.min(0.8, (side * x) / 0.08))), 0];
}

/** The head's built arrays: computed once per page (see mochiHeadData) and never written after. */
export interface MochiHeadData {
  readonly position: Float32Array;
  readonly normal: Float32Array;
  readonly color: Float32Array;
  readonly index: Uint16Array | Uint32Array;
  /** One relative position delta array per MOCHI_MORPH_TARGETS entry, in that order. */
  readonly morphs: readonly Float32Array[];
  readonly sphereCenter: readonly [number, number, number];
  readonly sphereRadius: number;
}

/** The morph deltas of one target for every vertex the builder holds. */
function morphDeltas(b: Builder, target: MochiMorphTarget): Float32Array {
  const d = new Float32Array(b.count * 3);
  for (let i = 0; i < b.count; i++) {
    const x = b.pos[3 * i];
    const y = b.pos[3 * i + 1];
    const z = b.pos[3 * i + 2];
    const side = b.side[i] as 1 | -1 | 0;
    let delta: Delta | null = null;
    switch (b.part[i]) {
      case Part.Head:
        delta = headDelta(target, x, y, z, b.nrm[3 * i], b.nrm[3 * i + 1], b.nrm[3 * i + 2]);
        break;
      case Part.Mouth:
        delta = mouthDelta(target, b.u[i], b.v[i], x, y, z);
        break;
      case Part.Blush:
        delta = blushDelta(target, side, x, y, z, b.nrm[3 * i], b.nrm[3 * i + 1], b.nrm[3 * i + 2]);
        break;
      case Part.Brow:
        delta = browDelta(target, side, b.u[i], x, y, z);
        break;
      case Part.UpperLid:
      case Part.LowerLid:
        delta = lidDelta(target, b.part[i], side as 1 | -1, b.u[i], b.v[i], x, y, z);
        break;
      case Part.Nose:
        delta = noseDelta(target, x);
        break;
      case Part.Ear:
        break;
    }
    if (delta) {
      d[3 * i] = delta[0];
      d[3 * i + 1] = delta[1];
      d[3 * i + 2] = delta[2];
    }
  }
  return d;
}

/**
 * The head build as steps (each `yield` is a point where the caller may hand the thread back):
 * one per part and one per morph target, a few ms each.
 */
function* headDataSteps(): Generator<void, MochiHeadData, void> {
  const b = new Builder();
  for (const add of [addHead, addEars, addNose, addBlush, addMouth, addBrows, addLids]) {
    add(b);
    yield;
  }
  const morphs: Float32Array[] = [];
  for (const target of MOCHI_MORPH_TARGETS) {
    morphs.push(morphDeltas(b, target));
    yield;
  }
  const data = {
    position: new Float32Array(b.pos),
    normal: new Float32Array(b.nrm),
    color: new Float32Array(b.col),
    // The type three's setIndex(number[]) would pick.
    index: b.count > 65535 ? new Uint32Array(b.idx) : new Uint16Array(b.idx),
    morphs,
    sphereCenter: [0, 0, 0] as [number, number, number],
    sphereRadius: -1,
  };
  // Once, as three computes it (the morph targets widen it), instead of on every mount.
  const probe = buildMochiHeadGeometry(data);
  probe.boundingSphere = null;
  probe.computeBoundingSphere();
  const { center, radius } = probe.boundingSphere!;
  data.sphereCenter = [center.x, center.y, center.z];
  data.sphereRadius = radius;
  return data;
}

let headData: MochiHeadData | null = null;
let headDataPending: Promise<MochiHeadData> | null = null;

/** The head's arrays, built on first use (about 30-100 ms in one go) and cached for the page's life. */
export function mochiHeadData(): MochiHeadData {
  if (headData) return headData;
  const steps = headDataSteps();
  let r = steps.next();
  while (!r.done) r = steps.next();
  headData = r.value;
  return headData;
}

/**
 * Build the head's arrays like mochiHeadData, handing the thread back through `pause` whenever a
 * run of steps has taken `budgetMs`, so a page that must stay responsive (an export) never blocks
 * for the whole build. Concurrent callers share one build.
 */
export function prepareMochiHeadData(pause: () => Promise<void>, budgetMs = 20): Promise<MochiHeadData> {
  if (headData) return Promise.resolve(headData);
  headDataPending ??= (async () => {
    try {
      const steps = headDataSteps();
      let sliceStart = performance.now();
      for (let r = steps.next(); ; r = steps.next()) {
        if (r.done) {
          // A synchronous mochiHeadData() in between may have won the race: keep one copy.
          headData ??= r.value;
          return headData;
        }
        if (performance.now() - sliceStart >= budgetMs) {
          await pause();
          if (headData) return headData;
          sliceStart = performance.now();
        }
      }
    } finally {
      headDataPending = null;
    }
  })();
  return headDataPending;
}

/**
 * A fresh head geometry over `data` (default: the cached build): a merged, indexed BufferGeometry
 * with position/normal/color attributes and one relative morph target per MOCHI_MORPH_TARGETS entry
 * (attribute name = target name, so three's Mesh.updateMorphTargets() fills morphTargetDictionary
 * from it). Every call copies the arrays, so each geometry owns (and disposes) its own buffers.
 */
export function buildMochiHeadGeometry(data: MochiHeadData = mochiHeadData()): BufferGeometry {
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new Float32BufferAttribute(data.position, 3));
  geometry.setAttribute('normal', new Float32BufferAttribute(data.normal, 3));
  geometry.setAttribute('color', new Float32BufferAttribute(data.color, 3));
  geometry.setIndex(new BufferAttribute(data.index.slice(), 1));
  geometry.morphAttributes.position = MOCHI_MORPH_TARGETS.map((target, i) => {
    const attr = new Float32BufferAttribute(data.morphs[i], 3);
    attr.name = target;
    return attr;
  });
  geometry.morphTargetsRelative = true;
  geometry.boundingSphere = new Sphere(new Vector3(...data.sphereCenter), data.sphereRadius);
  return geometry;
}

/** Eyeball parts in eye space (+z = looking straight ahead): white, iris and a catch-light. */
export function buildMochiEyeGeometries(): { sclera: BufferGeometry; iris: BufferGeometry; highlight: BufferGeometry } {
  const sclera = new SphereGeometry(MOCHI_EYE_RADIUS, 32, 24);
  const iris = new SphereGeometry(0.085, 28, 16);
  // A flattened sphere just proud of the white: reads as a glossy cartoon iris from any gaze angle.
  iris.scale(1, 1.1, 0.35);
  iris.translate(0, 0, 0.15);
  const highlight = new SphereGeometry(0.022, 12, 8);
  highlight.translate(0.03, 0.04, 0.172);
  return { sclera, iris, highlight };
}
