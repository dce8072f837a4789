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
const FIXTURE = path.join(ROOT, '.cache', 'fixtures', 'performance', 'performance.y4m');
// Exported through the environment so specs (run in worker processes that load this file again) see the same folder.
const dataDir = process.env.MIMIC_E2E_DATA_DIR ?? (process.env.MIMIC_E2E_DATA_DIR = fs.mkdtempSync(path.join(os.tmpdir(), 'mimic-e2e-data-')));


const chromium = (extra: string[]) => ({
  browserName: 'chromium' as const,
  launchOptions: { executablePath: CHROMIUM, args: [...BASE_FLAGS, ...extra] },
});

export default defineConfig({
  testDir: '.',
  outputDir: path.join(ROOT, 'e2e', 'results'),
  timeout: 120_000,
  expect: { timeout: 20_000 },
  workers: 1,
  retries: 0,
  reporter: [['list'], ['html', { outputFolder: path.join(ROOT, 'e2e', 'report'), open: 'never' }]],
  use: {
    baseURL: `http://127.0.0.1:${PORT}`,
    viewport: { width: 1280, height: 900 },
    trace: 'retain-on-failure',
    video: 'retain-on-failure',
  },
  projects: [
    {
      name: 'live',
      testMatch: /(live|canonical)\.spec\.ts/,
      use: chromium(['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream', `--use-file-for-fake-video-capture=${FIXTURE}`]),
    },
    // Custom expressions: clips uploaded, a take recorded from the fake camera, the performance recognised live.
    {
      name: 'expressions',
      testMatch: /expressions\.spec\.ts/,
      use: chromium(['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream', `--use-file-for-fake-video-capture=${FIXTURE}`]),
    },
    // Takes: recorded from the fake camera, edited, exported, imported.
    {
      name: 'takes',
      testMatch: /takes\.spec\.ts/,
      use: chromium(['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream', `--use-file-for-fake-video-capture=${FIXTURE}`]),
    },
    // The semantic face (seed 003): mesh character, identity panel, demos and face-data recording from the fake camera.
    {
      name: 'face-model',
      testMatch: /face-model\.spec\.ts/,
      use: chromium(['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream', `--use-file-for-fake-video-capture=${FIXTURE}`]),
    },
    { name: 'files', testMatch: /files\.spec\.ts/, use: chromium(['--use-fake-ui-for-media-stream']) },
    // Batch mode launches its own Chromium through the analyze command.
    { name: 'batch', testMatch: /(batch|eval)\.spec\.ts/ },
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
