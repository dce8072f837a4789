/**
 * Morph deltas of a stylised head: each control's target is the sum of its design's effects
 * (design.ts MorphEffect), evaluated per vertex on the built arrays. Pure math: no three.js.
 *
 * Parts that ride the skin (brows, mouth, blush, nose) take the skin's own motion at their
 * position, and in-plane moves are re-projected onto the head surface, so features slide over the
 * skin instead of cutting through it. Deltas are relative (morphTargetsRelative).
 */
import type { MorphEffect } from './design';
import { FaceBuilder, Part, type PartId } from './faceParts';
import { smoothstep } from './headShape';

type Sides = readonly (1 | -1)[];
const sidesOf = (side: 1 | -1 | 0): Sides => (side === 0 ? [1, -1] : [side]);

const RIDERS: ReadonlySet<PartId> = new Set([Part.Skin, Part.Brow, Part.Blush, Part.Nose, Part.MouthInterior, Part.UpperLip, Part.LowerLip]);
const MOUTH: ReadonlySet<PartId> = new Set([Part.MouthInterior, Part.UpperLip, Part.LowerLip]);

/** Gaussian falloff. */
function gauss(dx: number, dy: number, sx: number, sy = sx): number {
  return Math.exp(-((dx / sx) ** 2 + (dy / sy) ** 2) / 2);
}

/** One control's deltas over a built head. */
export class MorphPass {
  readonly d: Float32Array;

  constructor(private readonly b: FaceBuilder) {
    this.d = new Float32Array(b.count * 3);
  }

  private x(i: number): number {
    return this.b.pos[3 * i];
  }
  private y(i: number): number {
    return this.b.pos[3 * i + 1];
  }
  private z(i: number): number {
    return this.b.pos[3 * i + 2];
  }

  private addDelta(i: number, dx: number, dy: number, dz: number): void {
    this.d[3 * i] += dx;
    this.d[3 * i + 1] += dy;
    this.d[3 * i + 2] += dz;
  }

  /** Move vertex i by (dx, dy) in the face plane, keeping its height above the skin. */
  private slide(i: number, dx: number, dy: number, forward = 0): void {
    const s = this.b.surface;
    const x = this.x(i);
    const y = this.y(i);
    this.addDelta(i, dx, dy, s.surfaceZ(x + dx, y + dy) - s.surfaceZ(x, y) + forward);
  }

  /** Skin and riders on the visible front (fields placed on the face never reach the back). */
  private frontRider(i: number): boolean {
    return RIDERS.has(this.b.part[i]) && this.z(i) > 0;
  }

  apply(effects: readonly MorphEffect[]): Float32Array {
    for (const e of effects) {
      switch (e.kind) {
        case 'brow':
          this.brow(e);
          break;
        case 'lid':
          this.lid(e);
          break;
        case 'jaw':
          this.jaw(e.amount * this.b.design.mouth.jawRad, 0, 0);
          break;
        case 'jawSlide':
          this.jaw(0, e.dx, e.dz);
          break;
        case 'corner':
          for (const s of sidesOf(e.side)) this.corner(s, e.dx, e.dy, e.drag);
          break;
        case 'upperLip':
          this.upperLip(e.side, e.dy);
          break;
        case 'lowerLip':
          this.lowerLip(e.side, e.dy, e.dz);
          break;
        case 'round':
          this.round(e.squeeze, e.open, e.push);
          break;
        case 'press':
          this.press(e.amount);
          break;
        case 'cheek':
          for (const s of sidesOf(e.side)) this.cheek(s, e.dy, e.puff);
          break;
        case 'nose':
          this.nose(e.side, e.dy, e.widen);
          break;
        case 'ears':
          this.ears(e.pitchRad, e.spreadRad);
          break;
      }
    }
    return this.d;
  }

  private brow(e: Extract<MorphEffect, { kind: 'brow' }>): void {
    for (let i = 0; i < this.b.count; i++) {
      const side = this.b.side[i] as 1 | -1;
      if (this.b.part[i] !== Part.Brow || (e.side !== 0 && side !== e.side)) continue;
      const u = this.b.pa[i];
      const dx = e.inner[0] + (e.outer[0] - e.inner[0]) * u;
      const dy = e.inner[1] + (e.outer[1] - e.inner[1]) * u;
      this.slide(i, side * dx, dy);
    }
  }

  private lid(e: Extract<MorphEffect, { kind: 'lid' }>): void {
    const b = this.b;
    const eye = b.design.eye;
    const part = e.lid === 'upper' ? Part.UpperLid : Part.LowerLid;
    const rest = e.lid === 'upper' ? eye.upper : eye.lower;
    // Both lids close onto a line 40 % of the way up the opening, overlapping by 2° each.
    const meet = eye.lower + 0.4 * (eye.upper - eye.lower) + (e.lid === 'upper' ? -2 : 2);
    const mid = rest + e.close * (meet - rest);
    const p: [number, number, number] = [0, 0, 0];
    for (let i = 0; i < b.count; i++) {
      const side = b.side[i] as 1 | -1;
      if (b.part[i] !== part || (e.side !== 0 && side !== e.side)) continue;
      const az = b.pb[i];
      b.lidPoint(side, e.lid, b.lidElevation(e.lid, b.pa[i], az, mid), az, p);
      this.addDelta(i, p[0] - this.x(i), p[1] - this.y(i), p[2] - this.z(i));
    }
  }

  /** How much vertex i follows the jaw: 1 below the mouth, 0 above, blended across the lips. */
  private jawWeight(i: number): number {
    const b = this.b;
    const part = b.part[i];
    if (!RIDERS.has(part)) return 0;
    const x = this.x(i);
    const hingeZ = b.design.mouth.hinge[1];
    const back = smoothstep(hingeZ - 0.25, hingeZ + 0.25, this.z(i));
    const ramp = (s: number) => 1 - smoothstep(-1, 1, s);
    const f = b.mouth;
    const m = b.design.mouth;
    // Lips hold to their own edge of the band: the upper stays up, the lower goes with the chin.
    if (part === Part.UpperLip) return back * ramp(Math.min(1, (m.upper * f.env(b.pa[i])) / f.halfBand(x, true)));
    if (part === Part.LowerLip) return back * ramp(-Math.min(1, (m.lower * f.env(b.pa[i])) / f.halfBand(x, false)));
    const dy = this.y(i) - f.lineY(x);
    return back * ramp(dy / f.halfBand(x, dy >= 0));
  }

  /** Rotate the jaw about the hinge by `angle` (opens downward) and/or slide it by (dx, dz). */
  private jaw(angle: number, dx: number, dz: number): void {
    const [hy, hz] = this.b.design.mouth.hinge;
    const c = Math.cos(angle);
    const s = Math.sin(angle);
    for (let i = 0; i < this.b.count; i++) {
      const w = this.jawWeight(i);
      if (w <= 0) continue;
      const ry = this.y(i) - hy;
      const rz = this.z(i) - hz;
      this.addDelta(i, w * dx, w * (ry * c - rz * s - ry), w * (ry * s + rz * c - rz + dz));
    }
  }

  /** Weight across the mouth towards one side (u = −1 … 1): the corner most, the centre a little. */
  private sideWeight(u: number, side: 1 | -1 | 0): number {
    return side === 0 ? 1 : smoothstep(-0.6, 0.6, side * u);
  }

  private corner(side: 1 | -1, dx: number, dy: number, drag: number): void {
    const b = this.b;
    const m = b.design.mouth;
    const cx = side * m.width;
    const cy = b.mouth.lineY(cx);
    const sigma = 0.5 * m.width + 0.08;
    for (let i = 0; i < b.count; i++) {
      const part = b.part[i];
      if (MOUTH.has(part)) {
        const w = smoothstep(-0.3, 1, side * b.pa[i]);
        this.slide(i, side * dx * w, dy * w);
      } else if ((part === Part.Skin || part === Part.Blush) && this.z(i) > 0) {
        const g = drag * gauss(this.x(i) - cx, this.y(i) - cy, sigma);
        if (g > 1e-3) this.slide(i, side * dx * g, dy * g);
      }
    }
  }

  private upperLip(side: 1 | -1 | 0, dy: number): void {
    const b = this.b;
    const m = b.design.mouth;
    const top = b.mouth.lineY(0) + m.upper;
    for (let i = 0; i < b.count; i++) {
      const part = b.part[i];
      if (part === Part.UpperLip) {
        const u = b.pa[i];
        this.slide(i, 0, dy * Math.sqrt(b.mouth.env(u)) * this.sideWeight(u, side));
      } else if (part === Part.Skin && this.z(i) > 0) {
        // The skin above the lip bunches up with it; the interior (teeth) stays, so it shows.
        const x = this.x(i);
        const g = gauss(x, this.y(i) - top, 0.8 * m.width + 0.05, 0.08) * this.sideWeight(x / m.width, side);
        if (g > 1e-3) this.slide(i, 0, 0.6 * dy * g);
      }
    }
  }

  private lowerLip(side: 1 | -1 | 0, dy: number, dz: number): void {
    const b = this.b;
    for (let i = 0; i < b.count; i++) {
      if (b.part[i] !== Part.LowerLip) continue;
      const u = b.pa[i];
      const w = Math.sqrt(b.mouth.env(u)) * this.sideWeight(u, side);
      this.slide(i, 0, dy * w, dz * w);
    }
  }

  private round(squeeze: number, open: number, push: number): void {
    const b = this.b;
    const m = b.design.mouth;
    for (let i = 0; i < b.count; i++) {
      const part = b.part[i];
      const x = this.x(i);
      if (MOUTH.has(part)) {
        const u = b.pa[i];
        const env = b.mouth.env(u);
        const v = b.pb[i];
        const apart = part === Part.UpperLip ? 1 : part === Part.LowerLip ? -1 : v;
        this.slide(i, -squeeze * x, open * apart * Math.sqrt(env), push * Math.pow(env, 0.3));
      } else if (part === Part.Skin && this.z(i) > 0) {
        // The skin round the mouth gathers in and out with it.
        const g = gauss(x, this.y(i) - m.y, m.width + 0.06, 0.5 * (m.upper + m.lower) + 0.06);
        if (g > 1e-3) this.slide(i, -0.5 * squeeze * x * g, 0, 0.7 * push * g);
      }
    }
  }

  private press(amount: number): void {
    const b = this.b;
    const m = b.design.mouth;
    for (let i = 0; i < b.count; i++) {
      const part = b.part[i];
      if (part !== Part.UpperLip && part !== Part.LowerLip) continue;
      const h = part === Part.UpperLip ? m.upper : -m.lower;
      this.slide(i, 0, -amount * 0.7 * b.pb[i] * h * b.mouth.env(b.pa[i]));
    }
  }

  /** Centre of the cheek under an eye (where the blush sits, when the design has one). */
  private cheekCentre(side: 1 | -1): [number, number] {
    const { blush, eye } = this.b.design;
    return blush ? [side * blush.x, blush.y] : [side * eye.x * 1.15, eye.y - eye.radius * 1.9];
  }

  private cheek(side: 1 | -1, dy: number, puff: number): void {
    const b = this.b;
    const [cx, cy] = this.cheekCentre(side);
    const sigma = b.design.eye.radius * 0.9 + 0.1;
    const n: [number, number, number] = [0, 0, 0];
    for (let i = 0; i < b.count; i++) {
      if (!this.frontRider(i)) continue;
      const x = this.x(i);
      const y = this.y(i);
      const g = gauss(x - cx, y - cy, sigma);
      if (g < 1e-3) continue;
      this.slide(i, 0, dy * g);
      if (puff !== 0) {
        b.surface.frontNormal(x, y, n);
        this.addDelta(i, puff * g * n[0], puff * g * n[1], puff * g * n[2]);
      }
    }
  }

  private nose(side: 1 | -1 | 0, dy: number, widen: number): void {
    const b = this.b;
    const [cx, cy] = b.noseCentre();
    const r = b.design.nose.radii;
    const eyeY = b.design.eye.y;
    const sigma = Math.max(r[0], r[1]) * 1.4;
    for (let i = 0; i < b.count; i++) {
      const part = b.part[i];
      const x = this.x(i);
      const y = this.y(i);
      if (part === Part.Nose) {
        const w = side === 0 ? 1 : smoothstep(-1.2, 1.2, (side * (x - cx)) / r[0]);
        this.addDelta(i, widen * (x - cx) * w, dy * w, 0);
      } else if (this.frontRider(i) && !MOUTH.has(part)) {
        // Skin round the nose goes with it, and the bridge wrinkles up a little.
        const sw = side === 0 ? 1 : smoothstep(-0.1, 0.1, side * x);
        const g = 0.8 * gauss(x - cx, y - cy, sigma) + 0.4 * gauss(x, y - (cy + 0.6 * (eyeY - cy)), 0.12);
        if (g * sw > 1e-3) this.slide(i, 0, dy * g * sw);
      }
    }
  }

  private ears(pitch: number, spread: number): void {
    const b = this.b;
    for (let i = 0; i < b.count; i++) {
      if (b.part[i] !== Part.Ear) continue;
      const side = b.side[i] as 1 | -1;
      const [px, py, pz] = b.earBase(side);
      // About the base: pitch round x (tip forward), then spread round z (tip outward).
      let ry = this.y(i) - py;
      let rz = this.z(i) - pz;
      let rx = this.x(i) - px;
      [ry, rz] = [ry * Math.cos(pitch) - rz * Math.sin(pitch), ry * Math.sin(pitch) + rz * Math.cos(pitch)];
      const a = -side * spread;
      [rx, ry] = [rx * Math.cos(a) - ry * Math.sin(a), rx * Math.sin(a) + ry * Math.cos(a)];
      this.addDelta(i, px + rx - this.x(i), py + ry - this.y(i), pz + rz - this.z(i));
    }
  }
}
