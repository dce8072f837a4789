import { Mesh, MeshBasicMaterial, type BufferAttribute } from 'three';
import { describe, expect, it } from 'vitest';
import { BLENDSHAPE_NAMES } from '../../geometry/blendshapes';
import { sourceBlendshapeFor } from './blendshapeMorphs';
import { MOCHI_MORPH_TARGETS, buildMochiHeadGeometry } from './mochiGeometry';

const geometry = buildMochiHeadGeometry();
const base = geometry.getAttribute('position') as BufferAttribute;
const morphs = geometry.morphAttributes.position as BufferAttribute[];

/** Summed displacement of a morph on vertices with x > 0.05 and x < -0.05 (character left / right). */
function sideMotion(name: string): { left: number; right: number } {
  const m = morphs.find((a) => a.name === name)!;
  let left = 0;
  let right = 0;
  for (let i = 0; i < m.count; i++) {
    const d = Math.hypot(m.getX(i), m.getY(i), m.getZ(i));
    if (base.getX(i) > 0.05) left += d;
    else if (base.getX(i) < -0.05) right += d;
  }
  return { left, right };
}

describe('buildMochiHeadGeometry', () => {
  it('carries one relative morph target per listed name, each a blendshape name', () => {
    expect(geometry.morphTargetsRelative).toBe(true);
    expect(morphs.map((a) => a.name)).toEqual([...MOCHI_MORPH_TARGETS]);
    for (const name of MOCHI_MORPH_TARGETS) {
      expect(BLENDSHAPE_NAMES).toContain(name);
      expect(sourceBlendshapeFor(name)).not.toBeNull();
    }
    for (const m of morphs) expect(m.count).toBe(base.count);
  });

  it('fills morphTargetDictionary on a Mesh with the blendshape names', () => {
    const mesh = new Mesh(geometry, new MeshBasicMaterial());
    expect(Object.keys(mesh.morphTargetDictionary!).sort()).toEqual([...MOCHI_MORPH_TARGETS].sort());
    expect(mesh.morphTargetInfluences).toHaveLength(MOCHI_MORPH_TARGETS.length);
  });

  it('has finite geometry, in-range indices and a non-zero displacement for every target', () => {
    expect((base.array as Float32Array).every(Number.isFinite)).toBe(true);
    const index = geometry.getIndex()!;
    for (let i = 0; i < index.count; i++) expect(index.getX(i)).toBeLessThan(base.count);
    for (const m of morphs) {
      expect((m.array as Float32Array).every(Number.isFinite)).toBe(true);
      let max = 0;
      for (let i = 0; i < m.array.length; i++) max = Math.max(max, Math.abs(m.array[i]));
      expect(max, m.name).toBeGreaterThan(0.01);
    }
  });

  it('moves only the named side for sided targets ("Left" = the character\'s own left, +x)', () => {
    for (const name of ['eyeBlinkLeft', 'browDownLeft', 'mouthSmileLeft', 'cheekSquintLeft', 'eyeWideLeft']) {
      const s = sideMotion(name);
      expect(s.left, name).toBeGreaterThan(5 * s.right);
      const mirrored = sideMotion(name.replace('Left', 'Right'));
      expect(mirrored.right, name).toBeGreaterThan(5 * mirrored.left);
    }
  });

  it('drops the lower face for jawOpen and lifts nothing on the upper face', () => {
    const jaw = morphs.find((a) => a.name === 'jawOpen')!;
    let lowest = 0;
    for (let i = 0; i < jaw.count; i++) {
      if (base.getY(i) > 0) expect(Math.abs(jaw.getY(i))).toBeLessThan(0.06);
      lowest = Math.min(lowest, jaw.getY(i));
    }
    expect(lowest).toBeLessThan(-0.2);
  });
});
