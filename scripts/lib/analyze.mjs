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

/** Frames as { index, timestampMs, kind: 'rgba' | 'encoded', data, width?, height? }. */
async function* frameStream(desc, { fps, ffmpeg }) {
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

/**
 * Analyze `input` into `outPath` (JSONL). Options: maxFrames, fps (image sequences, default 30),
 * features ('off' | 'geometry' | 'all': the recogniser's feature blocks in each record), cnn (true:
 * add the `cnn` block, face-api's embedding of every frame, and its canonical answer; needs features),
 * onProgress(frames), take (a path: also write the take JSON, web/src/takes/format.ts; outPath may
 * then be null), character ('fox', 'cutout:robot', 'mesh:mochi'…: the take's character; default the
 * first cutout). Resolves with { frames, seconds }.
 */
export async function analyze(input, outPath, { maxFrames = Infinity, fps = 30, features = 'off', cnn = false, onProgress = () => {}, take = null, character = null } = {}) {
  if (!outPath && !take) throw new Error('nothing to write: give an output file for the records, a take file, or both');
  if (!FEATURE_MODES.includes(features)) throw new Error(`features must be one of ${FEATURE_MODES.join(', ')}, not ${features}`);
  if (cnn && features === 'off') throw new Error('cnn needs features (geometry or all): the cnn block is one of the feature blocks');
  const desc = describeInput(input);
  const ffmpeg = ffmpegPath();
  const frames = frameStream(desc, { fps, ffmpeg });
  const tmp = outPath ? `${outPath}.partial` : null;
  if (outPath) fs.mkdirSync(path.dirname(path.resolve(outPath)), { recursive: true });
  const out = tmp ? fs.createWriteStream(tmp) : null;
  const takeTmp = take ? `${take}.partial` : null;
  if (take) fs.mkdirSync(path.dirname(path.resolve(take)), { recursive: true });
  let takeWritten = false;
  let written = 0;
  let sent = 0;
  let finish;
  const finished = new Promise((resolve, reject) => (finish = { resolve, reject }));
  // A failure reported while the page is still loading must wait for `await finished`, not crash the process.
  finished.catch(() => {});
  const server = await startStaticServer({
    'GET /__batch/next': async (_req, res) => {
      const next = sent < maxFrames ? await frames.next() : { done: true };
      if (next.done) {
        res.writeHead(204);
        return res.end();
      }
      sent++;
      const f = next.value;
      res.writeHead(200, {
        'Content-Type': 'application/octet-stream',
        'Cache-Control': 'no-store',
        'x-frame-index': String(f.index),
        'x-timestamp-ms': String(f.timestampMs),
        'x-frame-kind': f.kind,
        ...(f.kind === 'rgba' ? { 'x-width': String(f.width), 'x-height': String(f.height) } : {}),
      });
      res.end(f.data);
    },
    'POST /__batch/result': async (req, res) => {
      const record = (await readBody(req)).toString('utf8');
      if (out) out.write(`${record}\n`);
      written++;
      lastProgress = Date.now();
      onProgress(written);
      res.writeHead(204);
      res.end();
    },
    'POST /__batch/take': async (req, res) => {
      fs.writeFileSync(takeTmp, await readBody(req));
      takeWritten = true;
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
    const takeQuery = take
      ? `&take=1&name=${encodeURIComponent(path.basename(input))}${character ? `&character=${encodeURIComponent(character)}` : ''}${outPath ? '' : '&records=0'}`
      : '';
    await page.goto(`${server.url}/batch.html?features=${features}${cnn ? '&cnn=1' : ''}${takeQuery}`);
    await finished;
  } finally {
    clearInterval(stall);
    await frames.return(undefined);
    await browser.close();
    await server.close();
    if (out) await new Promise((r) => out.end(r));
  }
  if (written === 0) throw new Error(`no frames could be read from ${input}`);
  if (take && !takeWritten) throw new Error('the browser page finished without sending the take');
  if (tmp) fs.renameSync(tmp, outPath);
  if (takeTmp) fs.renameSync(takeTmp, take);
  return { frames: written, seconds: (Date.now() - t0) / 1000 };
}
