/**
 * The head surface of a stylised design as a function: an ellipsoid with a longer or shorter lower
 * half, a tapered chin and Gaussian bumps pushed out of the front. Head vertices are built from it
 * and every feature that rides the skin (brows, lips, blush) is placed and slid over it, so parts
 * stay on the skin instead of cutting through it. Pure math: no three.js, no DOM.
 */
import type { ColourZone, HeadDesign } from './design';

export function smoothstep(e0: number, e1: number, x: number): number {
  const t = Math.min(1, Math.max(0, (x - e0) / (e1 - e0)));
  return t * t * (3 - 2 * t);
}

export type Xyz = [number, number, number];

export class HeadSurface {
  constructor(readonly design: HeadDesign) {}

  /** How far in x the head is scaled at height sy (−1 chin … 1 crown). */
  private widthScale(sy: number): number {
    return 1 - this.design.taper * smoothstep(0.2, -1, sy);
  }

  /** Bumps only push the front (they fade out towards the ears). */
  private front(sz: number): number {
    return smoothstep(0, 0.5, sz);
  }

  bump(x: number, y: number): number {
    let h = 0;
    for (const b of this.design.bumps) {
      h += b.height * Math.exp(-(((x - b.x) / b.sx) ** 2 + ((y - b.y) / b.sy) ** 2) / 2);
      if (b.mirror) h += b.height * Math.exp(-(((x + b.x) / b.sx) ** 2 + ((y - b.y) / b.sy) ** 2) / 2);
    }
    return h;
  }

  /** The surface point in unit direction (sx, sy, sz) from the head centre. */
  point(sx: number, sy: number, sz: number, out: Xyz): Xyz {
    const d = this.design;
    const y = (sy >= 0 ? d.ryTop : d.ryBottom) * sy;
    const x = d.rx * this.widthScale(sy) * sx;
    out[0] = x;
    out[1] = y;
    out[2] = d.rz * sz + this.bump(x, y) * this.front(sz);
    return out;
  }

  /** z of the front surface at (x, y); the inverse of point() for sz ≥ 0. */
  surfaceZ(x: number, y: number): number {
    const d = this.design;
    const sy = Math.max(-1, Math.min(1, y / (y >= 0 ? d.ryTop : d.ryBottom)));
    const sx = x / (d.rx * this.widthScale(sy));
    const sz = Math.sqrt(Math.max(0, 1 - sx * sx - sy * sy));
    return d.rz * sz + this.bump(x, y) * this.front(sz);
  }

  /** Outward unit normal of the front surface at (x, y). */
  frontNormal(x: number, y: number, out: Xyz): Xyz {
    const e = 1e-3;
    const gx = (this.surfaceZ(x + e, y) - this.surfaceZ(x - e, y)) / (2 * e);
    const gy = (this.surfaceZ(x, y + e) - this.surfaceZ(x, y - e)) / (2 * e);
    const l = Math.hypot(gx, gy, 1);
    out[0] = -gx / l;
    out[1] = -gy / l;
    out[2] = 1 / l;
    return out;
  }

  /** Outward unit normal at the point of direction (sx, sy, sz), by central differences. */
  normalAt(sx: number, sy: number, sz: number, out: Xyz): Xyz {
    // Two tangents of the unit sphere at the direction (any pair spanning it works).
    let ax = sz;
    let az = -sx;
    let l = Math.hypot(ax, az);
    if (l < 1e-6) {
      ax = 1;
      az = 0;
      l = 1;
    }
    ax /= l;
    az /= l;
    const bx = sy * az;
    const by = sz * ax - sx * az;
    const bz = -sy * ax;
    const e = 1e-3;
    const p = (dx: number, dy: number, dz: number, o: Xyz) => {
      const n = Math.hypot(sx + dx, sy + dy, sz + dz);
      return this.point((sx + dx) / n, (sy + dy) / n, (sz + dz) / n, o);
    };
    const a1 = p(e * ax, 0, e * az, [0, 0, 0]);
    const a0 = p(-e * ax, 0, -e * az, [0, 0, 0]);
    const b1 = p(e * bx, e * by, e * bz, [0, 0, 0]);
    const b0 = p(-e * bx, -e * by, -e * bz, [0, 0, 0]);
    const ux = a1[0] - a0[0];
    const uy = a1[1] - a0[1];
    const uz = a1[2] - a0[2];
    const vx = b1[0] - b0[0];
    const vy = b1[1] - b0[1];
    const vz = b1[2] - b0[2];
    let nx = uy * vz - uz * vy;
    let ny = uz * vx - ux * vz;
    let nz = ux * vy - uy * vx;
    const s = nx * sx + ny * sy + nz * sz < 0 ? -1 : 1;
    const nl = Math.hypot(nx, ny, nz) || 1;
    nx *= s / nl;
    ny *= s / nl;
    nz *= s / nl;
    out[0] = nx;
    out[1] = ny;
    out[2] = nz;
    return out;
  }
}

/** Mix two 0xRRGGBB colours in sRGB (t = 0: a, 1: b). */
export function mixHex(a: number, b: number, t: number): number {
  const ch = (shift: number) => Math.round(((a >> shift) & 255) * (1 - t) + ((b >> shift) & 255) * t) << shift;
  return ch(16) | ch(8) | ch(0);
}

/** The skin colour at a head point: the base with each zone blended in by a soft-edged mask. */
export function skinColourAt(base: number, zones: readonly ColourZone[], x: number, y: number, z: number): number {
  let c = base;
  if (z <= 0) return c;
  for (const zone of zones) {
    for (const zx of zone.mirror ? [zone.x, -zone.x] : [zone.x]) {
      const m = Math.exp(-(((x - zx) / zone.sx) ** 2 + ((y - zone.y) / zone.sy) ** 2));
      const t = smoothstep(0.3, 0.6, m);
      if (t > 0) c = mixHex(c, zone.color, t);
    }
  }
  return c;
}
