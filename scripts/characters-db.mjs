// `npm run characters:db -- [--character pip,grumbold|all] [--count 4000] [--seed 1] [--out DIR] [--force]`
// Render the stylised characters' expression databases (seed 001): per character, key poses of
// every canonical expression at four intensities and sparse random control combinations, each with
// head, gaze and camera jitter, its 112 px face crop, landmarks and eq. 5 measurements. Cached in
// .cache/characters/<id>/ (scripts/lib/characterDatabase.mjs says what is in it and what the cache
// key holds); the same seed makes the same database.
import path from 'node:path';
import { DATABASE_DIR, DEFAULT_COUNT, DEFAULT_SEED, generateDatabases } from './lib/characterDatabase.mjs';
import { ensureChromium } from './lib/chromium.mjs';
import { setupApp } from './lib/setup.mjs';

const USAGE = 'usage: npm run characters:db -- [--character pip,grumbold,fennick|all] [--count N] [--seed S] [--out DIR] [--force]';
const args = process.argv.slice(2);
const options = { characters: null, count: DEFAULT_COUNT, seed: DEFAULT_SEED, out: DATABASE_DIR, force: false };
function fail(message, code = 2) {
  (code ? console.error : console.log)(message);
  process.exit(code);
}
const whole = (flag, v, min) => {
  const n = Number(v);
  if (!/^\d+$/.test(String(v)) || n < min || n > 0xffffffff) fail(`${flag} must be a whole number of at least ${min}, not ${v}\n${USAGE}`);
  return n;
};
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  const value = () => (i + 1 < args.length ? args[++i] : fail(`${a} needs a value\n${USAGE}`));
  if (a === '--character') {
    const v = value();
    options.characters = v === 'all' ? null : v.split(',').filter(Boolean);
  } else if (a === '--count') options.count = whole(a, value(), 7);
  else if (a === '--seed') options.seed = whole(a, value(), 0);
  else if (a === '--out') options.out = path.resolve(value());
  else if (a === '--force') options.force = true;
  else if (a === '-h' || a === '--help') fail(USAGE, 0);
  else fail(`unexpected argument ${a}\n${USAGE}`);
}

setupApp({ profile: 'app' });
ensureChromium();
try {
  const results = await generateDatabases({ ...options, log: (line) => console.log(`[characters:db] ${line}`) });
  for (const r of results) console.log(`${r.character}\t${r.entries} entries\t${r.cached ? 'cached' : `${r.seconds.toFixed(0)} s`}\t${r.dir}`);
} catch (e) {
  fail(`characters:db: ${e.message ?? e}`, 1);
}
