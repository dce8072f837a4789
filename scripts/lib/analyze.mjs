// Batch analysis: run the browser pipeline headlessly over every frame of a video, an image or a
// folder of images, writing one JSON record per frame. Used by `npm run analyze` and by tests.
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium } from './chromium.mjs';
import { decodeFrames, ffmpegPath, probeVideo } from './ffmpeg.mjs';
import { readBody, startStaticServer } from './staticServer.mjs';

const IMAGE_EXT = /\.(png|jpe?g|bmp|webp|gif|tiff?)$/i;
const BROWSER_IMAGE_EXT = /\.(png|jpe?g|bmp|webp|gif)$/i;

/** What to feed: a list of image files, or one video. Throws a message that says what was wrong. */
export function describeInput(input) {
  if (!fs.existsSync(input)) throw new Error(`${input} does not exist`);
  if (fs.statSync(input).isDirectory()) {
    const images = fs.readdirSync(input).filter((f) => IMAGE_EXT.test(f)).sort((a, b) => a.localeCompare(b, undefined, { numeric: true }));
    if (images.length === 0) throw new Error(`${input} holds no images (png, jpg, bmp, webp, gif, tif)`);
    return { kind: 'images', files: images.map((f) => path.join(input, f)) };
  }
  if (IMAGE_EXT.test(input)) return { kind: 'images', files: [input] };
  return { kind: 'video', file: input };
}

// Between independent stills: a black frame on which the landmarker loses the face, so the next
// still is found afresh by its detector, as in an analysis of that image alone.
const RESET = { kind: 'rgba', width: 64, height: 64, data: Buffer.alloc(64 * 64 * 4), reset: true };

/** Frames as { index, timestampMs, kind: 'rgba' | 'encoded', data, width?, height?, reset? }. */
async function* frameStream(desc, { fps, ffmpeg }) {
  if (desc.kind === 'stills') {
    const step = 1000 / fps;
    for (let index = 0; index < desc.files.length; index++) {
      if (index > 0) yield { ...RESET, index: -1, timestampMs: (index - 0.5) * step };
      for await (const f of frameStream({ kind: 'images', files: [desc.files[index]] }, { fps, ffmpeg })) yield { ...f, index, timestampMs: index * step };
    }
    return;
  }
  if (desc.kind === 'video') {
    const size = probeVideo(ffmpeg, desc.file);
    for await (const f of decodeFrames(ffmpeg, desc.file, size)) yield { ...f, kind: 'rgba', ...size };
    return;
  }
  let index = 0;
  for (const file of desc.files) {
    const timestampMs = (index * 1000) / fps;
    if (BROWSER_IMAGE_EXT.test(file)) {
      yield { index, timestampMs, kind: 'encoded', data: fs.readFileSync(file) };
    } else {
      // TIFF and other formats the browser cannot decode: let ffmpeg turn them into RGBA.
      const size = probeVideo(ffmpeg, file);
      for await (const f of decodeFrames(ffmpeg, file, size)) yield { index, timestampMs, kind: 'rgba', data: f.data, ...size };
    }
    index++;
  }
}

export const FEATURE_MODES = ['off', 'geometry', 'all'];

/** Give up when no frame finishes for this long (model load included). */
const STALL_MS = 60_000;

/** The ?canonical= value for batch.html, and the routes that serve a user model. */
function canonicalQuery(canonical, cnn) {
  if (canonical === null || canonical === undefined) return { query: cnn ? '&canonical=face-expression' : '', routes: {} };
  if (canonical === 'face-expression' || canonical === 'fer') return { query: `&canonical=${canonical}`, routes: {} };
  if (typeof canonical !== 'object' || !canonical.onnx || !canonical.model) {
    throw new Error(`canonical must be null, 'face-expression', 'fer' or { onnx, model } (a user model and its listing), not ${JSON.stringify(canonical)}`);
  }
  if (!fs.existsSync(canonical.onnx)) throw new Error(`the canonical model ${canonical.onnx} does not exist`);
  const json = (res, body) => {
    res.writeHead(200, { 'Content-Type': 'application/json', 'Cache-Control': 'no-store' });
    res.end(JSON.stringify(body));
  };
  return {
    query: '&canonical=user',
    routes: {
      'GET /__batch/canonical-model': async (_req, res) => json(res, canonical.model),
      'GET /__batch/canonical-model.onnx': async (_req, res) => {
        res.writeHead(200, { 'Content-Type': 'application/octet-stream', 'Cache-Control': 'no-store' });
        fs.createReadStream(canonical.onnx).pipe(res);
      },
    },
  };
}

/**
 * Analyze `input` into `outPath` (JSONL). Options: maxFrames, fps (image sequences, default 30),
 * features ('off' | 'geometry' | 'all': the recogniser's feature blocks in each record), cnn (true:
 * add the `cnn` block, face-api's embedding of every frame; needs features and face-api's network),
 * canonical (null, 'face-expression', 'fer', or { onnx, model }: a user model file and its entry as
 * GET /api/canonical-models lists it — the network run on every frame, each record's `canonical`
 * holding its own frame's probabilities; cnn alone implies face-expression), onProgress(frames),
 * take (a path: also write the take JSON, web/src/takes/format.ts; outPath may then be null),
 * character ('fox', 'cutout:robot', 'mesh:mochi'…: the take's character; default the first cutout).
 * `input` may also be an array of image files with `outPath` an array of as many record files: the
 * stills run in one page but each is analysed on its own (the face is lost between them), so each
 * file holds what an analysis of that image alone holds (the rig's head offsets aside: they are
 * relative to the run's first face). Resolves with { frames, seconds }.
 * @param {string | string[]} input
 * @param {string | string[] | null} outPath
 * @param {{ maxFrames?: number, fps?: number, features?: string, cnn?: boolean,
 *   canonical?: null | string | { onnx: string, model: object }, onProgress?: (frames: number) => void,
 *   take?: string | null, character?: string | null }} [options]
 * @returns {Promise<{ frames: number, seconds: number }>}
 */
export async function analyze(input, outPath, { maxFrames = Infinity, fps = 30, features = 'off', cnn = false, canonical = null, onProgress = () => {}, take = null, character = null } = {}) {
  if (!outPath && !take) throw new Error('nothing to write: give an output file for the records, a take file, or both');
  if (!FEATURE_MODES.includes(features)) throw new Error(`features must be one of ${FEATURE_MODES.join(', ')}, not ${features}`);
  if (cnn && features === 'off') throw new Error('cnn needs features (geometry or all): the cnn block is one of the feature blocks');
  if (cnn && canonical !== null && canonical !== 'face-expression') throw new Error("cnn is face-api's embedding: it needs canonical 'face-expression'");
  const stills = Array.isArray(input);
  if (stills && (take || !Array.isArray(outPath) || outPath.length !== input.length)) {
    throw new Error('an array of stills needs an array of as many output files (and no take)');
  }
  if (stills) for (const f of input) if (!fs.existsSync(f) || !IMAGE_EXT.test(f)) throw new Error(`${f} is not an image file`);
  const desc = stills ? { kind: 'stills', files: input } : describeInput(input);
  const network = canonicalQuery(canonical, cnn);
  const ffmpeg = ffmpegPath();
  const frames = frameStream(desc, { fps, ffmpeg });
  if (stills) return analyzeStills(input, outPath, frames, { features, cnn, network, onProgress });
  const tmp = outPath ? `${outPath}.partial` : null;
  if (outPath) fs.mkdirSync(path.dirname(path.resolve(outPath)), { recursive: true });
  const out = tmp ? fs.createWriteStream(tmp) : null;
  const takeTmp = take ? `${take}.partial` : null;
  if (take) fs.mkdirSync(path.dirname(path.resolve(take)), { recursive: true });
  let takeWritten = false;
  const takeQuery = take
    ? `&take=1&name=${encodeURIComponent(path.basename(input))}${character ? `&character=${encodeURIComponent(character)}` : ''}${outPath ? '' : '&records=0'}`
    : '';
  let seconds;
  let written;
  try {
    ({ written, seconds } = await runPage({
      frames,
      maxFrames,
      query: `features=${features}${cnn ? '&cnn=1' : ''}${network.query}${takeQuery}`,
      routes: {
        ...network.routes,
        'POST /__batch/take': async (req, res) => {
          fs.writeFileSync(takeTmp, await readBody(req));
          takeWritten = true;
          res.writeHead(204);
          res.end();
        },
      },
      onRecord: (record) => out?.write(`${record}\n`),
      onProgress,
    }));
  } finally {
    if (out) await new Promise((r) => out.end(r));
  }
  if (written === 0) throw new Error(`no frames could be read from ${input}`);
  if (take && !takeWritten) throw new Error('the browser page finished without sending the take');
  if (tmp) fs.renameSync(tmp, outPath);
  if (takeTmp) fs.renameSync(takeTmp, take);
  return { frames: written, seconds };
}

/** Stills, one record file each; a record's frame and time are its own (0), whatever its place in the run. */
async function analyzeStills(files, outPaths, frames, { features, cnn, network, onProgress }) {
  const records = [];
  const { seconds } = await runPage({
    frames,
    maxFrames: Infinity,
    query: `features=${features}${cnn ? '&cnn=1' : ''}${network.query}`,
    routes: network.routes,
    onRecord: (record) => records.push(record),
    onProgress,
  });
  if (records.length !== files.length) throw new Error(`the browser page gave ${records.length} records for ${files.length} stills`);
  records.forEach((text, i) => {
    const record = { ...JSON.parse(text), frame: 0, timestampMs: 0 };
    fs.mkdirSync(path.dirname(path.resolve(outPaths[i])), { recursive: true });
    fs.writeFileSync(`${outPaths[i]}.partial`, `${JSON.stringify(record)}\n`);
    fs.renameSync(`${outPaths[i]}.partial`, outPaths[i]);
  });
  return { frames: files.length, seconds };
}

/**
 * Serve `frames` to batch.html?`query` in headless Chromium until the page says it is done; each
 * record the page posts goes to onRecord. `routes` adds to the frame and result routes. Resolves
 * with { written, seconds }; rejects with what went wrong (page error, crash, stall).
 */
async function runPage({ frames, maxFrames, query, routes, onRecord, onProgress }) {
  let written = 0;
  let sent = 0;
  let finish;
  const finished = new Promise((resolve, reject) => (finish = { resolve, reject }));
  // A failure reported while the page is still loading must wait for `await finished`, not crash the process.
  finished.catch(() => {});
  const server = await startStaticServer({
    ...routes,
    'GET /__batch/next': async (_req, res) => {
      const next = sent < maxFrames ? await frames.next() : { done: true };
      if (next.done) {
        res.writeHead(204);
        return res.end();
      }
      const f = next.value;
      if (!f.reset) sent++;
      res.writeHead(200, {
        'Content-Type': 'application/octet-stream',
        'Cache-Control': 'no-store',
        'x-frame-index': String(f.index),
        'x-timestamp-ms': String(f.timestampMs),
        'x-frame-kind': f.kind,
        ...(f.reset ? { 'x-frame-role': 'reset' } : {}),
        ...(f.kind === 'rgba' ? { 'x-width': String(f.width), 'x-height': String(f.height) } : {}),
      });
      res.end(f.data);
    },
    'POST /__batch/result': async (req, res) => {
      onRecord((await readBody(req)).toString('utf8'));
      written++;
      lastProgress = Date.now();
      onProgress(written);
      res.writeHead(204);
      res.end();
    },
    'POST /__batch/done': async (_req, res) => {
      res.writeHead(204);
      res.end();
      finish.resolve();
    },
    'POST /__batch/error': async (req, res) => {
      res.writeHead(204);
      res.end();
      finish.reject(new Error(`the browser pipeline failed: ${(await readBody(req)).toString('utf8')}`));
    },
  });
  const t0 = Date.now();
  const browser = await launchChromium();
  // A page or worker that dies must end the run with a message, never leave it waiting.
  let lastProgress = Date.now();
  const stall = setInterval(() => {
    if (Date.now() - lastProgress > STALL_MS) finish.reject(new Error(`no frame finished for ${STALL_MS / 1000} s: the browser pipeline stalled`));
  }, 1000);
  try {
    const page = browser.pages()[0] ?? (await browser.newPage());
    page.on('pageerror', (err) => finish.reject(new Error(`page error: ${err.message}`)));
    page.on('crash', () => finish.reject(new Error('the browser page crashed (out of memory?)')));
    browser.on('close', () => finish.reject(new Error('the browser closed unexpectedly')));
    page.on('console', (m) => {
      if (m.type() === 'error') process.stderr.write(`\n[page] ${m.text()}\n`);
    });
    await page.goto(`${server.url}/batch.html?${query}`);
    await finished;
  } finally {
    clearInterval(stall);
    await frames.return(undefined);
    await browser.close();
    await server.close();
  }
  return { written, seconds: (Date.now() - t0) / 1000 };
}
