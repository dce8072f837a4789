/**
 * The parts of a stylised head as flat vertex arrays: skin, neck, nose, ears, lids, brows, mouth
 * (interior, upper and lower lip) and blush, each vertex tagged with its part, side and part
 * parameters so faceMorphs.ts can move it. Pure math: no three.js (stylisedGeometry.ts makes the
 * BufferGeometry), so the build also runs in Node and workers.
 */
import type { StylisedDesign } from './design';
import { HeadSurface, mixHex, skinColourAt, type Xyz } from './headShape';

/** What each vertex belongs to. */
export const Part = {
  Skin: 0,
  Neck: 1,
  Nose: 2,
  Ear: 3,
  UpperLid: 4,
  LowerLid: 5,
  Brow: 6,
  MouthInterior: 7,
  UpperLip: 8,
  LowerLip: 9,
  Blush: 10,
} as const;
export type PartId = (typeof Part)[keyof typeof Part];

/** Bones the head is skinned to, by skin index. */
export const BONE = { root: 0, neck: 1, head: 2 } as const;

const DEG = Math.PI / 180;
/** Lid columns between the corners (16 steps), and past each corner (2 more, where both lids meet). */
export const LID_OPEN_COLS = 16;
export const LID_WRAP_COLS = 2;
export const LID_COLS = LID_OPEN_COLS + 2 * LID_WRAP_COLS;
/** How far round the eyeball the lids reach, degrees: past the corners, so no bare eyeball shows beside them. */
const LID_REACH = 105;
/** Lid rows from the pole (0) to the edge (1); the last two make a crisp lash line. */
export const LID_ROWS_T = [0, 0.22, 0.42, 0.58, 0.72, 0.83, 0.9, 0.95, 1] as const;
export const BROW_COLS = 12;
/** Brow rows across its thickness, bottom (−1) to top (1). */
export const BROW_ROWS_V = [-1, -0.5, 0, 0.5, 1] as const;
export const MOUTH_COLS = 24;
/** Interior rows: tongue band low, teeth band high, a few dark rows between (all hidden at rest). */
const INTERIOR_ROWS_V = [-0.95, -0.88, -0.5, -0.42, 0, 0.25, 0.32, 0.86, 0.95] as const;
/** Lip rows from the inner edge (0, where the lips meet) to the outer edge (1). */
export const LIP_ROWS_V = [0, 0.12, 0.45, 0.78, 1] as const;
const NECK_COLS = 32;

/** Visit a (rows+1) × (cols+1) latitude-longitude grid of unit directions, pole (+y) first; azimuth 0 faces the viewer, the seam (±π) is at the back. */
function latLong(rows: number, cols: number, visit: (sx: number, sy: number, sz: number) => void): void {
  for (let i = 0; i <= rows; i++) {
    const theta = (Math.PI * i) / rows;
    for (let j = 0; j <= cols; j++) {
      const phi = -Math.PI + (2 * Math.PI * j) / cols;
      visit(Math.sin(theta) * Math.sin(phi), Math.cos(theta), Math.sin(theta) * Math.cos(phi));
    }
  }
}

/** sRGB 0xRRGGBB → linear channels, as three's Color.setHex does (vertex colours are read as linear). */
function linear(hex: number, out: number[]): void {
  for (const shift of [16, 8, 0]) {
    const c = ((hex >> shift) & 255) / 255;
    out.push(c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
  }
}

/** Mouth geometry shared by the builder and the morphs: centre line, lip envelope, jaw band. */
export class MouthFrame {
  constructor(
    private readonly d: StylisedDesign['mouth'],
    readonly bandGrowth = 0.7,
  ) {}

  /** Lip height envelope across the mouth (u = −1 … 1 corner to corner). */
  env(u: number): number {
    return Math.pow(Math.max(0, 1 - u * u), 0.55);
  }

  lineY(x: number): number {
    const q = x / this.d.width;
    return this.d.y + this.d.curve * Math.min(1, q * q);
  }

  /** Half-height of the jaw's blend band above (up) or below the mouth line at x. */
  halfBand(x: number, up: boolean): number {
    const h = up ? this.d.upper : this.d.lower;
    const min = 0.5 * Math.min(this.d.upper, this.d.lower) + 0.01;
    const u = x / this.d.width;
    return Math.max(h * this.env(u), min + this.bandGrowth * Math.max(0, Math.abs(x) - this.d.width));
  }
}

export interface FaceArrays {
  readonly pos: number[];
  readonly nrm: number[];
  readonly col: number[];
  readonly idx: number[];
  readonly part: PartId[];
  readonly side: number[];
  /** Part parameters: skin (sx, sy) direction, lid (t, azimuth), brow (u, v), mouth (u, v), ear (t, 0). */
  readonly pa: number[];
  readonly pb: number[];
  /** Skin weights of root, neck and head. */
  readonly weights: number[];
}

/** Geometry under construction. */
export class FaceBuilder implements FaceArrays {
  readonly pos: number[] = [];
  readonly nrm: number[] = [];
  readonly col: number[] = [];
  readonly idx: number[] = [];
  readonly part: PartId[] = [];
  readonly side: number[] = [];
  readonly pa: number[] = [];
  readonly pb: number[] = [];
  readonly weights: number[] = [];
  readonly surface: HeadSurface;
  readonly mouth: MouthFrame;
  /** Where each part's vertices start, by part and side (own left +1, right −1, centre 0). */
  readonly starts = new Map<string, number>();

  constructor(readonly design: StylisedDesign) {
    this.surface = new HeadSurface(design.head);
    this.mouth = new MouthFrame(design.mouth);
  }

  get count(): number {
    return this.part.length;
  }

  private add(p: PartId, side: number, x: number, y: number, z: number, n: Xyz, color: number, a: number, b: number, w: readonly [number, number, number] = [0, 0, 1]): void {
    this.pos.push(x, y, z);
    const l = Math.hypot(n[0], n[1], n[2]) || 1;
    this.nrm.push(n[0] / l, n[1] / l, n[2] / l);
    linear(color, this.col);
    this.part.push(p);
    this.side.push(side);
    this.pa.push(a);
    this.pb.push(b);
    this.weights.push(w[0], w[1], w[2]);
  }

  private mark(p: PartId, side: number): number {
    const start = this.count;
    this.starts.set(`${p}:${side}`, start);
    return start;
  }

  start(p: PartId, side = 0): number {
    const s = this.starts.get(`${p}:${side}`);
    if (s === undefined) throw new Error(`stylised head: no part ${p} on side ${side}`);
    return s;
  }

  /**
   * Triangles over a (rows+1) × (cols+1) vertex grid from `start`, wound so they face along the
   * vertex normals (three culls back faces), judged on the grid's largest triangle.
   */
  private grid(start: number, rows: number, cols: number): void {
    const tris: number[] = [];
    for (let r = 0; r < rows; r++) {
      for (let c = 0; c < cols; c++) {
        const a = start + r * (cols + 1) + c;
        tris.push(a, a + cols + 1, a + 1, a + 1, a + cols + 1, a + cols + 2);
      }
    }
    let best = 0;
    let facing = 0;
    for (let t = 0; t < tris.length; t += 3) {
      const [a, b, c] = [tris[t], tris[t + 1], tris[t + 2]];
      const e1 = [0, 1, 2].map((k) => this.pos[3 * b + k] - this.pos[3 * a + k]);
      const e2 = [0, 1, 2].map((k) => this.pos[3 * c + k] - this.pos[3 * a + k]);
      const n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
      const area = Math.hypot(n[0], n[1], n[2]);
      if (area > best) {
        best = area;
        facing = n[0] * this.nrm[3 * a] + n[1] * this.nrm[3 * a + 1] + n[2] * this.nrm[3 * a + 2];
      }
    }
    if (facing < 0) for (let t = 0; t < tris.length; t += 3) [tris[t + 1], tris[t + 2]] = [tris[t + 2], tris[t + 1]];
    for (const i of tris) this.idx.push(i);
  }

  skin(): void {
    const { rows, cols } = this.design.head;
    const start = this.mark(Part.Skin, 0);
    const p: Xyz = [0, 0, 0];
    const n: Xyz = [0, 0, 0];
    latLong(rows, cols, (sx, sy, sz) => {
      this.surface.point(sx, sy, sz, p);
      this.surface.normalAt(sx, sy, sz, n);
      const color = skinColourAt(this.design.skin.base, this.design.skin.zones, p[0], p[1], p[2]);
      this.add(Part.Skin, Math.abs(p[0]) < 1e-6 ? 0 : Math.sign(p[0]), p[0], p[1], p[2], n, color, sx, sy);
    });
    this.grid(start, rows, cols);
  }

  /** The bones' rest positions (y of head pivot, neck and root; z of the neck line). */
  bones(): { headY: number; neckY: number; rootY: number; z: number } {
    const bottom = this.design.head.ryBottom;
    return { headY: -0.55 * bottom, neckY: -bottom - 0.25, rootY: -bottom - 1.4, z: this.design.neck.z };
  }

  /** A neck that leaves the frame, skinned from the head (top) through the neck bone to the root. */
  neck(): void {
    const { radius, z, color } = this.design.neck;
    const { headY, neckY, rootY } = this.bones();
    const top = headY + 0.2;
    const ys = [top, headY, (headY + neckY) / 2, neckY, neckY - 0.4, neckY - 0.75, rootY, rootY - 1.2];
    // The neck widens into shoulders below the head, so the figure reads as a bust.
    const flare = (y: number) => 1 + 2.2 * Math.max(0, Math.min(1, (neckY - 0.2 - y) / (neckY - 0.2 - rootY))) ** 1.5;
    const start = this.mark(Part.Neck, 0);
    for (const y of ys) {
      const head = Math.min(1, Math.max(0, (y - neckY) / (headY - neckY)));
      const root = Math.min(1, Math.max(0, (neckY - 0.3 - y) / (neckY - 0.3 - rootY)));
      const w: [number, number, number] = [(1 - head) * root, (1 - head) * (1 - root), head];
      for (let j = 0; j <= NECK_COLS; j++) {
        const a = -Math.PI + (2 * Math.PI * j) / NECK_COLS;
        const r = radius * flare(y);
        this.add(Part.Neck, 0, r * Math.sin(a), y, z + r * 0.8 * Math.cos(a), [Math.sin(a), 0.3 * (flare(y) - 1), Math.cos(a)], color, 0, 0, w);
      }
    }
    this.grid(start, ys.length - 1, NECK_COLS);
  }

  /** An ellipsoid of `radii` about `c` (nose, round ears). */
  private blob(p: PartId, side: number, c: Xyz, radii: Xyz, color: (dx: number, dy: number, dz: number) => number): void {
    const rows = 14;
    const cols = 22;
    const start = this.mark(p, side);
    latLong(rows, cols, (dx, dy, dz) => {
      const n: Xyz = [dx / radii[0], dy / radii[1], dz / radii[2]];
      this.add(p, side, c[0] + radii[0] * dx, c[1] + radii[1] * dy, c[2] + radii[2] * dz, n, color(dx, dy, dz), dx, dy);
    });
    this.grid(start, rows, cols);
  }

  noseCentre(): Xyz {
    const { y, radii, embed } = this.design.nose;
    return [0, y, this.surface.surfaceZ(0, y) + radii[2] * (1 - 2 * embed)];
  }

  nose(): void {
    const { radii, color } = this.design.nose;
    // A darker underside reads as nostrils without modelling them.
    const under = mixHex(color, 0x000000, 0.35);
    this.blob(Part.Nose, 0, this.noseCentre(), [radii[0], radii[1], radii[2]], (_dx, dy, dz) => (dy < -0.55 && dz > 0.2 ? under : color));
  }

  /** The ear base of a side (own left +1). */
  earBase(side: 1 | -1): Xyz {
    const e = this.design.ears!;
    return [side * e.base[0], e.base[1], e.base[2]];
  }

  ears(): void {
    const e = this.design.ears;
    if (!e) return;
    for (const side of [1, -1] as const) {
      const [bx, by, bz] = this.earBase(side);
      if (e.shape === 'round') {
        // A flattened cup on the side of the head: its hollow (the inner colour) faces forward.
        this.blob(Part.Ear, side, [bx, by, bz], [e.radius * e.depth, e.height, e.radius], (_dx, _dy, dz) => (dz > 0.35 ? e.innerColor : e.color));
        continue;
      }
      // A flattened cone leaning outward; the front face shows the inner colour, the tip its own.
      const rows = 10;
      const cols = 24;
      const start = this.mark(Part.Ear, side);
      const lean = -side * e.leanRad;
      const place = (t: number, a: number, out: Xyz): Xyz => {
        const r = e.radius * Math.pow(1 - t, 0.85) * (1 + 0.25 * Math.sin(Math.PI * t));
        const lx = r * Math.sin(a);
        const ly = e.height * t;
        const lz = r * e.depth * Math.cos(a);
        out[0] = bx + lx * Math.cos(lean) - ly * Math.sin(lean);
        out[1] = by + lx * Math.sin(lean) + ly * Math.cos(lean);
        out[2] = bz + lz;
        return out;
      };
      const p: Xyz = [0, 0, 0];
      const q: Xyz = [0, 0, 0];
      const s: Xyz = [0, 0, 0];
      for (let i = 0; i <= rows; i++) {
        const t = (i / rows) * 0.98;
        for (let j = 0; j <= cols; j++) {
          const a = -Math.PI + (2 * Math.PI * j) / cols;
          place(t, a, p);
          // Normal from the surface tangents (around and up the cone), pointing away from the axis.
          place(t, a + 1e-3, q);
          place(Math.min(0.999, t + 1e-3), a, s);
          const u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
          const v = [s[0] - p[0], s[1] - p[1], s[2] - p[2]];
          const n: Xyz = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
          const out = Math.sin(a) * Math.cos(lean) * n[0] + Math.sin(a) * Math.sin(lean) * n[1] + Math.cos(a) * n[2];
          if (out < 0) n.forEach((c, k) => (n[k] = -c));
          const color = e.tipColor !== null && t > 0.72 ? e.tipColor : Math.cos(a) > 0.25 && t > 0.08 ? e.innerColor : e.color;
          this.add(Part.Ear, side, p[0], p[1], p[2], n, color, t, a);
        }
      }
      this.grid(start, rows, cols);
    }
  }

  eyeCentre(side: 1 | -1): Xyz {
    const e = this.design.eye;
    const x = side * e.x;
    return [x, e.y, this.surface.surfaceZ(x, e.y) - e.sink * e.radius];
  }

  /** Lid edge elevation at azimuth `az` (deg) when the middle of the edge sits at `mid` (deg). */
  lidEdge(az: number, mid: number): number {
    const e = this.design.eye;
    const g = Math.pow(Math.cos((Math.PI / 2) * Math.min(1, Math.abs(az) / e.cornerAzimuth)), 0.8);
    return e.corner + (mid - e.corner) * g;
  }

  /** Azimuth (deg) of lid column k: even steps corner to corner, then on to LID_REACH. */
  lidAzimuth(k: number): number {
    const a = this.design.eye.cornerAzimuth;
    const j = k - LID_WRAP_COLS;
    if (j >= 0 && j <= LID_OPEN_COLS) return a * ((2 * j) / LID_OPEN_COLS - 1);
    const past = j < 0 ? -j : j - LID_OPEN_COLS;
    return Math.sign(j) * (a + ((LID_REACH - a) * past) / LID_WRAP_COLS);
  }

  lidRadius(lid: 'upper' | 'lower'): number {
    // The upper lid sits just outside the lower so it passes in front when both meet.
    return this.design.eye.radius * (lid === 'upper' ? 1.16 : 1.13);
  }

  /** A point on a lid sphere at elevation `el` and azimuth `az` (degrees, eye frame). */
  lidPoint(side: 1 | -1, lid: 'upper' | 'lower', el: number, az: number, out: Xyz): Xyz {
    const e = this.design.eye;
    const r = this.lidRadius(lid);
    let x = Math.cos(el * DEG) * Math.sin(az * DEG);
    let y = Math.sin(el * DEG);
    let z = Math.cos(el * DEG) * Math.cos(az * DEG);
    // Slant (outer corner up for +tilt), then the eye's outward turn.
    const roll = side * e.tiltRad;
    [x, y] = [x * Math.cos(roll) - y * Math.sin(roll), x * Math.sin(roll) + y * Math.cos(roll)];
    const yaw = side * e.yawRad;
    [x, z] = [x * Math.cos(yaw) + z * Math.sin(yaw), -x * Math.sin(yaw) + z * Math.cos(yaw)];
    const c = this.eyeCentre(side);
    out[0] = c[0] + r * x;
    out[1] = c[1] + r * y;
    out[2] = c[2] + r * z;
    return out;
  }

  /** Lid elevation of row `t` (0 = pole, 1 = edge) at azimuth `az` with the edge's middle at `mid`. */
  lidElevation(lid: 'upper' | 'lower', t: number, az: number, mid: number): number {
    const pole = lid === 'upper' ? 90 : -90;
    return pole + t * (this.lidEdge(az, mid) - pole);
  }

  lids(): void {
    const e = this.design.eye;
    const base = skinColourAt(this.design.skin.base, this.design.skin.zones, e.x, e.y + e.radius, 1);
    const lidColour = mixHex(base, 0x000000, 0.04);
    const p: Xyz = [0, 0, 0];
    for (const side of [1, -1] as const) {
      const c = this.eyeCentre(side);
      for (const lid of ['upper', 'lower'] as const) {
        const start = this.mark(lid === 'upper' ? Part.UpperLid : Part.LowerLid, side);
        for (const t of LID_ROWS_T) {
          for (let k = 0; k <= LID_COLS; k++) {
            const az = this.lidAzimuth(k);
            this.lidPoint(side, lid, this.lidElevation(lid, t, az, lid === 'upper' ? e.upper : e.lower), az, p);
            const color = t >= 0.95 ? e.lashColor : lidColour;
            this.add(lid === 'upper' ? Part.UpperLid : Part.LowerLid, side, p[0], p[1], p[2], [p[0] - c[0], p[1] - c[1], p[2] - c[2]], color, t, az);
          }
        }
        this.grid(start, LID_ROWS_T.length - 1, LID_COLS);
      }
    }
  }

  /** A vertex riding the skin at (x, y), `lift` out along the surface normal. */
  private rider(p: PartId, side: number, x: number, y: number, lift: number, color: number, a: number, b: number): void {
    const n = this.surface.frontNormal(x, y, [0, 0, 0]);
    const z = this.surface.surfaceZ(x, y);
    this.add(p, side, x + lift * n[0], y + lift * n[1], z + lift * n[2], n, color, a, b);
  }

  brows(): void {
    const b = this.design.brow;
    for (const side of [1, -1] as const) {
      const start = this.mark(Part.Brow, side);
      for (const v of BROW_ROWS_V) {
        for (let c = 0; c <= BROW_COLS; c++) {
          const u = c / BROW_COLS;
          const x = b.inner[0] + (b.outer[0] - b.inner[0]) * u;
          const th = b.thickness * (1 + (b.outerThickness - 1) * u) * (0.4 + 0.6 * Math.pow(Math.sin(Math.PI * (0.06 + 0.88 * u)), 0.5));
          const y = b.inner[1] + (b.outer[1] - b.inner[1]) * u + b.arch * Math.sin(Math.PI * u) + v * th;
          this.rider(Part.Brow, side, side * x, y, b.lift * (0.45 + 0.55 * (1 - v * v)), b.color, u, v);
        }
      }
      this.grid(start, BROW_ROWS_V.length - 1, BROW_COLS);
    }
  }

  mouthParts(): void {
    const m = this.design.mouth;
    const f = this.mouth;
    const lift = 0.008;
    const start = this.mark(Part.MouthInterior, 0);
    for (const v of INTERIOR_ROWS_V) {
      const color =
        m.teethColor !== null && v >= 0.32 && v <= 0.86 ? m.teethColor : m.tongueColor !== null && v >= -0.88 && v <= -0.5 ? m.tongueColor : m.interiorColor;
      for (let c = 0; c <= MOUTH_COLS; c++) {
        const u = -1 + (2 * c) / MOUTH_COLS;
        const x = u * m.width;
        this.rider(Part.MouthInterior, Math.sign(u), x, f.lineY(x) + v * (v >= 0 ? m.upper : m.lower) * f.env(u), lift * 0.5, color, u, v);
      }
    }
    this.grid(start, INTERIOR_ROWS_V.length - 1, MOUTH_COLS);
    // Where the lips meet: a darker line, so a closed mouth still reads.
    const seam = mixHex(m.lipColor, m.interiorColor, 0.55);
    for (const [p, dir, h] of [[Part.UpperLip, 1, m.upper], [Part.LowerLip, -1, m.lower]] as const) {
      const lipStart = this.mark(p, 0);
      for (const v of LIP_ROWS_V) {
        for (let c = 0; c <= MOUTH_COLS; c++) {
          const u = -1 + (2 * c) / MOUTH_COLS;
          const x = u * m.width;
          this.rider(p, Math.sign(u), x, f.lineY(x) + dir * v * h * f.env(u), lift * (1 + 0.8 * Math.sin(Math.PI * v)), v === 0 ? seam : m.lipColor, u, v);
        }
      }
      this.grid(lipStart, LIP_ROWS_V.length - 1, MOUTH_COLS);
    }
  }

  blush(): void {
    const b = this.design.blush;
    if (!b) return;
    const segments = 24;
    for (const side of [1, -1] as const) {
      const start = this.mark(Part.Blush, side);
      for (const ring of [0, 0.55, 1]) {
        for (let s = 0; s <= segments; s++) {
          const a = (2 * Math.PI * s) / segments;
          const x = side * b.x + ring * b.radii[0] * Math.cos(a);
          const y = b.y + ring * b.radii[1] * Math.sin(a);
          // Fades into the skin at the rim: vertex colours do the soft edge.
          const skin = skinColourAt(this.design.skin.base, this.design.skin.zones, x, y, 1);
          this.rider(Part.Blush, side, x, y, 0.004, mixHex(b.color, skin, ring * ring), ring, a);
        }
      }
      this.grid(start, 2, segments);
    }
  }
}
