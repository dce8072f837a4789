// `npm run soak [-- --seconds 60 --clients 16 --kills N --seed S --jobs N --json PATH --keep --timeout S]`
// The soak and fault suite (docs/soak.md): 16 studio sessions against a real `python -m server` on a
// free loopback port with a fresh temporary data folder, while a supervisor SIGKILLs and restarts it
// at seeded random moments; then it restarts it cleanly and checks that every acknowledged frame,
// recording and model is there and that the database passes PRAGMA integrity_check. Prints
// requests/s, p50/p95/p99 latency, errors by kind, kills survived and items lost; exits non-zero
// when anything acknowledged was lost or a check failed. Needs only the app's .venv (no browser,
// no web build). A short version runs in `npm test` (tests/test_server_soak.py).
import { spawnSync } from 'node:child_process';
import { PYTHON, ROOT, ensureVenv } from './lib/setup.mjs';

ensureVenv('app');
const res = spawnSync(PYTHON, ['-m', 'server.soak', ...process.argv.slice(2)], { cwd: ROOT, stdio: 'inherit' });
if (res.error) {
  console.error(`soak: could not start ${PYTHON}: ${res.error.message}`);
  process.exit(1);
}
process.exit(res.status ?? 1);
