/**
 * The stylised characters' expression databases (`npm run characters:db`, seed 001): rendered in
 * headless Chromium, reproducible from a seed, cached, and measuring what the key poses show.
 */
import { expect, test } from '@playwright/test';
import fs from 'node:fs';
import path from 'node:path';
import { PNG } from 'pngjs';
// The command's own implementation, not a copy.
import { generateDatabases, readManifest } from '../scripts/lib/characterDatabase.mjs';
import { EQ5_NAMES } from '../web/src/features/geometry';

const readJsonl = (file: string) => fs.readFileSync(file, 'utf8').trim().split('\n').map((l) => JSON.parse(l));
const eq5 = (name: (typeof EQ5_NAMES)[number]) => EQ5_NAMES.indexOf(name);

test('each stylised character (mesh and cutout) gets a database: key poses labelled by construction, crops framed on the face, the same from the same seed, cached', async ({}, testInfo) => {
  test.setTimeout(600_000);
  const out = testInfo.outputPath('characters');
  const lines: string[] = [];
  // 56 entries: every expression at every intensity once (28 key poses), then 28 random combinations.
  const first = await generateDatabases({ count: 56, seed: 3, out, log: (l: string) => lines.push(l) });
  expect(first.map((r: { character: string }) => r.character)).toEqual(['pip', 'grumbold', 'fennick', 'fox']);
  expect(first.every((r: { cached: boolean }) => !r.cached)).toBe(true);
  expect(lines.some((l) => /pip: 56\/56 rendered/.test(l))).toBe(true);

  for (const { character, dir } of first) {
    const manifest = readManifest(dir);
    expect(manifest, character).not.toBeNull();
    expect(manifest.count).toBe(56);
    expect(manifest.labels).toMatchObject({ anger: 4, joy: 4, neutral: 4, surprise: 4, unlabelled: 28 });
    const entries = readJsonl(path.join(dir, 'entries.jsonl'));
    expect(entries).toHaveLength(56);
    const n = manifest.neutral.eq5 as number[];
    expect(n).toHaveLength(EQ5_NAMES.length);
    // One expect per property over all entries (Playwright records every expect call as a step).
    expect(entries.filter((e) => e.labelSource !== (e.kind === 'key' ? 'construction' : null)).map((e) => e.index)).toEqual([]);
    expect(entries.filter((e) => e.controls.length !== manifest.controlNames.length || e.landmarks.length !== 2 * manifest.landmarkIndices.length).map((e) => e.index)).toEqual([]);
    // The face sits inside the render and its landmarks inside the crop.
    expect(entries.filter((e) => !e.landmarks.every((v: number, k: number) => v > 0 && v < (k % 2 ? manifest.render.height : manifest.render.width))).map((e) => e.index)).toEqual([]);
    expect(entries.filter((e) => !e.cropLandmarks.every((v: number) => v >= 0 && v <= manifest.crop.size)).map((e) => e.index)).toEqual([]);
    const sizes = new Set(entries.map((e) => {
      const png = PNG.sync.read(fs.readFileSync(path.join(dir, e.crop)));
      return `${png.width}x${png.height}`;
    }));
    expect([...sizes]).toEqual(['112x112']);
    // What the key poses show, measured through the human features' own normalisation (eq. 5
    // relative to the character's neutral), at full intensity.
    const full = (x: string) => entries.find((e) => e.label === x && e.intensity === 1).eq5 as number[];
    const up = (x: string, name: (typeof EQ5_NAMES)[number]) => expect(full(x)[eq5(name)], `${character} ${x} ${name}`).toBeGreaterThan(n[eq5(name)]);
    const down = (x: string, name: (typeof EQ5_NAMES)[number]) => expect(full(x)[eq5(name)], `${character} ${x} ${name}`).toBeLessThan(n[eq5(name)]);
    up('surprise', 'left_eyebrow_height');
    up('surprise', 'right_eyebrow_height');
    up('surprise', 'lower_lip_height');
    down('anger', 'left_eyebrow_height');
    down('anger', 'right_eyebrow_height');
    up('joy', 'left_mouth_corner_width');
    up('joy', 'right_mouth_corner_width');
    up('fear', 'left_eyelid_height');
    down('sadness', 'left_eyelid_height');
    // Crops differ between expressions: the renders are of the poses, not one picture.
    const crop = (x: string) => fs.readFileSync(path.join(dir, entries.find((e) => e.label === x && e.intensity === 1).crop));
    expect(crop('joy').equals(crop('surprise'))).toBe(false);
  }

  // Again with the same options: found in the cache, untouched.
  const before = fs.statSync(path.join(first[0].dir, 'entries.jsonl')).mtimeMs;
  const again = await generateDatabases({ characters: ['pip'], count: 56, seed: 3, out });
  expect(again[0].cached).toBe(true);
  expect(fs.statSync(path.join(first[0].dir, 'entries.jsonl')).mtimeMs).toBe(before);

  // Made afresh elsewhere from the same seed: the same database, byte for byte; another seed differs.
  const [same] = await generateDatabases({ characters: ['pip'], count: 56, seed: 3, out: testInfo.outputPath('again') });
  expect(fs.readFileSync(path.join(same.dir, 'entries.jsonl'), 'utf8')).toBe(fs.readFileSync(path.join(first[0].dir, 'entries.jsonl'), 'utf8'));
  for (const f of ['00000.png', '00030.png']) expect(fs.readFileSync(path.join(same.dir, 'crops', f)).equals(fs.readFileSync(path.join(first[0].dir, 'crops', f)))).toBe(true);
  const [other] = await generateDatabases({ characters: ['pip'], count: 56, seed: 4, out: testInfo.outputPath('other') });
  expect(fs.readFileSync(path.join(other.dir, 'entries.jsonl'), 'utf8')).not.toBe(fs.readFileSync(path.join(first[0].dir, 'entries.jsonl'), 'utf8'));

  // Bad input: a clear message, nothing written.
  await expect(generateDatabases({ characters: ['nobody'], count: 56, out: testInfo.outputPath('bad') })).rejects.toThrow(/no stylised character "nobody"; expected one of pip, grumbold, fennick, fox/);
  await expect(generateDatabases({ characters: ['pip'], count: 3, out: testInfo.outputPath('bad') })).rejects.toThrow(/count must be a whole number of at least 7/);
  expect(fs.existsSync(path.join(testInfo.outputPath('bad'), 'pip'))).toBe(false);
});
