/**
 * The export benchmark's page (`npm run bench:export`): builds the synthetic take (testTake.ts;
 * landmarks on MediaPipe's canonical mesh, so the face-mesh character looks like a face) and
 * exports it on request through the same `exportTake` the app uses, measuring wall time, output
 * size, the longest slice between yields and the longest main-thread task the browser saw
 * (PerformanceObserver 'longtask': every task over 50 ms). WebM results are also loaded in a
 * <video> to read back their duration, size and transparency, and PNG ZIPs are unpacked and their
 * first frame decoded: `checks` says whether each file is what it claims to be.
 */
import { loadCanonicalFaceMesh } from '../characters/mesh/canonicalMesh';
import { exportTake, type ExportFormat } from '../takes/export';
import { FrameRenderer } from '../takes/export/render';
import type { Take } from '../takes/format';
import { makeTestTake } from '../takes/testTake';

export interface BenchExportResult {
  readonly format: ExportFormat;
  readonly characterId: string;
  readonly background: string;
  readonly seconds: number;
  readonly bytes: number;
  readonly fileName: string;
  readonly notes: readonly string[];
  readonly longestSliceMs: number;
  readonly longestTaskMs: number;
  readonly longTasks: number;
  /** Main-thread tasks over the 100 ms bar. */
  readonly overBar: number;
  readonly video?: VideoProbe;
  readonly checks: readonly { readonly what: string; readonly ok: boolean; readonly detail: string }[];
}

interface VideoProbe {
  readonly durationS: number;
  readonly widthPx: number;
  readonly heightPx: number;
  /** Alpha (0–255) of a corner pixel and of the centre, 1 s in. */
  readonly cornerAlpha: number;
  readonly centreAlpha: number;
}

/** Alpha at a corner and at the centre of an image source. */
function alphaOf(source: CanvasImageSource, w: number, h: number): [number, number] {
  const c = new OffscreenCanvas(w, h);
  const ctx = c.getContext('2d', { willReadFrequently: true })!;
  ctx.drawImage(source, 0, 0, w, h);
  return [ctx.getImageData(2, 2, 1, 1).data[3], ctx.getImageData(w >> 1, h >> 1, 1, 1).data[3]];
}

let longTasks: number[] = [];
new PerformanceObserver((list) => {
  for (const e of list.getEntries()) longTasks.push(e.duration);
}).observe({ type: 'longtask', buffered: false });

let takeCache: Promise<Take> | null = null;
function take(seconds: number): Promise<Take> {
  takeCache ??= loadCanonicalFaceMesh().then((mesh) => makeTestTake({ frames: Math.round(seconds * 30), fps: 30, faceCm: mesh.positionsCm, name: 'Bench take' }));
  return takeCache;
}

/** Play the WebM in a <video>: duration after seeking far (Infinity until the player knows), and its size. */
async function probeVideo(blob: Blob): Promise<VideoProbe> {
  const v = document.createElement('video');
  v.muted = true;
  const url = URL.createObjectURL(blob);
  try {
    v.src = url;
    await new Promise<void>((resolve, reject) => {
      v.onloadedmetadata = () => resolve();
      v.onerror = () => reject(new Error(`the video does not load: ${v.error?.message ?? 'unknown error'}`));
    });
    if (!Number.isFinite(v.duration)) {
      v.currentTime = 1e7;
      await new Promise((r) => (v.ontimeupdate = r));
    }
    const durationS = v.duration;
    // Seeked fires before the frame is always on screen: wait for the frame itself too (1 s at most).
    const presented = new Promise((r) => {
      v.requestVideoFrameCallback(() => r(null));
      setTimeout(r, 1000);
    });
    v.currentTime = Math.min(1, durationS / 2);
    await new Promise((r) => (v.onseeked = r));
    await presented;
    const [cornerAlpha, centreAlpha] = alphaOf(v, v.videoWidth, v.videoHeight);
    return { durationS, widthPx: v.videoWidth, heightPx: v.videoHeight, cornerAlpha, centreAlpha };
  } finally {
    URL.revokeObjectURL(url);
  }
}

/** The stored entries of a ZIP (central directory walk). */
function zipEntries(bytes: Uint8Array): { name: string; data: Uint8Array }[] {
  const dv = new DataView(bytes.buffer);
  const end = bytes.length - 22;
  if (dv.getUint32(end, true) !== 0x06054b50) throw new Error('no ZIP end record');
  const out = [];
  let p = dv.getUint32(end + 16, true);
  for (let i = 0; i < dv.getUint16(end + 10, true); i++) {
    const size = dv.getUint32(p + 24, true);
    const nameLen = dv.getUint16(p + 28, true);
    const local = dv.getUint32(p + 42, true);
    const start = local + 30 + dv.getUint16(local + 26, true) + dv.getUint16(local + 28, true);
    out.push({ name: new TextDecoder().decode(bytes.subarray(p + 46, p + 46 + nameLen)), data: bytes.subarray(start, start + size) });
    p += 46 + nameLen + dv.getUint16(p + 30, true) + dv.getUint16(p + 32, true);
  }
  return out;
}

type Check = BenchExportResult['checks'][number];

async function checkFile(format: ExportFormat, blob: Blob, t: Take, video: VideoProbe | undefined, background: string): Promise<Check[]> {
  const clear = background === 'transparent';
  const frames = t.frames.length;
  const bytes = new Uint8Array(await blob.arrayBuffer());
  const check = (what: string, ok: boolean, detail: string): Check => ({ what, ok, detail });
  const ascii = (a: number, b: number) => String.fromCharCode(...bytes.subarray(a, b));
  switch (format) {
    case 'csv': {
      const lines = new TextDecoder().decode(bytes).trimEnd().split('\n');
      return [check('one row per frame', lines.length === frames + 1, `${lines.length - 1} rows for ${frames} frames`), check('header', lines[0].startsWith('Timecode,BlendShapeCount,EyeBlinkLeft,'), lines[0].slice(0, 40))];
    }
    case 'json': {
      const back = JSON.parse(new TextDecoder().decode(bytes)) as Take;
      return [check('imports back', back.frames.length === frames && back.format === t.format, `${back.frames.length} frames`)];
    }
    case 'glb':
      return [check('GLB header', ascii(0, 4) === 'glTF' && new DataView(bytes.buffer).getUint32(8, true) === bytes.length, ascii(0, 4))];
    case 'png-zip': {
      const entries = zipEntries(bytes);
      const png = entries[0]?.data;
      const sig = png && Array.from(png.subarray(0, 8)).join(',') === '137,80,78,71,13,10,26,10';
      const img = await createImageBitmap(new Blob([png as BlobPart], { type: 'image/png' }));
      const [corner, centre] = alphaOf(img, img.width, img.height);
      return [
        check('one PNG per frame', entries.length === frames, `${entries.length} PNGs for ${frames} frames`),
        check('PNG signature + size', !!sig && img.width === 512 && img.height === 512, `${img.width}×${img.height}`),
        clear
          ? check('transparent background, opaque character', corner === 0 && centre > 0, `alpha corner ${corner}, centre ${centre}`)
          : check('opaque background', corner === 255 && centre === 255, `alpha corner ${corner}, centre ${centre}`),
      ];
    }
    case 'webm': {
      const v = video!;
      const expected = frames / t.fps;
      return [
        check('duration', Math.abs(v.durationS - expected) < 1.5 / t.fps, `${v.durationS.toFixed(3)} s, expected ${expected.toFixed(3)} s`),
        check('size', v.widthPx === 512 && v.heightPx === 512, `${v.widthPx}×${v.heightPx}`),
        clear
          ? check('transparent background, opaque character', v.cornerAlpha < 8 && v.centreAlpha > 200, `alpha corner ${v.cornerAlpha}, centre ${v.centreAlpha}`)
          : check('opaque background', v.cornerAlpha === 255 && v.centreAlpha === 255, `alpha corner ${v.cornerAlpha}, centre ${v.centreAlpha}`),
      ];
    }
  }
}

async function run(format: ExportFormat, characterId: string, seconds = 60, background = 'transparent'): Promise<BenchExportResult> {
  const t = await take(seconds);
  // Long-task entries of earlier work (building the take) arrive late: let them land first.
  await new Promise((r2) => setTimeout(r2, 200));
  longTasks = [];
  const t0 = performance.now();
  const r = await exportTake(t, format, { characterId, background, widthPx: 512, heightPx: 512 });
  const secondsTaken = (performance.now() - t0) / 1000;
  // Long-task entries arrive after the task; give the observer a moment.
  await new Promise((r2) => setTimeout(r2, 200));
  const video = format === 'webm' ? await probeVideo(r.blob) : undefined;
  return {
    format,
    characterId,
    seconds: secondsTaken,
    bytes: r.blob.size,
    fileName: r.fileName,
    notes: r.notes,
    longestSliceMs: r.longestSliceMs,
    longestTaskMs: longTasks.length ? Math.max(...longTasks) : 0,
    longTasks: longTasks.length,
    overBar: longTasks.filter((d) => d > 100).length,
    video,
    background,
    checks: await checkFile(format, r.blob, t, video, background),
  };
}

/** Cancel a video export mid-way: it must reject with an AbortError and leave no offscreen stage behind. */
async function cancelCheck(characterId: string): Promise<{ ok: boolean; detail: string }> {
  const t = await take(60);
  const ac = new AbortController();
  try {
    await exportTake(t, 'webm', { characterId }, { signal: ac.signal, onProgress: (p) => p > 0.02 && ac.abort() });
    return { ok: false, detail: 'the export finished although it was cancelled' };
  } catch (e) {
    const left = document.querySelectorAll('[data-testid="export-stage"]').length;
    const name = (e as Error).name;
    return { ok: name === 'AbortError' && left === 0, detail: `${name}: ${(e as Error).message}; ${left} offscreen stages left` };
  }
}

/** One rendered output frame as a PNG data URL (`--save` writes these, to look at what the exports draw). */
async function snapshot(characterId: string, k: number, seconds = 60, background = 'transparent'): Promise<string> {
  const r = await FrameRenderer.create(await take(seconds), { characterId, widthPx: 512, heightPx: 512, background });
  try {
    await r.render(k);
    const blob = await (r.canvas as OffscreenCanvas).convertToBlob({ type: 'image/png' });
    return await new Promise<string>((resolve) => {
      const fr = new FileReader();
      fr.onload = () => resolve(String(fr.result));
      fr.readAsDataURL(blob);
    });
  } finally {
    r.dispose();
  }
}

declare global {
  interface Window {
    benchExport: { run: typeof run; snapshot: typeof snapshot; cancelCheck: typeof cancelCheck; ready: boolean };
  }
}
window.benchExport = { run, snapshot, cancelCheck, ready: true };
document.getElementById('status')!.textContent = 'ready';
