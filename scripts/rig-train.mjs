// `npm run rig:train -- [--character pip|grumbold|fennick|all] [--epochs 300] [--seed 0]`
// Seed 002's light rig regressor for each shipped character (issue 14 items 1-2): the generated
// performers' recordings (npm run fixture) go through the browser pipeline (cached like npm run
// eval), every frame is paired with the controls perceptual retrieval picks for it from the
// character's pack (models/characters), and training/characters/train_regressor.py fits the network,
// reports its error on recordings it never saw (the canonical fixture's clips, which
// npm run eval:retarget scores, and the take the retarget e2e plays) and writes
// models/rigs/<character>.regressor.{json,bin,onnx} with
// SHA256SUMS. The same seed gives the same networks.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { analysesFor } from './lib/evalCache.mjs';
import { ensureChromium } from './lib/chromium.mjs';
import { PYTHON, ROOT, run, setupApp } from './lib/setup.mjs';

const USAGE = 'usage: npm run rig:train -- [--character pip|grumbold|fennick|all] [--epochs N] [--seed S] [--json OUT]';
const args = process.argv.slice(2);
const pass = [];
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '-h' || a === '--help') {
    console.log(USAGE);
    process.exit(0);
  }
  if (!['--character', '--epochs', '--seed', '--json'].includes(a) || i + 1 >= args.length) {
    console.error(`rig:train: unexpected argument ${a}\n${USAGE}`);
    process.exit(2);
  }
  pass.push(a, a === '--json' ? path.resolve(args[++i]) : args[++i]);
}

// The network trains with PyTorch: the training profile.
setupApp({ profile: 'train' });
ensureChromium();
run('node', ['scripts/fixture.mjs']);
const FIXTURES = path.join(ROOT, '.cache', 'fixtures');
const SUBJECTS = ['astronaut', 'hopper'];
// Train: both performers' takes and Hopper's canonical calibration take (the seven expressions
// held in turn). Held out: the canonical clips (which npm run eval:retarget scores) and the
// astronaut's calibration take (which the retarget e2e plays as the camera).
const train = [
  ...SUBJECTS.flatMap((s) => ['train', 'test1', 'test2'].map((t) => path.join(FIXTURES, 'performers', s, `${t}.mp4`))),
  path.join(FIXTURES, 'canonical', 'hopper', 'calibration.mp4'),
];
const heldout = [...SUBJECTS.map((s) => path.join(FIXTURES, 'canonical', s, 'clip.mp4')), path.join(FIXTURES, 'canonical', 'astronaut', 'calibration.mp4')];
const log = (line) => console.log(`[rig:train] ${line}`);
const media = [...train, ...heldout];
// The same analysis options as eval:retarget, so the two share the cache.
const files = await analysesFor(media, { features: 'geometry', cnn: true }, log);
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'mimic-rig-train-'));
try {
  const map = path.join(work, 'analyses.json');
  fs.writeFileSync(map, JSON.stringify(Object.fromEntries(media.map((m, i) => [m, files[i]]))));
  const r = spawnSync(PYTHON, ['-m', 'training.characters.train_regressor', '--analyses', map, '--train', train.join(','), '--heldout', heldout.join(','), ...pass], {
    cwd: ROOT,
    stdio: 'inherit',
  });
  if (r.status !== 0) process.exit(r.status ?? 1);
} finally {
  fs.rmSync(work, { recursive: true, force: true });
}
