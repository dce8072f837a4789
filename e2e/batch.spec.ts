/**
 * Headless batch mode (`npm run analyze`): one record per decoded frame of the generated .mp4,
 * the face found in (nearly) every frame, and the same output from run to run.
 */
import { expect, test } from '@playwright/test';
import fs from 'node:fs';
import path from 'node:path';
// The analyze command's own implementation, not a copy.
import { analyze } from '../scripts/lib/analyze.mjs';
import { PERFORMANCE, ROOT } from './helpers';
import { execFileSync } from 'node:child_process';
import { parseTake, serializeTake } from '../web/src/takes/validate';

const manifest = () => JSON.parse(fs.readFileSync(path.join(PERFORMANCE, 'manifest.json'), 'utf8'));
const readJsonl = (file: string) => fs.readFileSync(file, 'utf8').trim().split('\n').map((l) => JSON.parse(l));

test('analyze writes one record per frame of the generated video and finds the face in nearly all', async ({}, testInfo) => {
  test.setTimeout(600_000);
  const out = testInfo.outputPath('results.jsonl');
  const { frames } = await analyze(path.join(PERFORMANCE, 'performance.mp4'), out);
  const records = readJsonl(out);
  expect(frames).toBe(manifest().frame_count);
  expect(records).toHaveLength(manifest().frame_count);
  expect(records.map((r) => r.frame)).toEqual(records.map((_, i) => i));
  // Timestamps come from the file: 30 fps, strictly increasing.
  for (let i = 1; i < records.length; i++) expect(records[i].timestampMs).toBeGreaterThan(records[i - 1].timestampMs);
  expect(records[30].timestampMs).toBeCloseTo(1000, 0);
  const withFace = records.filter((r) => r.faceCount >= 1 && r.landmarks?.length === 478 && Object.keys(r.blendshapes ?? {}).length === 52);
  expect(withFace.length / records.length).toBeGreaterThan(0.98);
  expect(records[0].headPose).not.toBeNull();
  expect(records[0].rig).not.toBeNull();
});

test('analyze is reproducible and handles images and bad input', async ({}, testInfo) => {
  test.setTimeout(300_000);
  const a = testInfo.outputPath('a.jsonl');
  const b = testInfo.outputPath('b.jsonl');
  await analyze(path.join(PERFORMANCE, 'performance.mp4'), a, { maxFrames: 45 });
  await analyze(path.join(PERFORMANCE, 'performance.mp4'), b, { maxFrames: 45 });
  expect(fs.readFileSync(a, 'utf8')).toBe(fs.readFileSync(b, 'utf8'));
  expect(readJsonl(a)).toHaveLength(45);

  // A folder of images, in name order, at the given frame rate.
  const dir = testInfo.outputPath('frames');
  fs.mkdirSync(dir);
  fs.copyFileSync(path.join(PERFORMANCE, 'astronaut_neutral.png'), path.join(dir, 'f2.png'));
  fs.copyFileSync(path.join(PERFORMANCE, 'astronaut_neutral.png'), path.join(dir, 'f10.png'));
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
  const { frames } = await analyze(path.join(PERFORMANCE, 'performance.mp4'), null, { take: takePath, features: 'geometry', maxFrames: 60, character: 'cutout:robot' });
  const text = fs.readFileSync(takePath, 'utf8');
  const take = parseTake(text); // the browser's rules (web/src/takes/validate.ts)
  expect(serializeTake(take)).toBe(text); // written in the canonical form
  expect(frames).toBe(60);
  expect(take.frames).toHaveLength(60);
  expect(take.source).toMatchObject({ kind: 'file', label: 'performance.mp4' });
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

  await expect(analyze(path.join(PERFORMANCE, 'performance.mp4'), null, { take: testInfo.outputPath('x.json'), maxFrames: 2, character: 'nobody' })).rejects.toThrow(
    /unknown character "nobody"; choose one of cutout:fox/,
  );
  expect(fs.existsSync(testInfo.outputPath('x.json'))).toBe(false);
});
