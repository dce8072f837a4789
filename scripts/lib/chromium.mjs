// Debian's Chromium, driven by playwright-core: never a browser download.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { ROOT } from './setup.mjs';
import { ffmpegPath } from './ffmpeg.mjs';

export const CHROMIUM = process.env.MIMIC_CHROMIUM || '/usr/bin/chromium';

/** Flags every headless run uses: no sandbox (root), no GPU, no background network chatter. */
export const BASE_FLAGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

/** Flags that make a file act as the webcam. */
export function fakeCameraFlags(y4mPath) {
  return ['--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream', `--use-file-for-fake-video-capture=${y4mPath}`];
}

export function freshUserDataDir() {
  return fs.mkdtempSync(path.join(os.tmpdir(), 'mimic-chromium-'));
}

/** Install Debian's chromium package when it is missing (needs root and the apt registry). */
export function ensureChromium() {
  if (fs.existsSync(CHROMIUM)) return;
  console.log('[setup] chromium: installing Debian\'s chromium package');
  const env = { ...process.env, DEBIAN_FRONTEND: 'noninteractive' };
  for (const args of [['update', '-qq'], ['install', '-y', '-qq', 'chromium', 'fonts-dejavu-core']]) {
    const r = spawnSync('apt-get', args, { stdio: 'inherit', env });
    if (r.status !== 0) throw new Error(`apt-get ${args.join(' ')} failed: install the chromium package (Debian) and run again`);
  }
}

/**
 * Launch headless Chromium with a fresh profile (playwright-core takes the profile folder itself).
 * Resolves with a BrowserContext; its close() also removes the profile.
 */
export async function launchChromium(extraArgs = [], options = {}) {
  const { chromium } = await import('playwright-core');
  const dir = freshUserDataDir();
  const context = await chromium.launchPersistentContext(dir, {
    executablePath: CHROMIUM,
    headless: true,
    args: [...BASE_FLAGS, ...extraArgs],
    ...options,
  });
  const close = context.close.bind(context);
  context.close = async () => {
    await close();
    fs.rmSync(dir, { recursive: true, force: true });
  };
  return context;
}

/** Where Playwright looks for its helper binaries during our runs (never ~/.cache: nothing is downloaded). */
export const PLAYWRIGHT_BROWSERS_PATH = path.join(ROOT, '.cache', 'ms-playwright');

/**
 * Playwright records test videos with an ffmpeg it normally downloads. Point it at the ffmpeg
 * binary of the PyPI package imageio-ffmpeg instead (it has the VP8 encoder Playwright uses).
 */
export function ensurePlaywrightFfmpeg() {
  const browsers = JSON.parse(fs.readFileSync(path.join(ROOT, 'node_modules', 'playwright-core', 'browsers.json'), 'utf8'));
  const entry = browsers.browsers.find((b) => b.name === 'ffmpeg');
  if (!entry) return;
  const dir = path.join(PLAYWRIGHT_BROWSERS_PATH, `ffmpeg-${entry.revision}`);
  const target = path.join(dir, 'ffmpeg-linux');
  const source = ffmpegPath();
  if (fs.existsSync(target) && fs.realpathSync(target) === fs.realpathSync(source)) return;
  fs.mkdirSync(dir, { recursive: true });
  fs.rmSync(target, { force: true });
  fs.symlinkSync(source, target);
}
