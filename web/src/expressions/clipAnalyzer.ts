/**
 * Uploading clips or images as an expression's examples: each file is decoded in the page and
 * every frame is run through a tracking worker of its own (so the live session's smoothing and
 * timestamps are untouched), at 30 frames per second of video, none dropped.
 */
import { TrackerClient } from '../inference/trackerClient';
import type { BlockName } from '../features';
import { DEFAULT_SETTINGS, type Settings } from '../state/settings';
import { trackerConfigFrom } from '../app/liveSession';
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
  const tracker = new TrackerClient();
  try {
    // A set that reads the cnn block runs face-api's network on every frame, each frame waiting for its own embedding.
    const cnn = blocks.includes('cnn');
    const config = trackerConfigFrom({ ...settings, maxFaces: 2, canonicalModel: cnn ? 'face-expression' : 'off' }, featureModeFor(blocks));
    await tracker.init({ ...config, canonicalEveryFrame: cnn });
    const out: { file: string; builder: RecordingBuilder }[] = [];
    let clock = 0; // strictly increasing timestamps across files, as the landmarker requires
    for (let i = 0; i < files.length; i++) {
      const file = files[i];
      const builder = new RecordingBuilder(blocks);
      const report = (inFile: number) => onProgress({ file: file.name, fraction: (i + Math.min(1, inFile)) / files.length });
      report(0);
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
    return out;
  } finally {
    tracker.dispose();
  }
}
