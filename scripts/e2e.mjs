// `npm run test:e2e [-- playwright args]`: the end-to-end suite alone (after `npm run setup -- --test`
// and `npm run fixture`), in Debian's headless Chromium. `MIMIC_E2E_SLOW=4` runs it on a quarter of
// the CPU (scripts/lib/slowMode.mjs), as on the slowest machine of this kind.
import { PLAYWRIGHT_BROWSERS_PATH, ensurePlaywrightFfmpeg } from './lib/chromium.mjs';
import { ROOT } from './lib/setup.mjs';
import { runSlowed } from './lib/slowMode.mjs';

// A failing test reruns with video: Playwright's encoder is imageio-ffmpeg's binary (no download).
ensurePlaywrightFfmpeg();
const env = { ...process.env, PLAYWRIGHT_BROWSERS_PATH };
const code = await runSlowed('npx', ['playwright', 'test', '--config', 'e2e/playwright.config.ts', ...process.argv.slice(2)], { env, cwd: ROOT });
process.exit(code);
