// `npm run fixture`: generate (or reuse from cache) the recorded test performance and the
// still fixtures, then print where they are. The Python generator lives in training/fixtures/.
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { ROOT, PYTHON, ensureVenv, ensureLandmarkerBundle } from './lib/setup.mjs';

ensureVenv('test');
ensureLandmarkerBundle();

const extra = process.argv.slice(2); // e.g. `npm run fixture -- --short --seed 3`
const jobs = [
  ['training.fixtures.performance', ['--out', path.join(ROOT, '.cache', 'fixtures', 'performance'), ...extra]],
  ['training.fixtures.stills', ['--out', path.join(ROOT, '.cache', 'fixtures', 'stills')]],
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
