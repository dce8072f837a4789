// `npm run fixture`: generate (or reuse from cache) the performers' recorded takes and the
// still fixtures, then print where they are. The Python generators live in training/fixtures/.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { ROOT, PYTHON, ensureVenv, ensureLandmarkerBundle } from './lib/setup.mjs';

ensureVenv('test');
ensureLandmarkerBundle();

// The single clip of the former generator (about 1 GB of Y4M): nothing reads it any more.
fs.rmSync(path.join(ROOT, '.cache', 'fixtures', 'performance'), { recursive: true, force: true });

const extra = process.argv.slice(2); // e.g. `npm run fixture -- --short --seed 3`
const jobs = [
  ['training.fixtures.takes', ['--out', path.join(ROOT, '.cache', 'fixtures', 'performers'), ...extra]],
  ['training.fixtures.stills', ['--out', path.join(ROOT, '.cache', 'fixtures', 'stills')]],
  ['training.fixtures.canonical', ['--out', path.join(ROOT, '.cache', 'fixtures', 'canonical')]],
  ['training.fixtures.cremad', ['--out', path.join(ROOT, '.cache', 'fixtures', 'cremad')]],
];
for (const [mod, args] of jobs) {
  // Output is inherited: progress lines and, at the end, one output path per line.
  const res = spawnSync(PYTHON, ['-m', mod, ...args], { cwd: ROOT, stdio: 'inherit' });
  if (res.error) throw new Error(`could not start ${PYTHON}: ${res.error.message}`);
  if (res.status !== 0) {
    console.error(`[fixture] ${mod} exited with ${res.status}`);
    process.exit(res.status ?? 1);
  }
}
