// `npm run eval -- MANIFEST.csv [--json OUT] [--blocks eq5+mesh+blendshapes[,SET...]] [--compare]`: seed 000's custom-
// expression evaluation. Every media file in the manifest goes through the real browser pipeline
// (headless Chromium, features computed in the worker; cached per file), then each subject's set is
// trained from its train rows with the real training code and its test rows are scored
// (interval precision / recall / F1 / C-Ratio at IoU ≥ 0.5; accuracy and confusion for images).
// --compare scores the feature sets handcrafted, cnn and handcrafted+cnn on the same analyses (one
// row each); any set with the cnn block analyses with face-api's network on every frame.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { analyze } from './lib/analyze.mjs';
import { ensureChromium } from './lib/chromium.mjs';
import { PYTHON, ROOT, setupApp, sha256File } from './lib/setup.mjs';

const args = process.argv.slice(2);
const manifest = args.find((a, i) => !a.startsWith('--') && !['--json', '--blocks'].includes(args[i - 1]));
if (!manifest) {
  console.error('usage: npm run eval -- MANIFEST.csv [--json OUT] [--blocks eq5+mesh+blendshapes[,handcrafted+cnn...]] [--compare]');
  process.exit(2);
}
const opt = (name) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : null;
};
const manifestPath = path.resolve(manifest);
if (!fs.existsSync(manifestPath)) {
  console.error(`eval: ${manifest} does not exist`);
  process.exit(2);
}

setupApp({ profile: 'app' });
ensureChromium();
const py = (pyArgs) => spawnSync(PYTHON, ['-m', 'recognition.evaluation.run', ...pyArgs], { cwd: ROOT, encoding: 'utf8', maxBuffer: 256 * 1024 * 1024 });

const plan = py(['plan', manifestPath]);
if (plan.status !== 0) {
  process.stderr.write(plan.stderr);
  process.exit(plan.status ?? 1);
}
// Analyses are cached by file content, so a second evaluation of the same media is quick.
const cache = path.join(ROOT, '.cache', 'eval');
// The cnn block needs face-api's network on every frame: a separate (slower) analysis, cached apart.
const compare = args.includes('--compare');
const cnn = compare || /(^|[+,])(cnn|handcrafted\+cnn)([+,]|$)/.test(opt('--blocks') ?? '');
const analyses = fs.mkdtempSync(path.join(cache + '-'));
fs.mkdirSync(cache, { recursive: true });
for (const { path: media, analysis } of JSON.parse(plan.stdout)) {
  const cached = path.join(cache, `${sha256File(media).slice(0, 24)}${cnn ? '.cnn' : ''}.jsonl`);
  if (!fs.existsSync(cached)) {
    console.log(`analysing ${path.relative(process.cwd(), media)}${cnn ? ' (with the cnn block)' : ''} …`);
    const { frames, seconds } = await analyze(media, cached, { features: 'all', cnn });
    console.log(`  ${frames} frames in ${seconds.toFixed(0)} s`);
  }
  fs.symlinkSync(cached, path.join(analyses, analysis));
}
const scoreArgs = ['score', manifestPath, '--analyses', analyses];
if (opt('--blocks')) scoreArgs.push('--blocks', opt('--blocks'));
if (compare) scoreArgs.push('--compare');
if (opt('--json')) scoreArgs.push('--json', path.resolve(opt('--json')));
const scored = spawnSync(PYTHON, ['-m', 'recognition.evaluation.run', ...scoreArgs], { cwd: ROOT, stdio: 'inherit' });
fs.rmSync(analyses, { recursive: true, force: true });
process.exit(scored.status ?? 1);
