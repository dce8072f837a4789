/**
 * `npm run eval` on the generated performance (seed 000's protocol): features from the headless
 * browser pipeline, one set trained from 1.5 s per expression, scored on the other performances.
 * The issue expects F1 ≥ 0.95 on this easy fixture; the eq. 5 geometric features reach it.
 */
import { expect, test } from '@playwright/test';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { PERFORMANCE, ROOT } from './helpers';

test('eval on the generated performance: eq. 5 features find every performance', async ({}, testInfo) => {
  test.setTimeout(900_000);
  const python = path.join(ROOT, '.venv', 'bin', 'python');
  const made = spawnSync(python, ['-m', 'training.fixtures.eval_manifest'], { cwd: ROOT, encoding: 'utf8' });
  expect(made.status, made.stderr).toBe(0);
  const out = testInfo.outputPath('eval.json');
  const r = spawnSync('node', ['scripts/eval.mjs', path.join(PERFORMANCE, 'eval_manifest.csv'), '--blocks', 'eq5', '--json', out], {
    cwd: ROOT,
    encoding: 'utf8',
    maxBuffer: 64 * 1024 * 1024,
  });
  await testInfo.attach('eval.txt', { body: `${r.stdout}\n${r.stderr}`, contentType: 'text/plain' });
  expect(r.status, r.stderr).toBe(0);
  const report = JSON.parse(fs.readFileSync(out, 'utf8'));
  expect(Object.keys(report.per_subject)).toEqual(['astronaut']);
  const macro = report.overall.macro;
  expect(macro.f1).toBeGreaterThanOrEqual(0.95);
  expect(macro.recall).toBeGreaterThanOrEqual(0.95);
  expect(macro.c_ratio).toBeLessThanOrEqual(0.1);
  // Six expressions, three test performances each.
  expect(Object.keys(report.overall.per_label).sort()).toEqual(['brows_down', 'brows_up', 'jaw_open', 'mouth_left', 'mouth_right', 'smile']);
  expect(report.overall.pooled.ground_truth).toBe(18);
});
