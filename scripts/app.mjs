// `npm run app`: set everything up (idempotent) and start the server on http://127.0.0.1:8000.
// Extra arguments go to the server, e.g. `npm run app -- --port 8100`.
import { spawn } from 'node:child_process';
import { PYTHON, ROOT, setupApp } from './lib/setup.mjs';

try {
  setupApp({ profile: 'app' });
} catch (err) {
  console.error(`\nSetup failed: ${err.message}`);
  process.exit(1);
}
const server = spawn(PYTHON, ['-m', 'server', ...process.argv.slice(2)], { cwd: ROOT, stdio: 'inherit' });
for (const sig of ['SIGINT', 'SIGTERM']) process.on(sig, () => server.kill(sig));
server.on('exit', (code) => process.exit(code ?? 0));
