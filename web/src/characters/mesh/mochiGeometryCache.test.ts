import { BufferGeometry, type BufferAttribute } from 'three';
import { describe, expect, it, vi } from 'vitest';

type GeometryModule = typeof import('./mochiGeometry');

/** A fresh copy of the module, so its page-lifetime cache starts empty. */
async function freshModule(): Promise<GeometryModule> {
  vi.resetModules();
  return import('./mochiGeometry');
}

function arrays(g: BufferGeometry): ArrayLike<number>[] {
  return [
    g.getAttribute('position').array,
    g.getAttribute('normal').array,
    g.getAttribute('color').array,
    g.getIndex()!.array,
    ...(g.morphAttributes.position as BufferAttribute[]).map((m) => m.array),
  ];
}

describe('Mochi head data cache', () => {
  it('each geometry owns its buffers: changing or disposing one leaves the next mount as built', async () => {
    const m = await freshModule();
    const a = m.buildMochiHeadGeometry();
    const first = arrays(a).map((x) => Array.from(x));
    (a.getAttribute('position').array as Float32Array).fill(9);
    (a.morphAttributes.position![0].array as Float32Array).fill(9);
    a.dispose();
    const b = m.buildMochiHeadGeometry();
    expect(arrays(b).map((x) => Array.from(x))).toEqual(first);
    expect(b.morphAttributes.position!.map((x) => x.name)).toEqual([...m.MOCHI_MORPH_TARGETS]);
    expect(b.morphTargetsRelative).toBe(true);
  });

  it('keeps the bounding sphere three computes (morph targets included), per geometry', async () => {
    const m = await freshModule();
    const g = m.buildMochiHeadGeometry();
    const fresh = m.buildMochiHeadGeometry();
    fresh.boundingSphere = null;
    fresh.computeBoundingSphere();
    expect(g.boundingSphere!.radius).toBeCloseTo(fresh.boundingSphere!.radius, 6);
    expect(g.boundingSphere!.center.distanceTo(fresh.boundingSphere!.center)).toBeLessThan(1e-6);
    expect(m.buildMochiHeadGeometry().boundingSphere).not.toBe(g.boundingSphere);
  });

  it('the stepped build hands the thread back between steps and gives the same arrays as the one-go build', async () => {
    const stepped = await freshModule();
    let pauses = 0;
    const pause = () => {
      pauses++;
      return Promise.resolve();
    };
    // Two concurrent callers share one build.
    const [data, again] = await Promise.all([stepped.prepareMochiHeadData(pause, 0), stepped.prepareMochiHeadData(pause, 0)]);
    expect(again).toBe(data);
    // One pause per part and per morph target at a zero budget.
    expect(pauses).toBeGreaterThanOrEqual(stepped.MOCHI_MORPH_TARGETS.length);
    expect(stepped.mochiHeadData()).toBe(data);
    const before = pauses;
    await stepped.prepareMochiHeadData(pause, 0);
    expect(pauses).toBe(before);

    const oneGo = (await freshModule()).mochiHeadData();
    expect(Array.from(data.position)).toEqual(Array.from(oneGo.position));
    expect(Array.from(data.index)).toEqual(Array.from(oneGo.index));
    expect(data.morphs.map((x) => Array.from(x))).toEqual(oneGo.morphs.map((x) => Array.from(x)));
  });
});
