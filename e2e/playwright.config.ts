/**
 * End-to-end tests: the real app (Python server + built web app) in Debian's headless Chromium,
 * driven by Playwright with a generated performance as the fake webcam. No browser download:
 * executablePath points at /usr/bin/chromium.
 */
import { defineConfig } from '@playwright/test';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
// The same flags as every other headless run (analyze, bench).
import { BASE_FLAGS, CHROMIUM } from '../scripts/lib/chromium.mjs';

const ROOT = path.resolve(import.meta.dirname, '..');
export const PORT = Number(process.env.MIMIC_E2E_PORT ?? 8765);
// The fake camera plays one of the astronaut's takes in a loop (npm run fixture makes them).
const clip = (take: string) => path.join(ROOT, '.cache', 'fixtures', 'performers', 'astronaut', `${take}.y4m`);
// The canonical fixture's calibration take: the seven canonical expressions held in turn (npm run fixture).
const CANONICAL_TAKE = path.join(ROOT, '.cache', 'fixtures', 'canonical', 'astronaut', 'calibration.y4m');
// Exported through the environment so specs (run in worker processes that load this file again) see the same folder.
const dataDir = process.env.MIMIC_E2E_DATA_DIR ?? (process.env.MIMIC_E2E_DATA_DIR = fs.mkdtempSync(path.join(os.tmpdir(), 'mimic-e2e-data-')));


const chromium = (extra: string[]) => ({
  browserName: 'chromium' as const,
  launchOptions: { executablePath: CHROMIUM, args: [...BASE_FLAGS, ...extra] },
});

// Timeouts are generous on purpose and the tests wait on state (frames processed, progress), not
// on the clock: on a machine 3x slower, or under MIMIC_E2E_SLOW=4, a test takes longer, not fails.
const cameraFile = (file: string) => chromium(['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream', `--use-file-for-fake-video-capture=${file}`]);
const camera = (take: string) => cameraFile(clip(take));

export default defineConfig({
  testDir: '.',
  outputDir: path.join(ROOT, 'e2e', 'results'),
  timeout: 300_000,
  expect: { timeout: 60_000 },
  workers: 1,
  // A failing test runs once more with video and a trace for the report, and still fails the run
  // (a test that passes only the second time is flaky, and flaky is a failure here). Recording
  // video and traces on every run would take CPU from the pipeline under test.
  retries: 1,
  failOnFlakyTests: true,
  // Under npm test (MIMIC_NO_SKIPS=1) or CI a skipped test fails the run (e2e/noSkipReporter.ts).
  reporter: [['list'], ['html', { outputFolder: path.join(ROOT, 'e2e', 'report'), open: 'never' }], [path.join(ROOT, 'e2e', 'noSkipReporter.ts')]],
  use: {
    baseURL: `http://127.0.0.1:${PORT}`,
    viewport: { width: 1280, height: 900 },
    trace: 'on-first-retry',
    video: 'on-first-retry',
  },
  projects: [
    // Puppeteering from the webcam: the cutout and mesh characters and the semantic face (seed 003)
    // and the stylised characters follow the training take (every expression once at full
    // intensity, a 16 s loop).
    { name: 'camera', testMatch: /(live|characters|face-model)\.spec\.ts/, use: camera('train') },
    // A test take as the webcam (other intensities and speeds, blinks, talking; 41 s): canonical
    // expressions, custom expressions (clips uploaded, a take recorded, the performance
    // recognised) and takes (recorded, edited, exported, imported).
    { name: 'performance', testMatch: /(canonical|expressions|takes)\.spec\.ts/, use: camera('test1') },
    // Canonical expressions performed in turn: perceptual retargeting (seed 001).
    { name: 'canonical-camera', testMatch: /retarget\.spec\.ts/, use: cameraFile(CANONICAL_TAKE) },
    // Files, the expression-database review grid, and other sites' pages refused (no camera needed).
    { name: 'files', testMatch: /(files|character-review|access)\.spec\.ts/, use: chromium(['--use-fake-ui-for-media-stream']) },
    // Batch mode launches its own Chromium through the analyze command, the expression databases
    // through the characters:db command.
    { name: 'batch', testMatch: /(batch|eval|character-database)\.spec\.ts/ },
    // A machine with no camera at all: no fake device, the permission prompt auto-accepted.
    { name: 'no-camera', testMatch: /no-camera\.spec\.ts/, use: chromium(['--use-fake-ui-for-media-stream']) },
    // A camera exists but the person refuses access.
    { name: 'camera-denied', testMatch: /camera-denied\.spec\.ts/, use: chromium(['--use-fake-device-for-media-stream', '--deny-permission-prompts']) },
  ],
  webServer: {
    command: `${path.join(ROOT, '.venv', 'bin', 'python')} -m server --port ${PORT} --data-dir ${dataDir} --log-format text --log-level WARNING`,
    cwd: ROOT,
    url: `http://127.0.0.1:${PORT}/api/health`,
    reuseExistingServer: false,
    timeout: 60_000,
  },
});
