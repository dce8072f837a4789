// `npm run analyze -- <video | image | image folder> --out results.jsonl [--max-frames N] [--fps 30] [--features off|geometry|all]`
// Runs Mimic's browser pipeline in headless Chromium on every decoded frame and writes one JSON
// record per frame (landmarks, blendshapes, head pose, rig channels). Deterministic for a given file.
import { FEATURE_MODES, analyze } from './lib/analyze.mjs';
import { ensureChromium } from './lib/chromium.mjs';
import { setupApp } from './lib/setup.mjs';

function usage(msg) {
  if (msg) console.error(`error: ${msg}`);
  console.error('usage: npm run analyze -- <video file | image | image folder> --out results.jsonl [--max-frames N] [--fps 30] [--features off|geometry|all]');
  process.exit(2);
}

const args = process.argv.slice(2);
let input = null;
let out = null;
let maxFrames = Infinity;
let fps = 30;
let features = 'off';
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '--out') out = args[++i];
  else if (a === '--max-frames') maxFrames = Number(args[++i]);
  else if (a === '--fps') fps = Number(args[++i]);
  else if (a === '--features') features = args[++i];
  else if (a === '-h' || a === '--help') usage();
  else if (a.startsWith('--')) usage(`unknown option ${a}`);
  else if (input === null) input = a;
  else usage(`unexpected argument ${a}`);
}
if (!input) usage('no input given');
if (!out) usage('--out is required');
if (!(maxFrames > 0)) usage('--max-frames must be a positive number');
if (!(fps > 0)) usage('--fps must be a positive number');
if (!FEATURE_MODES.includes(features)) usage(`--features must be one of ${FEATURE_MODES.join(', ')}`);

try {
  setupApp({ profile: 'app' });
  ensureChromium();
  let last = 0;
  const t0 = Date.now();
  const { frames, seconds } = await analyze(input, out, {
    maxFrames,
    fps,
    features,
    onProgress: (n) => {
      if (Date.now() - last > 2000) {
        last = Date.now();
        process.stderr.write(`\r${n} frames (${(n / ((Date.now() - t0) / 1000)).toFixed(1)} fps)`);
      }
    },
  });
  process.stderr.write('\n');
  console.log(`${frames} frames → ${out} in ${seconds.toFixed(1)} s`);
} catch (err) {
  console.error(`analyze failed: ${err.message}`);
  process.exit(1);
}
