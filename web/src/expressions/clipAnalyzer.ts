/**
 * Uploading clips or images as an expression's examples: each file is decoded in the page and
 * every frame is run through a tracking worker of its own (so the live session's smoothing and
 * timestamps are untouched), at 30 frames per second of video, none dropped. The worker is kept
 * between uploads (see clipWorker).
 */
import { TrackerClient } from '../inference/trackerClient';
import type { BlockName } from '../features';
import { DEFAULT_SETTINGS, type Settings } from '../state/settings';
import { trackerConfigFrom } from '../state/trackerConfig';
import { featureModeFor, RecordingBuilder } from './recording';

/** Longest clip taken, so a wrong file (a whole film) does not run for an hour. */
export const MAX_CLIP_SECONDS = 30;
const STEP_S = 1 / 30;

export interface ClipProgress {
  readonly file: string;
  /** 0..1 over all files. */
  readonly fraction: number;
}

function seek(video: HTMLVideoElement, t: number): Promise<void> {
  return new Promise((resolve, reject) => {
    const done = () => {
      video.removeEventListener('seeked', done);
      video.removeEventListener('error', fail);
      resolve();
    };
    const fail = () => reject(new Error('the browser could not decode this video'));
    video.addEventListener('seeked', done);
    video.addEventListener('error', fail);
    video.currentTime = t;
  });
}

const delay = (ms: number) => new Promise((resolve) => setTimeout(resolve, ms));

/**
 * 'seeked' can fire before the frame at the new time is decoded (Chromium 156 on a busy machine:
 * readyState still HAVE_METADATA), and grabbing the frame then throws "The image source is not
 * usable". Wait for the decoded frame, up to a second.
 */
async function frameDecoded(video: HTMLVideoElement): Promise<void> {
  for (let waited = 0; video.readyState < HTMLMediaElement.HAVE_CURRENT_DATA && waited < 1000; waited += 10) await delay(10);
}

/** Track the video's current frame, retrying a frame the browser had not made usable yet. */
async function processVideoFrame(tracker: TrackerClient, video: HTMLVideoElement, clockMs: number) {
  for (let attempt = 0; ; attempt++) {
    await frameDecoded(video);
    try {
      return await tracker.process(video, clockMs, 'full');
    } catch (err) {
      const unusable = err instanceof DOMException && err.name === 'InvalidStateError';
      if (!unusable || attempt >= 10) throw err;
      await delay(20);
    }
  }
}

function loadVideo(file: File): Promise<HTMLVideoElement> {
  return new Promise((resolve, reject) => {
    const video = document.createElement('video');
    video.muted = true;
    video.preload = 'auto';
    video.onloadeddata = () => resolve(video);
    video.onerror = () => reject(new Error(`${file.name} could not be decoded by this browser; try an MP4 (H.264) or WebM file`));
    video.src = URL.createObjectURL(file);
  });
}

/**
 * The clip worker stays up between uploads while its configuration is the same: loading the
 * landmarker takes seconds, and a performer uploads one clip per expression in a row. It goes
 * after a minute without uploads, or at once when something failed in it.
 */
const IDLE_MS = 60_000;
interface ClipWorker {
  readonly key: string;
  readonly tracker: TrackerClient;
  readonly ready: Promise<number>;
  /** Last timestamp given: they must increase strictly across uploads too. */
  clock: number;
  idle?: ReturnType<typeof setTimeout>;
}
let shared: ClipWorker | null = null;
/** Uploads run one after another on the shared worker. */
let queue: Promise<unknown> = Promise.resolve();

function drop(w: ClipWorker) {
  clearTimeout(w.idle);
  w.tracker.dispose();
  if (shared === w) shared = null;
}

async function clipWorker(config: Parameters<TrackerClient['init']>[0]): Promise<ClipWorker> {
  const key = JSON.stringify(config);
  if (shared && shared.key !== key) drop(shared);
  if (!shared) {
    const tracker = new TrackerClient();
    shared = { key, tracker, ready: tracker.init(config), clock: 0 };
  }
  const w = shared;
  clearTimeout(w.idle);
  try {
    await w.ready;
  } catch (err) {
    drop(w);
    throw err;
  }
  return w;
}

/**
 * Analyse files (videos and/or images) into one recording per file.
 * @throws Error naming the file when a file is neither video nor image or cannot be decoded.
 */
export async function analyzeFiles(
  files: readonly File[],
  blocks: readonly BlockName[],
  onProgress: (p: ClipProgress) => void,
  settings: Settings = DEFAULT_SETTINGS,
): Promise<{ file: string; builder: RecordingBuilder }[]> {
  for (const f of files) {
    if (!f.type.startsWith('video/') && !f.type.startsWith('image/')) {
      throw new Error(`${f.name} is not a video or an image (type "${f.type || 'unknown'}"); choose MP4/WebM clips or PNG/JPEG images`);
    }
    if (f.size === 0) throw new Error(`${f.name} is empty`);
  }
  const run = queue.then(() => analyzeOnSharedWorker(files, blocks, onProgress, settings));
  queue = run.catch(() => {});
  return run;
}

async function analyzeOnSharedWorker(
  files: readonly File[],
  blocks: readonly BlockName[],
  onProgress: (p: ClipProgress) => void,
  settings: Settings,
): Promise<{ file: string; builder: RecordingBuilder }[]> {
  // A set that reads the cnn block runs face-api's network on every frame, each frame waiting for its own embedding.
  const cnn = blocks.includes('cnn');
  const config = trackerConfigFrom({ ...settings, maxFaces: 2, canonicalModel: cnn ? 'face-expression' : 'off' }, featureModeFor(blocks));
  const worker = await clipWorker({ ...config, canonicalEveryFrame: cnn });
  const tracker = worker.tracker;
  try {
    const out: { file: string; builder: RecordingBuilder }[] = [];
    let clock = worker.clock; // strictly increasing timestamps across files, as the landmarker requires
    for (let i = 0; i < files.length; i++) {
      const file = files[i];
      const builder = new RecordingBuilder(blocks);
      const report = (inFile: number) => onProgress({ file: file.name, fraction: (i + Math.min(1, inFile)) / files.length });
      report(0);
      tracker.newSource(); // each file is a source of its own: no smoothing state carried over
      if (file.type.startsWith('image/')) {
        let bitmap: ImageBitmap;
        try {
          bitmap = await createImageBitmap(file);
        } catch {
          throw new Error(`${file.name} could not be decoded as an image`);
        }
        clock += 1000;
        builder.add(await tracker.process(bitmap, clock, 'full'));
      } else {
        const video = await loadVideo(file);
        try {
          const duration = Math.min(Number.isFinite(video.duration) ? video.duration : 0, MAX_CLIP_SECONDS);
          if (!(duration > 0)) throw new Error(`${file.name} has no frames the browser can show`);
          const start = clock + 1000;
          for (let t = 0; t < duration; t += STEP_S) {
            await seek(video, t);
            clock = start + t * 1000;
            builder.add(await processVideoFrame(tracker, video, clock));
            report(t / duration);
          }
        } finally {
          URL.revokeObjectURL(video.src);
          video.removeAttribute('src');
          video.load();
        }
      }
      out.push({ file: file.name, builder });
      report(1);
    }
    worker.clock = clock;
    worker.idle = setTimeout(() => drop(worker), IDLE_MS);
    return out;
  } catch (err) {
    drop(worker); // a frame that failed may have left the worker in any state: start afresh next time
    throw err;
  }
}
