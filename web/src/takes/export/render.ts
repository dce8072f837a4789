/**
 * Render a take offscreen through a character into RGBA frames, for the video and PNG exports.
 * The character is made by the app's own factories and mounted in a hidden, fixed-size container;
 * each output frame renders that frame's RigFrame (and, on cutouts, the artwork swaps the track's
 * label gives, exactly as the live replay applies them) and is rasterised into one 2D canvas:
 * mesh characters by reading their WebGL canvas back right after it rendered (same task, so the
 * drawing buffer is still there without preserveDrawingBuffer; asynchronously, glReadback.ts), cutouts by serialising the SVG and
 * decoding it as an image.
 *
 * Output frames are evenly spaced at the take's frame rate (animators expect a constant rate):
 * output frame k shows the take frame at or before k / fps.
 */
import { CUTOUT_CHARACTERS, createCutoutCharacter } from '../../characters/cutout';
import { MESH_CHARACTERS, createMeshCharacter } from '../../characters/mesh';
import { canonicalSwaps, swapsForLabel, type ExpressionBindings } from '../../characters/expressionBindings';
import { SWAP_SLOTS, type Character, type CutoutCharacter } from '../../characters/types';
import type { Take } from '../format';
import { createRigScratch, frameIndexAt, labelAt, rigFrameAt } from '../playback';
import { yieldToEventLoop, type Pace } from './chunks';
import { GlReadback } from './glReadback';

export type CharacterKind = 'cutout' | 'mesh';

export interface RenderOptions {
  readonly characterId: string;
  /** Output size in pixels (even numbers for video). */
  readonly widthPx: number;
  readonly heightPx: number;
  /** 'transparent' or a CSS colour such as '#00ff00'. */
  readonly background: string;
  /** The cutout's artwork per custom expression (as set in the Expressions panel). */
  readonly bindings?: ExpressionBindings;
  /** Makes the character (default: the app's factories; the UI may pass its own, e.g. with custom artwork). */
  readonly createCharacter?: (id: string) => Character;
  /** The caller reads pixels back every frame (pixels()): keep the canvas in CPU memory. */
  readonly readback?: boolean;
}

/** The kind of a built-in character, or null when no character has that id. */
export function characterKindOf(id: string): CharacterKind | null {
  if (CUTOUT_CHARACTERS.some((c) => c.id === id)) return 'cutout';
  if (MESH_CHARACTERS.some((c) => c.id === id)) return 'mesh';
  return null;
}

export function unknownCharacterMessage(id: string): string {
  const known = [...CUTOUT_CHARACTERS, ...MESH_CHARACTERS].map((c) => c.displayName).join(', ');
  return `character '${id}' no longer exists: pick another (${known})`;
}

/** Output frames for a take at its own rate: at least one, covering [0, durationMs). */
export function outputFrameCount(take: Take): number {
  return Math.max(1, Math.round((take.durationMs * take.fps) / 1000));
}

/** ms of output frame k. */
export function outputFrameTimeMs(take: Take, k: number): number {
  return (k * 1000) / take.fps;
}

const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));

/** A 2D canvas of the output size: OffscreenCanvas where there is one (no layout, VideoFrame-ready). */
function outputCanvas(w: number, h: number): OffscreenCanvas | HTMLCanvasElement {
  if (typeof OffscreenCanvas !== 'undefined') return new OffscreenCanvas(w, h);
  const c = document.createElement('canvas');
  c.width = w;
  c.height = h;
  return c;
}

export class FrameRenderer {
  readonly canvas: OffscreenCanvas | HTMLCanvasElement;
  private readonly ctx: OffscreenCanvasRenderingContext2D | CanvasRenderingContext2D;
  private readonly scratch = createRigScratch();
  private lastLabel: string | null = null;
  private readback: GlReadback | null = null;
  private disposed = false;

  private constructor(
    private readonly take: Take,
    private readonly options: RenderOptions,
    private readonly character: Character,
    private readonly host: HTMLDivElement,
  ) {
    this.canvas = outputCanvas(options.widthPx, options.heightPx);
    const ctx = this.canvas.getContext('2d', { alpha: true, willReadFrequently: options.readback ?? false }) as OffscreenCanvasRenderingContext2D | CanvasRenderingContext2D | null;
    if (!ctx) throw new Error('this browser cannot draw into a canvas, which the video and PNG exports need');
    this.ctx = ctx;
  }

  /** Mount the character offscreen and wait until it can draw (the face mesh loads its mesh first). */
  static async create(take: Take, options: RenderOptions): Promise<FrameRenderer> {
    const kind = characterKindOf(options.characterId);
    if (!options.createCharacter && kind === null) throw new Error(unknownCharacterMessage(options.characterId));
    const make = options.createCharacter ?? ((id: string) => (kind === 'cutout' ? createCutoutCharacter(id) : createMeshCharacter(id)));
    const character = make(options.characterId);
    const host = document.createElement('div');
    host.setAttribute('aria-hidden', 'true');
    host.dataset.testid = 'export-stage';
    // Off the page but laid out at the exact output size (WebGL sizes its buffer from it).
    host.style.cssText = `position:fixed;left:-20000px;top:0;width:${options.widthPx}px;height:${options.heightPx}px;overflow:hidden;pointer-events:none;contain:strict`;
    document.body.appendChild(host);
    try {
      // Deferred: mount only makes the DOM and the WebGL context (a task of its own); prepare()
      // spreads the rest (Mochi's geometry, shader compiles, the first upload) over more tasks.
      character.mount(host, { deferSetup: true });
      character.resize(options.widthPx, options.heightPx);
      await yieldToEventLoop();
      if (character.prepare) {
        await character.prepare();
        await yieldToEventLoop();
      }
      const r = new FrameRenderer(take, options, character, host);
      await r.ready();
      return r;
    } catch (e) {
      character.dispose();
      host.remove();
      throw e;
    }
  }

  private async ready(): Promise<void> {
    const c = this.character;
    if (c.kind === 'mesh') {
      if (!this.host.querySelector('canvas')) {
        throw new Error(`${c.displayName} needs WebGL, which this browser has turned off: export a cutout character, or a GLB / CSV`);
      }
      // The face mesh fetches its geometry after mount.
      for (let waited = 0; c.debugState().mesh === 'loading'; waited += 20) {
        if (waited > 15000) throw new Error(`${c.displayName} did not finish loading its mesh: reload the page and try again`);
        await sleep(20);
      }
      if (c.debugState().mesh === 'error') throw new Error(`${c.displayName} could not load its mesh: run setup again (npm run setup), then reload`);
      this.readback = GlReadback.for(this.host.querySelector('canvas')!);
    } else {
      const svg = this.host.querySelector('svg');
      if (!svg) throw new Error(`${c.displayName} did not draw its artwork`);
      // The live SVG fills its panel (100 %); a decoded image needs a size of its own.
      svg.setAttribute('width', String(this.options.widthPx));
      svg.setAttribute('height', String(this.options.heightPx));
    }
  }

  /** Apply the track's label to a cutout's swap slots when it changes (as LiveSession does for a replay). */
  private applyLabel(tMs: number): void {
    if (this.character.kind !== 'cutout') return;
    const label = labelAt(this.take, tMs) ?? 'neutral';
    if (label === this.lastLabel) return;
    this.lastLabel = label;
    const cutout = this.character as CutoutCharacter;
    // Takes without a custom model were labelled by the canonical network: its poses, as live.
    const swaps = this.take.recognizer === null ? canonicalSwaps(label, cutout.slots) : swapsForLabel(label, this.options.bindings ?? {}, cutout.slots);
    for (const slot of SWAP_SLOTS) cutout.setSwap(slot, swaps[slot]);
  }

  /** Draw output frame k into `canvas` (`pace` hears about the image decode the event loop runs through). */
  async render(k: number, pace?: Pace): Promise<void> {
    if (this.disposed) throw new Error('the export renderer was closed');
    const tMs = outputFrameTimeMs(this.take, k);
    const i = Math.max(0, frameIndexAt(this.take, tMs));
    const rig = { ...rigFrameAt(this.take, i, this.scratch), timestampMs: tMs };
    this.applyLabel(tMs);
    this.character.render(rig);
    const { widthPx: w, heightPx: h, background } = this.options;
    const ctx = this.ctx;
    if (this.character.kind === 'mesh') {
      const gl = this.host.querySelector('canvas')!;
      // Read back asynchronously (same task as the render: the drawing buffer is still there);
      // drawing the WebGL canvas directly would wait here for the GPU to finish the frame.
      const frame = this.readback ? await this.readback.read((p) => (pace ? pace.wait(p) : p)) : gl;
      this.clear(ctx, w, h, background);
      ctx.drawImage(frame, 0, 0, w, h);
      return;
    }
    const svg = this.host.querySelector('svg')!;
    const text = new XMLSerializer().serializeToString(svg);
    const url = URL.createObjectURL(new Blob([text], { type: 'image/svg+xml' }));
    try {
      const img = new Image(w, h);
      img.src = url;
      await (pace ? pace.wait(img.decode()) : img.decode());
      this.clear(ctx, w, h, background);
      ctx.drawImage(img, 0, 0, w, h);
    } finally {
      URL.revokeObjectURL(url);
    }
  }

  /** The last rendered frame's RGBA pixels (unpremultiplied). */
  pixels(): ImageData {
    return this.ctx.getImageData(0, 0, this.options.widthPx, this.options.heightPx);
  }

  private clear(ctx: OffscreenCanvasRenderingContext2D | CanvasRenderingContext2D, w: number, h: number, background: string): void {
    ctx.clearRect(0, 0, w, h);
    if (background !== 'transparent') {
      ctx.fillStyle = background;
      ctx.fillRect(0, 0, w, h);
    }
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.readback?.dispose();
    this.character.dispose();
    this.host.remove();
  }
}
