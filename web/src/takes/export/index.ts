/**
 * Exporting a take: `exportTake(take, format, options, { onProgress, signal })` → a Blob and a
 * suggested file name, for
 *   'webm'    video of a character at the take's frame rate (transparent or a colour)
 *   'png-zip' the same frames as a PNG sequence in a ZIP
 *   'glb'     glTF binary with morph-target and head animation (mesh characters)
 *   'csv'     the 52 blendshapes + head and eye angles per frame, Live Link Face's layout
 *   'json'    the whole take (schema-versioned; imports back)
 * Every export works in slices that yield to the event loop (chunks.ts: ≤ ~40 ms each), reports
 * progress 0..1 and stops on `signal` (rejecting with an AbortError). Bad input is refused before
 * any work with a message that says what to do; nothing is changed either way (exports only read).
 */
import type { Take } from '../format';
import { Pace, type ExportHooks } from './chunks';
import { GLB_CUTOUT_MESSAGE, takeToGlb, type GlbOptions } from './glb';
import { takeToJson } from './json';
import { liveLinkCsv, type LiveLinkCsvOptions } from './liveLinkCsv';
import { takeToPngZip } from './pngZip';
import { takeToWebm, type WebmOptions } from './webm';
import { characterKindOf, unknownCharacterMessage } from './render';
import type { ExpressionBindings } from '../../characters/expressionBindings';
import type { Character } from '../../characters/types';

export { ExportCancelled, type ExportHooks } from './chunks';
export { GLB_CHARACTERS, GLB_CUTOUT_MESSAGE, hasGlbWriter } from './glb';

export const EXPORT_FORMATS = ['webm', 'png-zip', 'glb', 'csv', 'json'] as const;
export type ExportFormat = (typeof EXPORT_FORMATS)[number];

export const EMPTY_TAKE_MESSAGE = 'this take has no frames: record something first';

export interface ExportOptions {
  /** Character for webm / png-zip / glb (default: the one the take was recorded with). */
  readonly characterId?: string;
  /** Video / PNG size in pixels (even, 16–3840; default 512 × 512). */
  readonly widthPx?: number;
  readonly heightPx?: number;
  /** 'transparent' (default) or a CSS colour. */
  readonly background?: string;
  readonly bindings?: ExpressionBindings;
  /** The UI's own character factory (e.g. a cutout with custom artwork). */
  readonly createCharacter?: (id: string) => Character;
  readonly csv?: LiveLinkCsvOptions;
  readonly glb?: GlbOptions;
  /** WebM encoder choices (default VP8, realtime, 0.15 bit per pixel per frame). */
  readonly video?: Pick<WebmOptions, 'codec' | 'bitrate' | 'latencyMode'>;
}

export interface ExportResult {
  readonly blob: Blob;
  readonly fileName: string;
  /** Things the user should know about the file (e.g. a fallback that was taken). */
  readonly notes: readonly string[];
  /** Longest slice of main-thread work between two yields, ms (the benchmark reports it). */
  readonly longestSliceMs: number;
}

/** A file-name-safe version of the take's name. */
export function fileStem(take: Take): string {
  const s = take.name.normalize('NFKD').replace(/[^\w\- ]+/g, '').trim().replace(/\s+/g, '-').slice(0, 80);
  return s || 'take';
}

function isColour(value: string): boolean {
  if (typeof CSS !== 'undefined' && typeof CSS.supports === 'function') return CSS.supports('color', value);
  return /^#([0-9a-f]{3}|[0-9a-f]{4}|[0-9a-f]{6}|[0-9a-f]{8})$/i.test(value) || /^[a-z]+$/i.test(value);
}

function checkSize(name: string, v: number): void {
  if (!Number.isInteger(v) || v < 16 || v > 3840 || v % 2 !== 0) {
    throw new Error(`${name} is ${v}; use an even whole number of pixels from 16 to 3840`);
  }
}

/** Export `take` as `format`. Rejects with a user-facing Error (or an AbortError when cancelled). */
export async function exportTake(take: Take, format: ExportFormat, options: ExportOptions = {}, hooks: ExportHooks = {}): Promise<ExportResult> {
  if (!(EXPORT_FORMATS as readonly string[]).includes(format)) {
    throw new Error(`unknown export format '${String(format)}': choose one of ${EXPORT_FORMATS.join(', ')}`);
  }
  if (!take.frames || take.frames.length === 0) throw new Error(EMPTY_TAKE_MESSAGE);
  const pace = new Pace(hooks);
  pace.throwIfCancelled();
  hooks.onProgress?.(0);
  const stem = fileStem(take);
  const characterId = options.characterId ?? take.character.id;
  const needsCharacter = format === 'webm' || format === 'png-zip' || format === 'glb';
  if (needsCharacter && !options.createCharacter && characterKindOf(characterId) === null) throw new Error(unknownCharacterMessage(characterId));
  if (format === 'glb' && characterKindOf(characterId) === 'cutout') throw new Error(GLB_CUTOUT_MESSAGE);

  const done = (blob: Blob, fileName: string, notes: readonly string[] = []): ExportResult => {
    pace.finish();
    return { blob, fileName, notes, longestSliceMs: pace.longestSliceMs };
  };

  switch (format) {
    case 'csv': {
      const text = await liveLinkCsv(take, options.csv, pace);
      return done(new Blob([text], { type: 'text/csv' }), `${stem}_LiveLinkFace.csv`);
    }
    case 'json':
      return done(await takeToJson(take, pace), `${stem}.take.json`);
    case 'glb': {
      const bytes = await takeToGlb(take, characterId, options.glb, pace);
      return done(new Blob([bytes], { type: 'model/gltf-binary' }), `${stem}_${characterId}.glb`);
    }
    case 'webm':
    case 'png-zip': {
      const widthPx = options.widthPx ?? 512;
      const heightPx = options.heightPx ?? 512;
      checkSize('width', widthPx);
      checkSize('height', heightPx);
      const background = options.background ?? 'transparent';
      if (background !== 'transparent' && !isColour(background)) {
        throw new Error(`background '${background}' is not a colour: use 'transparent' or a CSS colour such as #00ff00`);
      }
      const render = { characterId, widthPx, heightPx, background, bindings: options.bindings, createCharacter: options.createCharacter };
      if (format === 'png-zip') {
        const folder = `${stem}_${characterId}`;
        const { blob } = await takeToPngZip(take, render, folder, pace);
        return done(blob, `${folder}_png.zip`);
      }
      const r = await takeToWebm(take, { ...render, ...options.video }, pace);
      return done(r.blob, `${stem}_${characterId}.webm`, r.notes);
    }
  }
}
