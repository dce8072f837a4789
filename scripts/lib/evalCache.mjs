// Cached batch analyses (.cache/eval): `npm run eval` and the e2e specs analyse a media file once
// per set of options and reuse it. The key holds everything that changes an analysis: the file's
// bytes, the options, the canonical network (a user model by its sha256 and listing), and the
// pipeline that made it (the built batch page with everything it loads, the frame-serving code,
// the Chromium and ffmpeg binaries), so a code change never reuses a stale analysis.
import { createHash } from 'node:crypto';
import fs from 'node:fs';
import path from 'node:path';
import { analyze } from './analyze.mjs';
import { CHROMIUM } from './chromium.mjs';
import { ffmpegPath } from './ffmpeg.mjs';
import { ROOT, hashInputs, sha256File } from './setup.mjs';

export const CACHE_DIR = path.join(ROOT, '.cache', 'eval');
const KEY_VERSION = 1;
const IMAGE = /\.(png|jpe?g|bmp|webp|gif|tiff?)$/i;

const DIST = path.join(ROOT, 'web', 'dist');
const ASSET = /[A-Za-z0-9_.-]+\.(?:js|mjs|css|wasm)/g;

/**
 * The built files a page (batch.html by default) loads: its assets and, transitively, the chunks
 * and workers they name (Vite's file names carry a hash of their contents). The main app's own
 * chunks are left out, so editing the UI does not throw the cached analyses away.
 */
export function pageAssets(page = 'batch.html') {
  const seen = new Set();
  const visit = (rel) => {
    if (seen.has(rel)) return;
    seen.add(rel);
    if (!/\.(html|js|mjs|css)$/.test(rel)) return;
    for (const name of fs.readFileSync(path.join(DIST, rel), 'utf8').match(ASSET) ?? []) {
      if (fs.existsSync(path.join(DIST, 'assets', name))) visit(`assets/${name}`);
    }
  };
  if (!fs.existsSync(path.join(DIST, page))) throw new Error(`web/dist/${page} is missing: run npm run build (or npm run setup)`);
  visit(page);
  return [...seen].sort().map((rel) => path.join('web', 'dist', rel));
}

let pipeline = null;
/** A hash of what runs an analysis; computed once per process (the build does not change under it). */
export function pipelineHash() {
  if (pipeline) return pipeline;
  const binary = (file) => {
    const st = fs.statSync(file);
    return `${file}:${st.size}:${st.mtimeMs}`;
  };
  const h = createHash('sha256');
  const code = ['scripts/lib/analyze.mjs', 'scripts/lib/ffmpeg.mjs', 'scripts/lib/chromium.mjs', 'scripts/lib/staticServer.mjs'];
  h.update(hashInputs([...pageAssets(), 'web/dist/models', 'web/dist/wasm', ...code]));
  h.update(binary(CHROMIUM));
  h.update(binary(ffmpegPath()));
  pipeline = h.digest('hex');
  return pipeline;
}

/** The analyze() options that shape an analysis, with their defaults (what the key is made of). */
function normalise({ features = 'off', cnn = false, canonical = null, fps = 30, maxFrames = Infinity } = {}) {
  const network = canonical && typeof canonical === 'object' ? { sha256: sha256File(canonical.onnx), model: canonical.model } : canonical;
  return { features, cnn, canonical: network, fps, maxFrames: Number.isFinite(maxFrames) ? maxFrames : null };
}

/** The cache key of one media file's analysis with these options. */
export function analysisKey(media, options = {}) {
  const doc = { v: KEY_VERSION, media: sha256File(media), options: normalise(options), pipeline: pipelineHash() };
  return createHash('sha256').update(JSON.stringify(doc)).digest('hex').slice(0, 32);
}

/** Where that analysis is (or will be) cached. */
export function cachedPath(media, options = {}) {
  return path.join(CACHE_DIR, `${analysisKey(media, options)}.jsonl`);
}

/**
 * The path of `media`'s analysis with `options` (analyze()'s: features, cnn, canonical, fps,
 * maxFrames), analysing it first when the cache has none. `log` hears what is analysed.
 */
export async function analysisFor(media, options = {}, log = () => {}) {
  const [file] = await analysesFor([media], options, log);
  return file;
}

/**
 * Paths of several files' analyses with the same options, in order. The stills among those not
 * cached yet are analysed in one browser run (each still on its own: analyze() loses the face
 * between them), every video in a run of its own.
 */
export async function analysesFor(medias, options = {}, log = () => {}) {
  fs.mkdirSync(CACHE_DIR, { recursive: true });
  const { onProgress, take, ...rest } = options;
  if (take) throw new Error('a cached analysis holds records only: call analyze() for a take');
  const paths = medias.map((m) => cachedPath(m, rest));
  const missing = medias.map((m, i) => [m, paths[i]]).filter(([, p]) => !fs.existsSync(p));
  const stills = missing.filter(([m]) => IMAGE.test(m));
  if (stills.length) {
    log(`analysing ${stills.length} still(s)`);
    const { seconds } = await analyze(stills.map(([m]) => m), stills.map(([, p]) => p), rest);
    log(`  ${stills.length} stills in ${seconds.toFixed(0)} s`);
  }
  for (const [m, p] of missing.filter(([f]) => !IMAGE.test(f))) {
    log(`analysing ${path.relative(process.cwd(), m)}`);
    const { frames, seconds } = await analyze(m, p, rest);
    log(`  ${frames} frames in ${seconds.toFixed(0)} s`);
  }
  return paths;
}
