// `npm run analyze -- <video | image | image folder> --out results.jsonl [--max-frames N] [--fps 30] [--features off|geometry|all] [--cnn]`
// Runs Mimic's browser pipeline in headless Chromium on every decoded frame and writes one JSON
// record per frame (landmarks, blendshapes, head pose, rig channels). Deterministic for a given file.
// `--take OUT.json [--character fox|cutout:robot|mesh:mochi]` also writes the frames as a take (the
// format the app records, replays and imports; geometric features kept, so it can be re-decoded);
// --out is then optional.
import { FEATURE_MODES, analyze } from './lib/analyze.mjs';
import { ensureChromium } from './lib/chromium.mjs';
import { setupApp } from './lib/setup.mjs';

function usage(msg) {
  if (msg) console.error(`error: ${msg}`);
  console.error('usage: npm run analyze -- <video file | image | image folder> --out results.jsonl [--max-frames N] [--fps 30] [--features off|geometry|all] [--cnn]');
  console.error('       npm run analyze -- <video file | …> --take take.json [--character fox|cutout:robot|mesh:mochi] [--out results.jsonl] [options above]');
  process.exit(2);
}

const args = process.argv.slice(2);
let input = null;
let out = null;
let maxFrames = Infinity;
let fps = 30;
let features = null; // default: off, or geometry with --take (so the take can be re-decoded)
let take = null;
let character = null;
let cnn = false; // --cnn: the cnn feature block (face-api's embedding) on every frame
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '--out') out = args[++i];
  else if (a === '--max-frames') maxFrames = Number(args[++i]);
  else if (a === '--fps') fps = Number(args[++i]);
  else if (a === '--features') features = args[++i];
  else if (a === '--cnn') cnn = true;
  else if (a === '--take') take = args[++i];
  else if (a === '--character') character = args[++i];
  else if (a === '-h' || a === '--help') usage();
  else if (a.startsWith('--')) usage(`unknown option ${a}`);
  else if (input === null) input = a;
  else usage(`unexpected argument ${a}`);
}
if (!input) usage('no input given');
if (!out && !take) usage('--out (or --take) is required');
if (character && !take) usage('--character only applies with --take');
features ??= take ? 'geometry' : 'off';
if (!(maxFrames > 0)) usage('--max-frames must be a positive number');
if (!(fps > 0)) usage('--fps must be a positive number');
if (!FEATURE_MODES.includes(features)) usage(`--features must be one of ${FEATURE_MODES.join(', ')}`);
if (cnn && features === 'off') usage('--cnn needs --features geometry or all');

try {
  setupApp({ profile: 'app' });
  ensureChromium();
  let last = 0;
  const t0 = Date.now();
  const { frames, seconds } = await analyze(input, out, {
    maxFrames,
    fps,
    features,
    cnn,
    take,
    character,
    onProgress: (n) => {
      if (Date.now() - last > 2000) {
        last = Date.now();
        process.stderr.write(`\r${n} frames (${(n / ((Date.now() - t0) / 1000)).toFixed(1)} fps)`);
      }
    },
  });
  process.stderr.write('\n');
  console.log(`${frames} frames → ${[out, take].filter(Boolean).join(' and ')} in ${seconds.toFixed(1)} s`);
} catch (err) {
  console.error(`analyze failed: ${err.message}`);
  process.exit(1);
}
