/**
 * Headless batch mode (`npm run analyze`): one record per decoded frame of the generated .mp4,
 * the face found in (nearly) every frame, and the same output from run to run.
 */
import { expect, test } from '@playwright/test';
import fs from 'node:fs';
import path from 'node:path';
// The analyze command's own implementation, not a copy.
import { analyze } from '../scripts/lib/analyze.mjs';
import { analysisFor } from '../scripts/lib/evalCache.mjs';
import { groundTruth, NEUTRAL_PNG, PERFORMER, ROOT, takeInfo, takeVideo } from './helpers';
import { execFileSync } from 'node:child_process';
import { parseTake, serializeTake } from '../web/src/takes/validate';

const readJsonl = (file: string) => fs.readFileSync(file, 'utf8').trim().split('\n').map((l) => JSON.parse(l));

test('analyze writes one record per frame of a generated take, and the landmarker sees its jaw-open performances when they happen', async ({}, testInfo) => {
  test.setTimeout(1_800_000);
  // The same analysis `npm run eval` makes of this take (cached in .cache/eval): it is made once
  // for the whole suite, here or in eval.spec.ts, whichever runs first.
  const out = await analysisFor(takeVideo('test1'), { features: 'geometry' });
  const records = readJsonl(out);
  const frames = takeInfo('test1').frames;
  expect(records).toHaveLength(frames);
  expect(records.map((r) => r.frame)).toEqual(records.map((_, i) => i));
  // Timestamps come from the file: 30 fps, strictly increasing.
  for (let i = 1; i < records.length; i++) expect(records[i].timestampMs).toBeGreaterThan(records[i - 1].timestampMs);
  expect(records[30].timestampMs).toBeCloseTo(1000, 0);
  const withFace = records.filter((r) => r.faceCount >= 1 && r.landmarks?.length === 478 && Object.keys(r.blendshapes ?? {}).length === 52);
  expect(withFace.length / records.length).toBeGreaterThan(0.98);
  expect(records[0].headPose).not.toBeNull();
  expect(records[0].rig).not.toBeNull();

  // Against the ground truth, on the file's own timestamps: the landmarker's jawOpen is up inside
  // each jaw-open interval and rises with the performance's intensity; it is down between performances.
  const jawAt = (r: { blendshapes?: Record<string, number> }) => r.blendshapes?.jawOpen ?? NaN;
  const median = (xs: number[]) => xs.slice().sort((a, b) => a - b)[Math.floor(xs.length / 2)];
  const csv = fs.readFileSync(path.join(PERFORMER, 'test1.csv'), 'utf8').trim().split('\n').slice(1).map((l) => l.split(','));
  const jaws = csv.filter(([label]) => label === 'jaw_open').map(([, s, e, intensity]) => ({ startS: Number(s), endS: Number(e), intensity: Number(intensity) }));
  expect(jaws.length).toBeGreaterThanOrEqual(3);
  const inside = jaws.map((iv) => median(records.filter((r) => r.timestampMs / 1000 > iv.startS && r.timestampMs / 1000 < iv.endS).map(jawAt)));
  testInfo.annotations.push({ type: 'jawOpen by intensity', description: jaws.map((iv, i) => `${iv.intensity}: ${inside[i].toFixed(2)}`).join(', ') });
  const byIntensity = jaws.map((iv, i) => [iv.intensity, inside[i]]).sort((a, b) => a[0] - b[0]);
  for (let i = 1; i < byIntensity.length; i++) expect(byIntensity[i][1], `jawOpen at intensity ${byIntensity[i][0]} vs ${byIntensity[i - 1][0]}`).toBeGreaterThan(byIntensity[i - 1][1]);
  expect(Math.max(...inside), 'jawOpen at full intensity').toBeGreaterThan(0.3);
  const gt = groundTruth('test1');
  const neutral = records.filter((r) => gt.every((g) => r.timestampMs / 1000 < g.startS - 0.5 || r.timestampMs / 1000 > g.endS + 0.5)).map(jawAt);
  expect(neutral.length).toBeGreaterThan(100);
  expect(median(neutral), 'jawOpen between performances (talking included)').toBeLessThan(0.1);
});

test('analyze is reproducible and handles images and bad input', async ({}, testInfo) => {
  test.setTimeout(300_000);
  const a = testInfo.outputPath('a.jsonl');
  const b = testInfo.outputPath('b.jsonl');
  await analyze(takeVideo('train'), a, { maxFrames: 45 });
  await analyze(takeVideo('train'), b, { maxFrames: 45 });
  expect(fs.readFileSync(a, 'utf8')).toBe(fs.readFileSync(b, 'utf8'));
  expect(readJsonl(a)).toHaveLength(45);

  // A folder of images, in name order, at the given frame rate.
  const dir = testInfo.outputPath('frames');
  fs.mkdirSync(dir);
  fs.copyFileSync(NEUTRAL_PNG, path.join(dir, 'f2.png'));
  fs.copyFileSync(NEUTRAL_PNG, path.join(dir, 'f10.png'));
  const img = testInfo.outputPath('img.jsonl');
  await analyze(dir, img, { fps: 10 });
  const recs = readJsonl(img);
  expect(recs.map((r) => r.timestampMs)).toEqual([0, 100]);
  expect(recs.every((r) => r.faceCount === 1)).toBe(true);

  await expect(analyze(testInfo.outputPath('missing.mp4'), testInfo.outputPath('x.jsonl'))).rejects.toThrow(/does not exist/);
  const notVideo = testInfo.outputPath('notes.mp4');
  fs.writeFileSync(notVideo, 'this is not a video');
  await expect(analyze(notVideo, testInfo.outputPath('y.jsonl'))).rejects.toThrow(/no video stream/);
  expect(fs.existsSync(testInfo.outputPath('y.jsonl'))).toBe(false);
});

test('analyze --take writes the video as a take that both validators accept', async ({}, testInfo) => {
  test.setTimeout(300_000);
  const takePath = testInfo.outputPath('take.json');
  const { frames } = await analyze(takeVideo('train'), null, { take: takePath, features: 'geometry', maxFrames: 60, character: 'cutout:robot' });
  const text = fs.readFileSync(takePath, 'utf8');
  const take = parseTake(text); // the browser's rules (web/src/takes/validate.ts)
  expect(serializeTake(take)).toBe(text); // written in the canonical form
  expect(frames).toBe(60);
  expect(take.frames).toHaveLength(60);
  expect(take.source).toMatchObject({ kind: 'file', label: 'train.mp4' });
  expect(take.source.widthPx).toBeGreaterThan(0);
  expect(take.character).toEqual({ kind: 'cutout', id: 'robot' });
  expect(take.fps).toBeCloseTo(30, 0);
  expect(take.durationMs).toBeCloseTo(2000, -1);
  // Geometric features are kept on the tracked frames, so the take can be re-decoded.
  const tracked = take.frames.filter((f) => f.face && f.features?.eq5?.length === 10 && f.features?.blendshapes?.length === 52);
  expect(tracked.length / take.frames.length).toBeGreaterThan(0.95);
  expect(take.track.segments[take.track.segments.length - 1].endMs).toBe(take.durationMs);
  // The Python reference accepts it too (the server's import runs the same check).
  const said = execFileSync(path.join(ROOT, '.venv/bin/python'), ['-m', 'server.take_format', 'check', takePath], { cwd: ROOT, encoding: 'utf8' });
  expect(said).toContain('valid take, 60 frames');

  await expect(analyze(takeVideo('train'), null, { take: testInfo.outputPath('x.json'), maxFrames: 2, character: 'nobody' })).rejects.toThrow(
    /unknown character "nobody"; choose one of cutout:fox/,
  );
  expect(fs.existsSync(testInfo.outputPath('x.json'))).toBe(false);
});
