// A character's expression database (seed 001, issue item 2: the stylised mesh characters and the
// controllable cutouts), rendered in headless
// Chromium by the built character-db.html page (web/src/app/characterDatabase.ts) and cached:
//
//   .cache/characters/<id>/database.json   what it is: format, version, seed, count, cache key,
//                                          control and landmark names, the reference neutral
//   .cache/characters/<id>/entries.jsonl   one entry per line: controls, head/gaze/camera jitter,
//                                          label (key poses: by construction), landmarks (render
//                                          and crop px), eq. 5 measurements, crop file
//   .cache/characters/<id>/crops/NNNNN.png the 112 px face crop the expression network reads
//
// The cache key holds everything that changes a render: the character's design, the plan's
// version, seed and count, the built page with every chunk it loads, and the Chromium binary
// (its software rasteriser draws the pixels). A database is written to a temporary folder and
// moved into place whole, so an interrupted run never leaves a half database that looks done.
import { createHash } from 'node:crypto';
import fs from 'node:fs';
import path from 'node:path';
import { CHROMIUM, launchChromium } from './chromium.mjs';
import { pageAssets } from './evalCache.mjs';
import { ROOT, hashInputs } from './setup.mjs';
import { startStaticServer } from './staticServer.mjs';

export const DATABASE_DIR = path.join(ROOT, '.cache', 'characters');
export const DEFAULT_COUNT = 4000;
export const DEFAULT_SEED = 1;
/** Entries per round trip to the page: large enough to amortise it, small enough for steady progress. */
const BATCH = 40;

const pad = (i) => String(i).padStart(5, '0');

function cacheKey(description, seed, count) {
  const st = fs.statSync(CHROMIUM);
  const doc = { description, seed, count, page: hashInputs(pageAssets('character-db.html')), chromium: `${CHROMIUM}:${st.size}:${st.mtimeMs}` };
  return createHash('sha256').update(JSON.stringify(doc)).digest('hex').slice(0, 32);
}

/** The database.json of a complete database in `dir`, or null. */
export function readManifest(dir) {
  try {
    const m = JSON.parse(fs.readFileSync(path.join(dir, 'database.json'), 'utf8'));
    return m && m.complete === true ? m : null;
  } catch {
    return null;
  }
}

/** The built character-db.html in headless Chromium: { page, errors, close }. */
export async function openDatabasePage() {
  const server = await startStaticServer();
  const browser = await launchChromium();
  try {
    const page = browser.pages()[0] ?? (await browser.newPage());
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(`${server.url}/character-db.html`);
    await page.waitForFunction(() => window.characterDb?.ready === true || /ready|Error/.test(document.getElementById('status')?.textContent ?? ''), null, { timeout: 120_000 });
    if (!(await page.evaluate(() => window.characterDb?.ready === true))) {
      throw new Error(`the database page did not start: ${await page.textContent('#status')} ${errors.join('; ')}`);
    }
    return { page, errors, close: async () => { await browser.close(); await server.close(); } };
  } catch (e) {
    await browser.close();
    await server.close();
    throw e;
  }
}

/**
 * Make (or find cached) the databases of `characters` (ids; default all). Resolves with one
 * { character, dir, cached, entries, seconds } per character. `log` hears progress lines.
 * @param {{ characters?: string[] | null, count?: number, seed?: number, out?: string, force?: boolean, log?: (line: string) => void }} [options]
 */
export async function generateDatabases({ characters = null, count = DEFAULT_COUNT, seed = DEFAULT_SEED, out = DATABASE_DIR, force = false, log = () => {} } = {}) {
  const session = await openDatabasePage();
  const results = [];
  try {
    const { page } = session;
    const known = await page.evaluate(() => window.characterDb.characters());
    const ids = characters ?? known.map((c) => c.id);
    for (const id of ids) {
      if (!known.some((c) => c.id === id)) throw new Error(`no stylised character "${id}"; expected one of ${known.map((c) => c.id).join(', ')}`);
    }
    for (const id of ids) results.push(await generateOne(page, known.find((c) => c.id === id), { count, seed, out, force, log }));
    if (session.errors.length) throw new Error(`the database page failed: ${session.errors.join('; ')}`);
  } finally {
    await session.close();
  }
  return results;
}

async function generateOne(page, character, { count, seed, out, force, log }) {
  const { id } = character;
  const started = Date.now();
  const dir = path.join(out, id);
  const description = await page.evaluate((c) => window.characterDb.describe(c), id);
  const key = cacheKey(description, seed, count);
  const existing = readManifest(dir);
  if (!force && existing?.key === key) {
    log(`${id}: cached (${existing.count} entries, ${path.relative(process.cwd(), dir) || dir})`);
    return { character: id, dir, cached: true, entries: existing.count, seconds: 0 };
  }
  const plan = await page.evaluate(([c, s, n]) => window.characterDb.plan(c, s, n), [id, seed, count]);
  fs.mkdirSync(out, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(out, `.${id}-`));
  try {
    fs.mkdirSync(path.join(tmp, 'crops'));
    const neutral = await page.evaluate((c) => window.characterDb.neutral(c), id);
    const lines = [];
    for (let i = 0; i < plan.length; i += BATCH) {
      const batch = plan.slice(i, i + BATCH);
      const rendered = await page.evaluate(([c, b]) => window.characterDb.render(c, b), [id, batch]);
      batch.forEach((e, k) => {
        const r = rendered[k];
        const crop = `crops/${pad(e.index)}.png`;
        fs.writeFileSync(path.join(tmp, crop), Buffer.from(r.png, 'base64'));
        lines.push(JSON.stringify({
          index: e.index,
          kind: e.kind,
          label: e.expression,
          labelSource: e.expression === null ? null : 'construction',
          intensity: e.intensity,
          controls: e.controls,
          head: e.head,
          gaze: e.gaze,
          camera: e.camera,
          landmarks: r.landmarks,
          cropLandmarks: r.cropLandmarks,
          eq5: r.eq5,
          crop,
        }));
      });
      const done = Math.min(plan.length, i + BATCH);
      const rate = done / ((Date.now() - started) / 1000);
      if (done === plan.length || (i / BATCH) % 10 === 9) log(`${id}: ${done}/${plan.length} rendered (${rate.toFixed(1)}/s, ~${Math.ceil((plan.length - done) / rate)} s left)`);
    }
    fs.writeFileSync(path.join(tmp, 'entries.jsonl'), lines.join('\n') + '\n');
    const labels = {};
    for (const e of plan) labels[e.expression ?? 'unlabelled'] = (labels[e.expression ?? 'unlabelled'] ?? 0) + 1;
    const desc = JSON.parse(description);
    const manifest = {
      format: desc.format,
      version: desc.version,
      character: id,
      displayName: character.displayName,
      seed,
      count,
      key,
      controlNames: character.controlNames,
      landmarkIndices: character.landmarkIndices,
      eq5Names: character.eq5Names,
      kind: desc.kind,
      render: desc.render,
      crop: desc.crop,
      neutral: { landmarks: neutral.landmarks, cropLandmarks: neutral.cropLandmarks, eq5: neutral.eq5 },
      labels,
      entries: 'entries.jsonl',
      complete: true,
    };
    fs.writeFileSync(path.join(tmp, 'database.json'), JSON.stringify(manifest, null, 2) + '\n');
    fs.rmSync(dir, { recursive: true, force: true });
    fs.renameSync(tmp, dir);
  } catch (e) {
    fs.rmSync(tmp, { recursive: true, force: true });
    throw e;
  }
  const seconds = (Date.now() - started) / 1000;
  log(`${id}: ${plan.length} entries in ${seconds.toFixed(0)} s → ${path.relative(process.cwd(), dir) || dir}`);
  return { character: id, dir, cached: false, entries: plan.length, seconds };
}
