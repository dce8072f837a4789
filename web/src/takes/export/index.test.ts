// @vitest-environment node
import { describe, expect, it } from 'vitest';
import { makeTestTake } from '../testTake';
import { parseTake, serializeTake } from '../validate';
import { EMPTY_TAKE_MESSAGE, GLB_CUTOUT_MESSAGE, exportTake } from './index';
import { characterKindOf, outputFrameCount, outputFrameTimeMs } from './render';

describe('exportTake', () => {
  it('json: the same bytes as serializeTake, and it imports back', async () => {
    const take = makeTestTake({ frames: 70, noFaceFrames: [3] });
    const r = await exportTake(take, 'json');
    const text = await r.blob.text();
    expect(text).toBe(serializeTake(take));
    expect(parseTake(text)).toEqual(take);
    expect(r.fileName).toBe('Synthetic-take.take.json');
  });

  it('reports progress up to 1 and names the files', async () => {
    const take = makeTestTake({ frames: 200, character: { kind: 'mesh', id: 'mochi' } });
    const seen: number[] = [];
    const csv = await exportTake(take, 'csv', {}, { onProgress: (p) => seen.push(p) });
    expect(csv.fileName).toBe('Synthetic-take_LiveLinkFace.csv');
    expect((await csv.blob.text()).trimEnd().split('\n')).toHaveLength(201);
    expect(seen[0]).toBe(0);
    expect(seen[seen.length - 1]).toBe(1);
    for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThanOrEqual(seen[i - 1]);
    const glb = await exportTake(take, 'glb');
    expect(glb.fileName).toBe('Synthetic-take_mochi.glb');
    expect(glb.blob.size).toBeGreaterThan(1000);
  });

  it('refuses bad input with a clear message and leaves the take unchanged', async () => {
    const take = makeTestTake({ frames: 10 });
    const before = JSON.stringify(take);
    const empty = { ...take, frames: [] };
    for (const format of ['webm', 'png-zip', 'glb', 'csv', 'json'] as const) {
      await expect(exportTake(empty, format)).rejects.toThrow(EMPTY_TAKE_MESSAGE);
    }
    const gone = { ...take, character: { kind: 'cutout' as const, id: 'dragon' } };
    for (const format of ['webm', 'png-zip', 'glb'] as const) {
      await expect(exportTake(gone, format)).rejects.toThrow("character 'dragon' no longer exists: pick another");
    }
    // CSV and JSON do not need the character.
    await expect(exportTake(gone, 'csv')).resolves.toBeDefined();
    await expect(exportTake(take, 'glb', { characterId: 'fox' })).rejects.toThrow(GLB_CUTOUT_MESSAGE);
    await expect(exportTake(take, 'webm', { widthPx: 511 })).rejects.toThrow('width is 511; use an even whole number of pixels from 16 to 3840');
    await expect(exportTake(take, 'png-zip', { background: 'not a colour!' })).rejects.toThrow("background 'not a colour!' is not a colour");
    await expect(exportTake(take, 'gif' as never)).rejects.toThrow("unknown export format 'gif'");
    expect(JSON.stringify(take)).toBe(before);
  });

  it('stops when cancelled', async () => {
    const take = makeTestTake({ frames: 1800 });
    const ac = new AbortController();
    const p = exportTake(take, 'json', {}, { signal: ac.signal, onProgress: (f) => f > 0.1 && ac.abort() });
    await expect(p).rejects.toMatchObject({ name: 'AbortError' });
  });
});

describe('video and PNG frame timing', () => {
  it('one output frame per frame period of the take, evenly spaced at its rate', () => {
    const take = makeTestTake({ frames: 90, fps: 30 });
    expect(outputFrameCount(take)).toBe(90);
    expect(outputFrameTimeMs(take, 45)).toBe(1500);
    // A recording whose median rate is 29.97 fps over 10 s gives 300 frames 33.37 ms apart.
    const ntsc = { ...take, fps: 29.97, durationMs: 10_010 };
    expect(outputFrameCount(ntsc)).toBe(300);
    expect(outputFrameTimeMs(ntsc, 299)).toBeCloseTo(9976.6, 1);
  });
  it('knows which characters exist', () => {
    expect(characterKindOf('fox')).toBe('cutout');
    expect(characterKindOf('mochi')).toBe('mesh');
    expect(characterKindOf('face-mesh')).toBe('mesh');
    expect(characterKindOf('dragon')).toBeNull();
  });
});
