// `npm run eval -- MANIFEST.csv [--json OUT] [--blocks eq5+mesh+blendshapes[,SET...]] [--compare]
//                 [--canonical faceapi|fer|PATH.onnx] [--compare-canonical] [--blend W]`
// Seed 000's evaluation. Every media file in the manifest goes through the real browser pipeline
// (headless Chromium: features computed in the worker, the canonical network on every frame where
// a subject needs it; cached in .cache/eval, scripts/lib/evalCache.mjs), then each subject is
// scored by the recogniser the app would use (recognition/evaluation/run.py): a custom set trained
// from its train rows, the canonical network for a subject with no train rows, or a personal set
// blended with the network for a subject whose train rows carry only canonical labels. Videos get
// interval precision / recall / F1 / C-Ratio at IoU ≥ 0.5, images accuracy and a confusion matrix.
// --compare scores the feature sets handcrafted, cnn and handcrafted+cnn on the same analyses (one
// row each); --compare-canonical one row per network (face-api, fer, and --canonical's PATH).
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { analysesFor, CACHE_DIR } from './lib/evalCache.mjs';
import { ensureChromium } from './lib/chromium.mjs';
import { PYTHON, ROOT, setupApp } from './lib/setup.mjs';

const USAGE =
  'usage: npm run eval -- MANIFEST.csv [--json OUT] [--blocks eq5+mesh+blendshapes[,handcrafted+cnn...]] [--compare]\n' +
  '                       [--canonical faceapi|fer|PATH.onnx] [--compare-canonical] [--blend W]';
const VALUED = ['--json', '--blocks', '--canonical', '--blend'];
const FLAGS = ['--compare', '--compare-canonical'];

const args = process.argv.slice(2);
const passOn = [];
let manifest = null;
let jsonOut = null;
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (VALUED.includes(a)) {
    if (i + 1 >= args.length) fail(`${a} needs a value\n${USAGE}`);
    const value = args[++i];
    if (a === '--json') jsonOut = path.resolve(value);
    else passOn.push(a, value);
  } else if (FLAGS.includes(a)) passOn.push(a);
  else if (a === '-h' || a === '--help') fail(USAGE, 0);
  else if (a.startsWith('--')) fail(`unknown option ${a}\n${USAGE}`);
  else if (manifest === null) manifest = a;
  else fail(`unexpected argument ${a}\n${USAGE}`);
}
if (!manifest) fail(USAGE);
const manifestPath = path.resolve(manifest);
if (!fs.existsSync(manifestPath)) fail(`eval: ${manifest} does not exist`);

function fail(message, code = 2) {
  (code ? console.error : console.log)(message);
  process.exit(code);
}

setupApp({ profile: 'app' });
ensureChromium();
const py = (pyArgs, opts = {}) =>
  spawnSync(PYTHON, ['-m', 'recognition.evaluation.run', ...pyArgs], { cwd: ROOT, encoding: 'utf8', maxBuffer: 256 * 1024 * 1024, ...opts });

const plan = py(['plan', manifestPath, ...passOn]);
if (plan.status !== 0) {
  process.stderr.write(plan.stderr);
  process.exit(plan.status ?? 1);
}

// One browser run per group of analyses with the same options (the stills of a group share a page).
const entries = JSON.parse(plan.stdout);
const groups = new Map();
for (const e of entries) {
  const options = { features: e.features, cnn: e.cnn, canonical: e.canonical };
  const key = JSON.stringify(options);
  if (!groups.has(key)) groups.set(key, { options, entries: [] });
  groups.get(key).entries.push(e);
}
fs.mkdirSync(CACHE_DIR, { recursive: true });
const analyses = fs.mkdtempSync(path.join(path.dirname(CACHE_DIR), 'eval-run-'));
try {
  for (const { options, entries: group } of groups.values()) {
    const network = options.canonical === null ? 'no canonical network' : typeof options.canonical === 'string' ? options.canonical : options.canonical.model.name;
    const label = `features ${options.features}${options.cnn ? ' + cnn' : ''}, ${network}`;
    const files = await analysesFor(group.map((e) => e.path), options, (line) => console.log(`[${label}] ${line}`));
    group.forEach((e, i) => fs.symlinkSync(files[i], path.join(analyses, e.analysis)));
  }
  const scoreArgs = ['score', manifestPath, '--analyses', analyses, ...passOn, ...(jsonOut ? ['--json', jsonOut] : [])];
  const scored = py(scoreArgs, { stdio: 'inherit' });
  process.exitCode = scored.status ?? 1;
} catch (err) {
  console.error(`eval: ${err.message}`);
  process.exitCode = 1;
} finally {
  fs.rmSync(analyses, { recursive: true, force: true });
}
