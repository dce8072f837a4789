/**
 * A take as a WebM video of a character, faster than real time: frames rendered offscreen
 * (render.ts) go through WebCodecs' VideoEncoder (VP8 by default, VP9 on request; encoding runs
 * off the main thread) into the muxer (webmMuxer.ts), at the take's frame rate.
 * A transparent background keeps alpha as VP8/VP9 alpha in Matroska BlockAdditions (AlphaMode 1,
 * what Chromium plays back): from the encoder itself (`alpha: 'keep'`) where the browser offers it,
 * else — Chromium 156's software VP8/VP9 refuse 'keep' — from a second encoder fed the alpha
 * plane as the luma of a grey frame, which is the layout libvpx writes itself.
 */
import type { Take } from '../format';
import { Pace } from './chunks';
import { FrameRenderer, outputFrameCount, outputFrameTimeMs, type RenderOptions } from './render';
import { WebmMuxer } from './webmMuxer';

export interface WebmOptions extends RenderOptions {
  /** Bits per second (default: 0.15 bit per pixel per frame, enough for flat cartoon artwork). */
  readonly bitrate?: number;
  /** Codec preference (default 'vp8': several times cheaper to encode in software than VP9, so the page stays responsive on small machines). */
  readonly codec?: 'vp8' | 'vp9';
  /** Encoder latency mode (default 'realtime': faster; 'quality' compresses better). */
  readonly latencyMode?: LatencyMode;
}

export interface WebmResult {
  readonly blob: Blob;
  readonly notes: readonly string[];
  readonly codec: string;
  readonly frames: number;
}

/** A key frame every this many seconds (seeking, and clusters of bounded size). */
const KEY_FRAME_INTERVAL_S = 2;

const VP9 = { codec: 'vp09.00.31.08', codecId: 'V_VP9' as const };
const VP8 = { codec: 'vp8', codecId: 'V_VP8' as const };

async function pickConfig(options: WebmOptions, fps: number, bitrate: number, alpha: boolean) {
  const order = options.codec === 'vp9' ? [VP9, VP8] : [VP8, VP9];
  for (const c of order) {
    const config: VideoEncoderConfig = {
      codec: c.codec,
      width: options.widthPx,
      height: options.heightPx,
      framerate: fps,
      bitrate,
      latencyMode: options.latencyMode ?? 'realtime',
      alpha: alpha ? 'keep' : 'discard',
    };
    try {
      const s = await VideoEncoder.isConfigSupported(config);
      if (s.supported) return { config, codecId: c.codecId };
    } catch {
      // A malformed or unknown config counts as unsupported.
    }
  }
  return null;
}

/** Copy an encoded chunk (and native alpha side data) out of the encoder's buffers. */
function chunkBytes(chunk: EncodedVideoChunk): Uint8Array {
  const data = new Uint8Array(chunk.byteLength);
  chunk.copyTo(data);
  return data;
}

function sideBytes(meta: EncodedVideoChunkMetadata | undefined): Uint8Array | null {
  const side = (meta as { alphaSideData?: BufferSource } | undefined)?.alphaSideData;
  if (!side) return null;
  return side instanceof ArrayBuffer ? new Uint8Array(side.slice(0)) : new Uint8Array(side.buffer, side.byteOffset, side.byteLength).slice();
}

/**
 * An I420 frame whose luma is the canvas's alpha channel (chroma neutral): the alpha stream of a
 * VP8/VP9 alpha WebM is exactly this, encoded by a second encoder (what libvpx does itself).
 */
class AlphaPlane {
  private readonly buffer: Uint8Array;
  constructor(private readonly w: number, private readonly h: number) {
    this.buffer = new Uint8Array(w * h + 2 * (w / 2) * (h / 2));
    this.buffer.fill(128, w * h);
  }
  frame(pixels: Uint8ClampedArray, timestamp: number, duration: number): VideoFrame {
    const y = this.buffer;
    const n = this.w * this.h;
    for (let i = 0, j = 3; i < n; i++, j += 4) y[i] = pixels[j];
    return new VideoFrame(y, { format: 'I420', codedWidth: this.w, codedHeight: this.h, timestamp, duration });
  }
}

export async function takeToWebm(take: Take, options: WebmOptions, pace: Pace = new Pace()): Promise<WebmResult> {
  if (typeof VideoEncoder === 'undefined' || typeof VideoFrame === 'undefined') {
    throw new Error('this browser cannot encode video (WebCodecs is missing): use a current Chrome, Edge or Chromium, or export a PNG sequence');
  }
  const { widthPx: w, heightPx: h } = options;
  const fps = take.fps;
  const bitrate = options.bitrate ?? Math.round(w * h * fps * 0.15);
  const notes: string[] = [];
  const background = options.background;
  const transparent = background === 'transparent';
  // Alpha: the encoder's own ('keep') where the browser has it, else a second encoder for the alpha plane.
  let picked = transparent ? await pickConfig(options, fps, bitrate, true) : null;
  const nativeAlpha = picked !== null;
  picked ??= await pickConfig(options, fps, bitrate, false);
  if (!picked) throw new Error(`this browser cannot encode VP8 or VP9 video at ${w}×${h}: try a smaller size, or export a PNG sequence`);
  const { config, codecId } = picked;
  if (options.codec === 'vp9' && codecId !== 'V_VP9') notes.push('This browser cannot encode VP9 at this size; the video is VP8.');
  const splitAlpha = transparent && !nativeAlpha;

  const muxer = new WebmMuxer({ codecId, widthPx: w, heightPx: h, fps, alpha: transparent });
  // Set from the encoders' callbacks; checked between frames.
  let failure = null as Error | null;
  const fail = (e: unknown) => {
    failure ??= e instanceof Error ? e : new Error(String(e));
  };
  // Colour and alpha chunks come from two encoders, each in order: pair them by position.
  const colour: { data: Uint8Array; ms: number; key: boolean; alpha: Uint8Array | null }[] = [];
  const alphaQueue: { data: Uint8Array; ms: number }[] = [];
  const drain = () => {
    while (colour.length && (!splitAlpha || alphaQueue.length)) {
      const c = colour.shift()!;
      const a = splitAlpha ? alphaQueue.shift()! : null;
      if (a && a.ms !== c.ms) throw new Error(`internal error: alpha frame at ${a.ms} ms paired with colour at ${c.ms} ms`);
      muxer.addFrame(c.data, c.ms, c.key, a ? a.data : c.alpha);
    }
  };
  const encoder = new VideoEncoder({
    output: (chunk, meta) => {
      try {
        colour.push({ data: chunkBytes(chunk), ms: chunk.timestamp / 1000, key: chunk.type === 'key', alpha: sideBytes(meta) });
        drain();
      } catch (e) {
        fail(e);
      }
    },
    error: (e) => fail(new Error(`the video encoder failed: ${e.message}`)),
  });
  const alphaEncoder = splitAlpha
    ? new VideoEncoder({
        output: (chunk) => {
          try {
            alphaQueue.push({ data: chunkBytes(chunk), ms: chunk.timestamp / 1000 });
            drain();
          } catch (e) {
            fail(e);
          }
        },
        error: (e) => fail(new Error(`the alpha encoder failed: ${e.message}`)),
      })
    : null;
  const renderer = await FrameRenderer.create(take, { ...options, background, readback: splitAlpha });
  try {
    encoder.configure(config);
    // The alpha plane is mostly flat: a quarter of the bit rate keeps its edges clean.
    alphaEncoder?.configure({ ...config, alpha: 'discard', bitrate: Math.round(bitrate / 4) });
    const plane = splitAlpha ? new AlphaPlane(w, h) : null;
    const n = outputFrameCount(take);
    const keyEvery = Math.max(1, Math.round(fps * KEY_FRAME_INTERVAL_S));
    const durationUs = Math.round(1e6 / fps);
    const encoders = alphaEncoder ? [encoder, alphaEncoder] : [encoder];
    for (let k = 0; k < n; k++) {
      if (failure) throw failure;
      await renderer.render(k, pace);
      const timestamp = Math.round(outputFrameTimeMs(take, k) * 1000);
      // Both streams get key frames at the same frames, so a seek finds both decodable.
      const keyFrame = k % keyEvery === 0;
      const frame = new VideoFrame(renderer.canvas, { timestamp, duration: durationUs, alpha: nativeAlpha ? 'keep' : 'discard' });
      try {
        encoder.encode(frame, { keyFrame });
      } finally {
        frame.close();
      }
      if (alphaEncoder && plane) {
        const a = plane.frame(renderer.pixels().data, timestamp, durationUs);
        try {
          alphaEncoder.encode(a, { keyFrame });
        } finally {
          a.close();
        }
      }
      // Back-pressure: the encoders work off-thread; do not queue more than a few frames ahead.
      for (const e of encoders) {
        while (e.encodeQueueSize > 2 && !failure) {
          await pace.wait(new Promise<void>((resolve) => e.addEventListener('dequeue', () => resolve(), { once: true })));
          pace.throwIfCancelled();
        }
      }
      await pace.step(k / n);
    }
    await pace.wait(Promise.all(encoders.map((e) => e.flush())));
    if (failure) throw failure;
    if (muxer.frameCount !== n) throw new Error(`internal error: ${muxer.frameCount} of ${n} frames reached the file`);
    const blob = muxer.finish((n * 1000) / fps);
    return { blob, notes, codec: config.codec, frames: muxer.frameCount };
  } finally {
    for (const e of [encoder, alphaEncoder]) if (e && e.state !== 'closed') e.close();
    renderer.dispose();
  }
}
