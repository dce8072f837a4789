// `npm run eval:retarget -- MANIFEST.csv --character NAME [--json OUT]`
// Seed 001's evaluation: how a stylised character retargets a performer's canonical expressions.
// Every labelled image and video interval of the manifest (the eval format, DESIGN §7) goes
// through the browser pipeline (features + face-api's cnn block; cached like npm run eval), the
// character's expression database is made if missing (npm run characters:db, cached), each query
// frame's geometric retarget (its blendshapes through the character's rig mapping) is rendered by
// the same page, and training/characters/retarget_eval.py prints, per expression and overall, the
// retrieval score (normalised rank: geometry only, expression only, DeepExpr) and the expression
// fidelity of the geometric mapping, of perceptual retrieval and (seed 002, where the character
// has a rig regressor) of regressed mode; the intensity agreement of each mode; and the jitter of
// each whole recording run through the app's retarget step per mode.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { DATABASE_DIR, generateDatabases, openDatabasePage } from './lib/characterDatabase.mjs';
import { analysesFor } from './lib/evalCache.mjs';
import { ensureChromium } from './lib/chromium.mjs';
import { PYTHON, ROOT, setupApp } from './lib/setup.mjs';

const USAGE = 'usage: npm run eval:retarget -- MANIFEST.csv --character pip|grumbold|fennick [--json OUT] [--keep DIR]';
const args = process.argv.slice(2);
let manifest = null;
let character = null;
let jsonOut = null;
// --keep DIR: leave the query frames and geometric renders there (to look at, or score again).
let keep = null;
function fail(message, code = 2) {
  (code ? console.error : console.log)(message);
  process.exit(code);
}
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  const value = () => (i + 1 < args.length ? args[++i] : fail(`${a} needs a value\n${USAGE}`));
  if (a === '--character') character = value();
  else if (a === '--json') jsonOut = path.resolve(value());
  else if (a === '--keep') keep = path.resolve(value());
  else if (a === '-h' || a === '--help') fail(USAGE, 0);
  else if (a.startsWith('--')) fail(`unknown option ${a}\n${USAGE}`);
  else if (manifest === null) manifest = path.resolve(a);
  else fail(`unexpected argument ${a}\n${USAGE}`);
}
if (!manifest || !character) fail(USAGE);
if (!fs.existsSync(manifest)) fail(`eval:retarget: ${manifest} does not exist`);

// The networks train with PyTorch: the training profile.
setupApp({ profile: 'train' });
ensureChromium();
const py = (pyArgs, opts = {}) => {
  const r = spawnSync(PYTHON, ['-m', 'training.characters.retarget_eval', ...pyArgs], { cwd: ROOT, encoding: 'utf8', maxBuffer: 512 * 1024 * 1024, ...opts });
  if (r.status !== 0) {
    process.stderr.write(r.stderr ?? '');
    process.exit(r.status ?? 1);
  }
  return r.stdout;
};
const log = (line) => console.log(`[eval:retarget] ${line}`);

const media = JSON.parse(py(['plan', manifest]));
if (keep) fs.mkdirSync(keep, { recursive: true });
const work = keep ?? fs.mkdtempSync(path.join(os.tmpdir(), 'mimic-retarget-'));
try {
  const files = await analysesFor(media, { features: 'geometry', cnn: true }, log);
  fs.writeFileSync(path.join(work, 'analyses.json'), JSON.stringify(Object.fromEntries(media.map((m, i) => [m, files[i]]))));
  py(['prepare', manifest, '--analyses', path.join(work, 'analyses.json'), '--out', path.join(work, 'queries.json'), '--sequences', path.join(work, 'sequences.json')]);
  const { neutrals, recordings } = JSON.parse(fs.readFileSync(path.join(work, 'sequences.json'), 'utf8'));
  const queries = JSON.parse(fs.readFileSync(path.join(work, 'queries.json'), 'utf8'));
  log(`${queries.length} query frames`);
  // Every stylised character's database: the networks train on all of them, α and β are chosen on the others.
  await generateDatabases({ log });
  const geometric = path.join(work, 'geometric');
  const scoreArgs = [];
  fs.rmSync(geometric, { recursive: true, force: true });
  fs.mkdirSync(geometric);
  const session = await openDatabasePage();
  try {
    for (let i = 0; i < queries.length; i += 40) {
      const rendered = await session.page.evaluate(([c, b]) => window.characterDb.geometric(c, b), [character, queries.slice(i, i + 40).map((q) => q.blendshapes)]);
      rendered.forEach((r, k) => fs.writeFileSync(path.join(geometric, `${String(i + k).padStart(5, '0')}.png`), Buffer.from(r.png, 'base64')));
    }
    // Seed 002's regressed mode: each query through the rig regressor as the character composes it
    // (none when the character has no regressor: npm run rig:train).
    const regressed = path.join(work, 'regressed');
    fs.rmSync(regressed, { recursive: true, force: true });
    let hasRegressor = true;
    for (let i = 0; i < queries.length && hasRegressor; ) {
      const subject = queries[i].subject;
      let j = i;
      while (j < queries.length && j - i < 40 && queries[j].subject === subject) j++;
      const frames = queries.slice(i, j).map((q) => ({ timestampMs: 0, eq5: q.eq5, expression: q.expression, blendshapes: q.blendshapes }));
      const rendered = await session.page.evaluate(([c, n, f]) => window.characterDb.regressed(c, n, f), [character, neutrals[subject], frames]);
      if (rendered === null) {
        hasRegressor = false;
        log(`${character} has no rig regressor: regressed mode is not scored (npm run rig:train makes one)`);
        break;
      }
      fs.mkdirSync(regressed, { recursive: true });
      rendered.forEach((r, k) => fs.writeFileSync(path.join(regressed, `${String(i + k).padStart(5, '0')}.png`), Buffer.from(r.png, 'base64')));
      i = j;
    }
    if (hasRegressor) log(`${queries.length} regressed retargets rendered`);
    // Whole recordings through the app's retarget step per mode, for the jitter.
    const runs = {};
    for (const mode of ['geometric', 'perceptual', ...(hasRegressor ? ['regressed'] : [])]) {
      runs[mode] = [];
      for (const rec of recordings) runs[mode].push(await session.page.evaluate(([c, m, n, f]) => window.characterDb.retargetSequence(c, m, n, f), [character, mode, rec.neutral, rec.frames]));
    }
    fs.writeFileSync(path.join(work, 'sequence_runs.json'), JSON.stringify(runs));
    log(`${recordings.length} recordings run through ${Object.keys(runs).join(', ')}`);
    if (session.errors.length) throw new Error(`the database page failed: ${session.errors.join('; ')}`);
    if (hasRegressor) scoreArgs.push('--regressed', regressed);
  } finally {
    await session.close();
  }
  log(`${queries.length} geometric retargets rendered`);
  const out = py(['score', path.join(work, 'queries.json'), '--character', character, '--geometric', geometric, '--databases', DATABASE_DIR, '--sequences', path.join(work, 'sequence_runs.json'), ...scoreArgs, ...(jsonOut ? ['--json', jsonOut] : [])], { stdio: ['ignore', 'pipe', 'inherit'] });
  process.stdout.write(out);
} catch (e) {
  fail(`eval:retarget: ${e.message ?? e}`, 1);
} finally {
  if (!keep) fs.rmSync(work, { recursive: true, force: true });
}
