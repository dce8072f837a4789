/**
 * `npm run eval` end to end: the real command (headless browser analyses, then
 * recognition.evaluation.run) on the generated fixtures, checked on what a user reads in the
 * terminal and in --json. Analyses are cached in .cache/eval (scripts/lib/evalCache.mjs), so the
 * tests below share them: the canonical, comparison and blended runs analyse Grace Hopper's faces
 * once per network, and a second run of the spec only scores.
 */
import { expect, test, type TestInfo } from '@playwright/test';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { FIXTURES, ROOT } from './helpers';

const CANONICAL = path.join(FIXTURES, 'canonical', 'hopper');
const CANONICAL_LABELS = ['anger', 'disgust', 'fear', 'joy', 'neutral', 'sadness', 'surprise'];
// 3 poses x (neutral + 6 expressions x 3 intensities), and the clip's six performances.
const STILLS = 57;

async function runEval(args: string[], testInfo: TestInfo, name: string) {
  const out = testInfo.outputPath(`${name}.json`);
  const r = spawnSync('node', ['scripts/eval.mjs', ...args, '--json', out], { cwd: ROOT, encoding: 'utf8', maxBuffer: 64 * 1024 * 1024 });
  await testInfo.attach(`${name}.txt`, { body: `${r.stdout}\n${r.stderr}`, contentType: 'text/plain' });
  expect(r.status, r.stderr).toBe(0);
  return { stdout: r.stdout, report: JSON.parse(fs.readFileSync(out, 'utf8')) };
}

test('custom expressions: a set trained on the astronaut\'s training take finds the performances of her first test take', async ({}, testInfo) => {
  test.setTimeout(1_200_000);
  // The astronaut's manifest without its second test take: test1 holds every expression at each
  // of the three intensities (mixed speeds), and its analysis is the one batch.spec.ts makes, so
  // the suite analyses only the 16 s training take for this test. `npm run eval` on the whole
  // manifest (both test takes) is the number the notes report.
  const full = path.join(FIXTURES, 'performers', 'astronaut', 'eval_manifest.csv');
  const [header, ...rows] = fs.readFileSync(full, 'utf8').trim().split('\n');
  const manifest = testInfo.outputPath('eval_manifest.test1.csv');
  const absolute = (row: string) => `${path.join(path.dirname(full), row.slice(0, row.indexOf(',')))}${row.slice(row.indexOf(','))}`;
  fs.writeFileSync(manifest, `${[header, ...rows.filter((r) => !r.startsWith('test2.mp4,')).map(absolute)].join('\n')}\n`);
  const { report } = await runEval([manifest, '--blocks', 'eq5'], testInfo, 'custom');
  expect(Object.keys(report.per_subject)).toEqual(['astronaut']);
  expect(report.per_subject.astronaut.recogniser).toBe('custom');
  // Six expressions, each performed three times in the test take (intensities 0.5, 0.75, 1.0).
  expect(Object.keys(report.overall.per_label).sort()).toEqual(['brows_down', 'brows_up', 'jaw_open', 'mouth_left', 'mouth_right', 'smile']);
  expect(report.overall.pooled.ground_truth).toBe(18);
  // Measured at macro F1 0.73, recall 0.83, C-Ratio 0.56 (pooled: 15 of 18 found, 25 detections;
  // most false alarms are jaw_open during the talking) with eq. 5 alone on this take: intensities
  // down to 0.5, fast performances, blinks and talking between. The bars sit 0.1-0.2 below (a
  // C-Ratio of 0.75 is about three more false intervals), so they catch a real regression, not the
  // last digit. Batch analyses are deterministic: the same code gives the same numbers.
  const macro = report.overall.macro;
  expect(macro.f1).toBeGreaterThanOrEqual(0.6);
  expect(macro.recall).toBeGreaterThanOrEqual(0.65);
  expect(macro.c_ratio).toBeLessThanOrEqual(0.75);
});

test('--compare-canonical prints face-api and fer side by side on the generated faces', async ({}, testInfo) => {
  test.setTimeout(900_000);
  const { stdout, report } = await runEval([path.join(CANONICAL, 'canonical_manifest.csv'), '--compare-canonical'], testInfo, 'compare');
  const rows = stdout.split('\n').filter((l) => /^(face-api|fer)\s/.test(l));
  expect(rows.map((l) => l.split(/\s+/)[0])).toEqual(['face-api', 'fer']);
  for (const row of rows) {
    // network, image accuracy, correct/total, P, R, F1, C-Ratio, pooled F1, blend W
    const [, acc, counted, ...scores] = row.trim().split(/\s+/);
    expect(acc).toMatch(/^\d\.\d\d$/);
    expect(counted).toMatch(new RegExp(`^\\d+/${STILLS}$`));
    expect(scores).toHaveLength(6);
  }
  expect(report.networks.map((n: { name: string }) => n.name)).toEqual(['face-api', 'fer']);
  for (const n of report.networks) {
    expect(n.report.overall.images).toBe(STILLS);
    expect(n.report.overall.pooled.ground_truth).toBe(6);
  }
});

test('the canonical recogniser on a canonical-only manifest prints accuracy and a confusion matrix', async ({}, testInfo) => {
  test.setTimeout(900_000);
  const { stdout, report } = await runEval([path.join(CANONICAL, 'canonical_manifest.csv')], testInfo, 'canonical');
  expect(stdout).toContain('Subject hopper (canonical recogniser: face-api, HMM-smoothed); 1 video(s), 57 image(s)');
  expect(stdout).toMatch(new RegExp(`images: accuracy \\d\\.\\d\\d \\(\\d+/${STILLS}\\)`));
  // The matrix: a header of the seven labels, then one row per true label whose counts add up.
  const lines = stdout.split('\n');
  const header = lines.findIndex((l) => l.includes('truth \\ predicted'));
  expect(header).toBeGreaterThan(0);
  expect(lines[header].trim().split(/\s+/).slice(3, 3 + CANONICAL_LABELS.length)).toEqual(CANONICAL_LABELS);
  const matrix = lines.slice(header + 1, header + 1 + CANONICAL_LABELS.length).map((l) => l.trim().split(/\s+/));
  expect(matrix.map((r) => r[0])).toEqual(CANONICAL_LABELS);
  const total = matrix.reduce((sum, r) => sum + r.slice(1).reduce((s, v) => s + Number(v), 0), 0);
  expect(total).toBe(STILLS);
  const hopper = report.per_subject.hopper;
  expect(hopper.recogniser).toBe('canonical');
  expect(hopper.network).toBe('face-api');
  expect(hopper.confusion.labels).toEqual(CANONICAL_LABELS);
  // The clip is scored by intervals with the HMM on: six performances, every label reported.
  expect(Object.keys(hopper.per_label).sort()).toEqual(CANONICAL_LABELS.filter((l) => l !== 'neutral'));
  expect(hopper.pooled.ground_truth).toBe(6);
  // The same analyses as the comparison's face-api row: the same numbers.
  expect(stdout).toContain(`images: accuracy ${hopper.accuracy.toFixed(2)}`);
});

test('a calibration take gives the blended recogniser a fitted weight and its cross-validation curve', async ({}, testInfo) => {
  test.setTimeout(900_000);
  const { stdout, report } = await runEval([path.join(CANONICAL, 'calibration_manifest.csv')], testInfo, 'blended');
  const me = report.per_subject['hopper-calibrated'];
  expect(me.recogniser).toBe('blended');
  expect(me.train_labels).toEqual(CANONICAL_LABELS);
  expect(me.blend.fitted).toBe(true);
  expect(me.blend.curve).toHaveLength(21);
  expect(me.blend.weight).toBeGreaterThanOrEqual(0);
  expect(me.blend.weight).toBeLessThanOrEqual(1);
  expect(stdout).toContain(`W = ${me.blend.weight.toFixed(2)}, fitted by cross-validation on the train rows`);
  expect(stdout).toContain("the same test rows at the app's W = 0.35");
  expect(me.images).toBe(STILLS);
  expect(me.pooled.ground_truth).toBe(6);
});
