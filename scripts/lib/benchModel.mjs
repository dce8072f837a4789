// Trained custom-expression models for `npm run bench`, made without a manual step: the astronaut's
// generated training take goes through the browser pipeline with every feature block (the same
// analysis, and the same cache file, as `npm run eval`), then scripts/lib/bench_model.py trains one
// set per block choice from the eval's training segments with the real training code. Models are cached under
// .cache/bench/models/, keyed by the analysis, the ground truth and the Python sources involved, so
// a rerun is quick and a change to the training code or the model format retrains.
import { createHash } from 'node:crypto';
import fs from 'node:fs';
import path from 'node:path';
import { analyze } from './analyze.mjs';
import { spawnSync } from 'node:child_process';
import { PYTHON, ROOT, sha256File } from './setup.mjs';

/**
 * The model kinds the bench knows: geometry = the eval's default blocks; all = every handcrafted
 * block; cnn = handcrafted + CNN (the canonical network keeps running for it).
 */
export const BENCH_MODELS = {
  geometry: 'eq5+mesh+blendshapes',
  all: 'eq5+mesh+blendshapes+hog+lbp',
  cnn: 'eq5+mesh+blendshapes+cnn',
};

const SOURCES = ['recognition/classify', 'recognition/features', 'training/fixtures/eval_manifest.py', 'scripts/lib/bench_model.py'];

/** Python sources only (no __pycache__), path + contents. */
function hashSources(h) {
  const walk = (p) => {
    if (!fs.existsSync(p)) return;
    if (fs.statSync(p).isDirectory()) {
      for (const name of fs.readdirSync(p).sort()) if (!name.startsWith('.') && name !== '__pycache__') walk(path.join(p, name));
    } else if (p.endsWith('.py')) {
      h.update(path.relative(ROOT, p));
      h.update(fs.readFileSync(p));
    }
  };
  for (const s of SOURCES) walk(path.join(ROOT, s));
}

/**
 * Make sure the models of `kinds` exist for the performer in `performerDir` (its training take:
 * train.mp4 + train.csv). Resolves with [{ kind, blocks, file, key, error? }] in the order asked; `error`
 * says why a model could not be trained (the others are still usable).
 */
export async function ensureBenchModels(performerDir, kinds, log = (m) => console.log(`[bench] ${m}`)) {
  for (const k of kinds) if (!BENCH_MODELS[k]) throw new Error(`unknown bench model "${k}" (choose from ${Object.keys(BENCH_MODELS).join(', ')})`);
  if (kinds.length === 0) return [];
  const clip = path.join(performerDir, 'train.mp4');
  const groundTruth = path.join(performerDir, 'train.csv');
  // The eval's analysis cache: same file name, same features, so either command fills it for both.
  // A model on the cnn block needs the analysis with it (npm run eval's `.cnn` one, which has every block).
  const cnn = kinds.some((k) => BENCH_MODELS[k].split('+').includes('cnn'));
  const analysis = path.join(ROOT, '.cache', 'eval', `${sha256File(clip).slice(0, 24)}${cnn ? '.cnn' : ''}.jsonl`);

  const base = createHash('sha256');
  base.update(path.basename(analysis));
  base.update(fs.readFileSync(groundTruth));
  hashSources(base);
  const baseKey = base.digest('hex');
  const dir = path.join(ROOT, '.cache', 'bench', 'models');
  const models = kinds.map((kind) => {
    const blocks = BENCH_MODELS[kind];
    const key = createHash('sha256').update(baseKey).update(blocks).digest('hex').slice(0, 16);
    return { kind, blocks, file: path.join(dir, `${kind}-${key}.json`), key };
  });
  const missing = models.filter((m) => !fs.existsSync(m.file));
  if (missing.length === 0) return models;

  if (!fs.existsSync(analysis)) {
    log(`analysing ${path.relative(ROOT, clip)} with all feature blocks (once; shared with npm run eval) …`);
    const { frames, seconds } = await analyze(clip, analysis, { features: 'all', cnn });
    log(`  ${frames} frames in ${seconds.toFixed(0)} s`);
  }
  log(`training ${missing.map((m) => m.kind).join(' and ')} model${missing.length > 1 ? 's' : ''} (cached in ${path.relative(ROOT, dir)}/) …`);
  fs.mkdirSync(dir, { recursive: true });
  const res = spawnSync(
    PYTHON,
    [
      path.join(ROOT, 'scripts', 'lib', 'bench_model.py'),
      '--analysis', analysis,
      '--ground-truth', groundTruth,
      ...missing.flatMap((m) => ['--model', `${m.blocks}=${m.file}`]),
    ],
    { cwd: ROOT, stdio: 'inherit' },
  );
  const failure = res.error ? res.error.message : res.status !== 0 ? `training exited with ${res.status}` : null;
  for (const m of missing) {
    if (!fs.existsSync(m.file)) {
      // Reported by the bench, which still measures the rest.
      m.error = failure ?? 'training wrote no model';
      continue;
    }
    // Older models of the same kind are stale now.
    for (const f of fs.readdirSync(dir)) if (f.startsWith(`${m.kind}-`) && f !== path.basename(m.file)) fs.rmSync(path.join(dir, f), { force: true });
  }
  return models;
}
