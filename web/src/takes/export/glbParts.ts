/**
 * Pieces every GLB writer of a take uses (glb.ts for Mochi and the face mesh, stylisedGlb.ts for
 * Pip, Grumbold and Fennick): a glTF primitive from a three.js geometry, a plain material, and the
 * animation's time axis.
 */
import type { Take } from '../format';
import type { GlbBuilder } from './glbWriter';
import { linearColor } from './glbWriter';

/** What any three.js geometry offers (read without importing three.js here). */
export interface GeometryLike {
  getAttribute(name: string): { array: ArrayLike<number> } | undefined;
  getIndex(): { array: ArrayLike<number> } | null;
  morphAttributes: Record<string, { array: ArrayLike<number>; name: string }[] | undefined>;
  dispose(): void;
}

export function f32(a: ArrayLike<number>): Float32Array {
  return a instanceof Float32Array ? a : Float32Array.from(a);
}

function indices(a: ArrayLike<number>, vertexCount: number): Uint16Array | Uint32Array {
  if (a instanceof Uint16Array || a instanceof Uint32Array) return a;
  return vertexCount <= 0xffff ? Uint16Array.from(a) : Uint32Array.from(a);
}

/**
 * A glTF primitive from a geometry (position, normal, optional colour, indices; its morph targets
 * with `withMorphs`; JOINTS_0 / WEIGHTS_0 from skinIndex / skinWeight with `withSkin`).
 */
export function primitive(b: GlbBuilder, g: GeometryLike, material: number, withMorphs: boolean, withSkin = false): Record<string, unknown> {
  const pos = f32(g.getAttribute('position')!.array);
  const attributes: Record<string, number> = { POSITION: b.accessor(pos, 'VEC3', { minMax: true, target: 'vertex' }) };
  const nrm = g.getAttribute('normal');
  if (nrm) attributes.NORMAL = b.accessor(f32(nrm.array), 'VEC3', { target: 'vertex' });
  const col = g.getAttribute('color');
  if (col) attributes.COLOR_0 = b.accessor(f32(col.array), 'VEC3', { target: 'vertex' });
  if (withSkin) {
    const joints = g.getAttribute('skinIndex')!.array;
    attributes.JOINTS_0 = b.accessor(joints instanceof Uint16Array ? joints : Uint16Array.from(joints), 'VEC4', { target: 'vertex' });
    attributes.WEIGHTS_0 = b.accessor(f32(g.getAttribute('skinWeight')!.array), 'VEC4', { target: 'vertex' });
  }
  // No UVs: the characters have no textures (colours are per vertex and per material).
  const p: Record<string, unknown> = { attributes, material, mode: 4 };
  const idx = g.getIndex();
  if (idx) p.indices = b.accessor(indices(idx.array, pos.length / 3), 'SCALAR', { target: 'index' });
  if (withMorphs) {
    p.targets = (g.morphAttributes.position ?? []).map((m) => ({ POSITION: b.accessor(f32(m.array), 'VEC3', { minMax: true, target: 'vertex' }) }));
  }
  return p;
}

export function material(name: string, hex: number, extra: Record<string, unknown> = {}) {
  return { name, pbrMetallicRoughness: { baseColorFactor: linearColor(hex), metallicFactor: 0, roughnessFactor: 0.8 }, ...extra };
}

export function frameTimes(take: Take): Float32Array {
  return Float32Array.from(take.frames, (f) => f.tMs / 1000);
}

