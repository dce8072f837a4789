/**
 * Reading and writing take files: `parseTake` / `validateTake` check everything a take must be and
 * throw TakeFormatError with a message for the user (what is wrong, where, what to do);
 * `serializeTake` writes the canonical text (stable key order, one frame per line).
 *
 * Port of server/take_format/ (the reference): the same rules, limits and messages, pinned by
 * tests/vectors/take_v1.json. A take the server exports and one this module writes are byte-identical.
 */
import { BLENDSHAPE_COUNT } from '../geometry/blendshapes';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { LABEL_SOURCES } from '../rig/retargetPack';
import { blockSize } from '../features/schema';
import {
  TAKE_FORMAT,
  TAKE_SCHEMA_VERSION,
  type ExpressionTrack,
  type Take,
  type TakeFrame,
  type TakeRecognizerRef,
  type TakeRig,
  type TrackSegment,
} from './format';

export const LANDMARK_VALUES = 478 * 3;
export const MATRIX_VALUES = 16;
/** Geometric blocks only: HoG / LBP are too large to keep per frame (re-decoding them needs the video). */
export const TAKE_FEATURE_BLOCKS = ['eq5', 'mesh', 'blendshapes'] as const;
/** Two hours at 30 fps. */
export const MAX_FRAMES = 216_000;
export const MAX_NAME_CHARS = 200;
export const MAX_LABELS = 64;
const MAX_LABEL_CHARS = 64;
/** A take lasts at most 24 hours: every tMs, durationMs and track time is at most this (server/take_format/limits.py). */
export const MAX_TAKE_HOURS = 24;
export const MAX_TAKE_MS = MAX_TAKE_HOURS * 60 * 60 * 1000;
export const MAX_FPS = 1000;
/** A source's width and height. */
export const MAX_IMAGE_PX = 65_535;
/** Ids, sizes and entries: whole numbers a double holds exactly. */
const MAX_JS_INTEGER = Number.MAX_SAFE_INTEGER;
const TRACK_ORIGINS = ['live', 'edited', 'redecoded'] as const;
const SOURCE_KINDS = ['camera', 'file'] as const;
const CHARACTER_KINDS = ['cutout', 'mesh'] as const;
const RIG_BOOLEANS: readonly string[] = ['faceFound', 'autoBlink', 'mirrored'];
/** TakeRig's keys in format.ts order (the order they are written in). */
export const RIG_KEYS: readonly (keyof TakeRig)[] = [
  'faceFound', 'headOffsetX', 'headOffsetY', 'headScale', 'headRollRad', 'headYawRad', 'headPitchRad',
  'eyeOpenScreenLeft', 'eyeOpenScreenRight', 'autoBlink', 'gazeX', 'gazeY', 'jawOpen', 'mouthSmile',
  'mouthFrown', 'mouthPucker', 'mouthFunnel', 'mouthStretch', 'mouthShiftX', 'browRaiseScreenLeft',
  'browRaiseScreenRight', 'sourceAspect', 'mirrored',
]; // prettier-ignore
const MAX_SEGMENTS = MAX_FRAMES;

/** The data is not a usable take; the message is meant for the user as is. */
export class TakeFormatError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'TakeFormatError';
  }
}

const fail = (message: string): never => {
  throw new TakeFormatError(message);
};

// --- parsing ---------------------------------------------------------------------------------------

const utf8Length = (s: string) => new TextEncoder().encode(s).length;

type JsonProblem = { kind: 'end' | 'char' | 'constant'; pos: number; token: string };

/**
 * Where and why `text` is not JSON, or null. A scanner of our own rather than the engine's message
 * (which differs between engines and often lacks a position), the same as Python's json_problem.
 */
export function jsonProblem(text: string): JsonProblem | null {
  const n = text.length;
  let i = 0;
  const stop = (kind: JsonProblem['kind'], pos: number, token = ''): never => {
    throw { kind, pos, token } satisfies JsonProblem;
  };
  const need = (pos: number): string => (pos >= n ? stop('end', n) : text[pos]);
  const isDigit = (c: string | undefined) => c !== undefined && c >= '0' && c <= '9';
  const ws = () => {
    while (i < n && (text[i] === ' ' || text[i] === '\t' || text[i] === '\n' || text[i] === '\r')) i++;
  };
  const digits = () => {
    if (!isDigit(need(i))) stop('char', i);
    while (i < n && isDigit(text[i])) i++;
  };
  const string = () => {
    i++;
    for (;;) {
      const c = need(i);
      if (c === '"') {
        i++;
        return;
      }
      if (c === '\\') {
        const e = need(i + 1);
        if (e === 'u') {
          for (let k = 2; k < 6; k++) if (!/[0-9a-fA-F]/.test(need(i + k))) stop('char', i + k);
          i += 6;
        } else if ('"\\/bfnrt'.includes(e)) i += 2;
        else stop('char', i + 1);
      } else if (c < ' ') stop('char', i);
      else i++;
    }
  };
  const number = () => {
    const start = i;
    if (text[i] === '-') {
      i++;
      if (text.startsWith('Infinity', i)) stop('constant', start, '-Infinity');
    }
    if (need(i) === '0') i++;
    else digits();
    if (i < n && text[i] === '.') {
      i++;
      digits();
    }
    if (i < n && (text[i] === 'e' || text[i] === 'E')) {
      i++;
      if (need(i) === '+' || need(i) === '-') i++;
      digits();
    }
  };
  const value = (depth: number): void => {
    if (depth > 512) stop('char', i);
    const c = need(i);
    if (c === '{' || c === '[') {
      const close = c === '{' ? '}' : ']';
      i++;
      ws();
      if (need(i) === close) {
        i++;
        return;
      }
      for (;;) {
        if (c === '{') {
          if (need(i) !== '"') stop('char', i);
          string();
          ws();
          if (need(i) !== ':') stop('char', i);
          i++;
          ws();
        }
        value(depth + 1);
        ws();
        const d = need(i);
        i++;
        if (d === close) return;
        if (d !== ',') stop('char', i - 1);
        ws();
      }
    } else if (c === '"') string();
    else if (c === '-' || isDigit(c)) number();
    else if (c === 't' || c === 'f' || c === 'n') {
      const word = c === 't' ? 'true' : c === 'f' ? 'false' : 'null';
      for (let k = 0; k < word.length; k++) if (need(i + k) !== word[k]) stop('char', i + k);
      i += word.length;
    } else if (text.startsWith('NaN', i) || text.startsWith('Infinity', i)) stop('constant', i, c === 'N' ? 'NaN' : 'Infinity');
    else stop('char', i);
  };
  try {
    ws();
    value(0);
    ws();
    if (i < n) stop('char', i);
  } catch (err) {
    if (err && typeof err === 'object' && 'kind' in err) return err as JsonProblem;
    return { kind: 'char', pos: 0, token: '' }; // nested too deeply for the stack
  }
  return null;
}

function notJson(text: string, fallback: string): TakeFormatError {
  const p = jsonProblem(text);
  if (!p) return new TakeFormatError(`not JSON: ${fallback}`);
  const at = utf8Length(text.slice(0, p.pos));
  if (p.kind === 'end') return new TakeFormatError(`not JSON (the file is cut off at byte ${at}?): export the take again`);
  if (p.kind === 'constant') {
    return new TakeFormatError(`not JSON: ${p.token} at byte ${at} is not a JSON number (the file holds a NaN or infinite value)`);
  }
  return new TakeFormatError(`not JSON: unexpected ${JSON.stringify(text[p.pos])} at byte ${at}`);
}

/** A take file's text → the validated take; throws TakeFormatError. */
export function parseTake(text: string): Take {
  if (text.trim() === '') fail('the file is empty: it holds no take');
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (err) {
    throw notJson(text, err instanceof Error ? err.message : String(err));
  }
  return validateTake(json);
}

// --- validation ------------------------------------------------------------------------------------

/** A number as JSON.stringify writes it (messages quote values the way the file holds them). */
const num = (x: number) => JSON.stringify(x);

function typeName(v: unknown): string {
  if (v === null || v === undefined) return 'null';
  if (typeof v === 'boolean') return 'a boolean';
  if (typeof v === 'number') return 'a number';
  if (typeof v === 'string') return 'a string';
  if (Array.isArray(v)) return 'a list';
  return 'an object';
}

type Obj = Record<string, unknown>;

function number(v: unknown, where: string): number {
  if (typeof v !== 'number') fail(`${where} must be a number, not ${typeName(v)}`);
  const x = v as number;
  if (!Number.isFinite(x)) fail(`${where} is ${Number.isNaN(x) ? 'NaN' : 'infinite'}; values must be finite`);
  return x;
}

function integer(v: unknown, where: string, minimum = 0, maximum = MAX_JS_INTEGER): number {
  if (typeof v === 'number' && !Number.isFinite(v)) number(v, where);
  if (typeof v !== 'number' || !Number.isInteger(v)) {
    fail(`${where} must be a whole number, not ${typeof v === 'number' ? num(v) : typeName(v)}`);
  }
  const x = v as number;
  if (x < minimum) fail(`${where} must be at least ${minimum}, not ${num(x)}`);
  if (x > maximum) fail(`${where} is ${num(x)}; it must be at most ${maximum}`);
  return x;
}

/** A time in the take (ms): finite and at most MAX_TAKE_MS. */
function time(v: unknown, where: string): number {
  const x = number(v, where);
  if (x > MAX_TAKE_MS) fail(`${where} is ${num(x)} ms; a take lasts at most ${MAX_TAKE_HOURS} hours (${MAX_TAKE_MS} ms)`);
  return x;
}

const optionalId = (v: unknown, where: string): number | null => (v === null || v === undefined ? null : integer(v, where, 1));

/**
 * Why `s` cannot be a name (without the field), or null: control characters (U+0000-U+001F,
 * U+007F-U+009F) and the bidirectional embedding, override and isolate characters (U+202A-U+202E,
 * U+2066-U+2069) are refused; the left-to-right and right-to-left marks are allowed. Positions count
 * characters (code points) from 1. Same words as server/take_format/limits.py name_character_problem.
 */
export function nameCharacterProblem(s: string): string | null {
  let i = 0;
  for (const ch of s) {
    i += 1;
    const cp = ch.codePointAt(0)!;
    let what: string;
    let why: string;
    if (cp <= 0x1f || (cp >= 0x7f && cp <= 0x9f)) {
      what = 'a control character';
      why = 'a name is one line of visible text';
    } else if ((cp >= 0x202a && cp <= 0x202e) || (cp >= 0x2066 && cp <= 0x2069)) {
      what = 'a bidirectional control character';
      why = 'it makes the name display in another order than it is written';
    } else {
      continue;
    }
    return `has ${what} (U+${cp.toString(16).toUpperCase().padStart(4, '0')}) at character ${i}; remove it (${why})`;
  }
  return null;
}

/** A take's name: a non-empty string of at most MAX_NAME_CHARS, without control or bidirectional control characters. */
function takeName(v: unknown, where: string): string {
  const s = string(v, where);
  const problem = nameCharacterProblem(s);
  if (problem !== null) fail(`${where} ${problem}`);
  return s;
}

function string(v: unknown, where: string, maxChars = MAX_NAME_CHARS, allowEmpty = false): string {
  if (typeof v !== 'string') fail(`${where} must be a string, not ${typeName(v)}`);
  const s = v as string;
  if (!allowEmpty && s.trim() === '') fail(`${where} is empty`);
  // Python counts code points; so must we, for the same limit.
  const chars = [...s].length;
  if (chars > maxChars) fail(`${where} is ${chars} characters long; at most ${maxChars}`);
  return s;
}

function boolean(v: unknown, where: string): boolean {
  if (typeof v !== 'boolean') fail(`${where} must be true or false, not ${typeName(v)}`);
  return v as boolean;
}

function object(v: unknown, where: string): Obj {
  if (v === null || typeof v !== 'object' || Array.isArray(v)) fail(`${where} must be an object, not ${typeName(v)}`);
  return v as Obj;
}

function choice<T extends string>(v: unknown, where: string, allowed: readonly T[]): T {
  if (!(allowed as readonly unknown[]).includes(v)) {
    const shown = typeof v === 'string' || typeof v === 'number' || v === null || v === undefined ? JSON.stringify(v ?? null) : typeName(v);
    fail(`${where} must be one of ${allowed.join(', ')}, not ${shown}`);
  }
  return v as T;
}

function numbers(v: unknown, where: string, length: number | null, what = ''): number[] {
  if (!Array.isArray(v)) fail(`${where} must be a list of numbers, not ${typeName(v)}`);
  const a = v as unknown[];
  if (length !== null && a.length !== length) fail(`${where} has ${a.length} values; expected ${length}${what}`);
  for (let i = 0; i < a.length; i++) {
    const x = a[i];
    if (typeof x !== 'number' || !Number.isFinite(x)) number(x, `${where}[${i}]`);
  }
  return a as number[];
}

function labelList(v: unknown, where: string): string[] {
  if (!Array.isArray(v) || v.length === 0) fail(`${where} must be a non-empty list of label names`);
  const a = v as unknown[];
  if (a.length > MAX_LABELS) fail(`${where} has ${a.length} labels; at most ${MAX_LABELS}`);
  a.forEach((s, i) => string(s, `${where}[${i}]`, MAX_LABEL_CHARS));
  const seen = new Set<unknown>();
  for (const s of a) {
    if (seen.has(s)) {
      const dup = a.find((x) => a.indexOf(x) !== a.lastIndexOf(x));
      fail(`${where} names ${JSON.stringify(dup)} twice`);
    }
    seen.add(s);
  }
  return [...(a as string[])];
}

function source(v: unknown): Take['source'] {
  const o = object(v, 'source');
  return {
    kind: choice(o.kind, 'source.kind', SOURCE_KINDS),
    label: string(o.label, 'source.label', MAX_NAME_CHARS, true),
    widthPx: integer(o.widthPx, 'source.widthPx', 0, MAX_IMAGE_PX),
    heightPx: integer(o.heightPx, 'source.heightPx', 0, MAX_IMAGE_PX),
  };
}

function character(v: unknown): Take['character'] {
  const o = object(v, 'character');
  return { kind: choice(o.kind, 'character.kind', CHARACTER_KINDS), id: string(o.id, 'character.id', 64) };
}

function recognizer(v: unknown): TakeRecognizerRef | null {
  if (v === null || v === undefined) return null;
  const o = object(v, 'recognizer');
  const blocks = o.blocks;
  if (!Array.isArray(blocks) || !blocks.every((b) => typeof b === 'string')) fail('recognizer.blocks must be a list of feature block names');
  return {
    setId: optionalId(o.setId, 'recognizer.setId'),
    modelId: optionalId(o.modelId, 'recognizer.modelId'),
    setName: o.setName === null || o.setName === undefined ? null : string(o.setName, 'recognizer.setName', MAX_NAME_CHARS, true),
    labels: labelList(o.labels, 'recognizer.labels'),
    blocks: [...(blocks as string[])],
  };
}

function video(v: unknown): Take['video'] {
  if (v === null || v === undefined) return null;
  const o = object(v, 'video');
  const mime = string(o.mime, 'video.mime', 100);
  if (!mime.startsWith('video/')) fail(`video.mime must be a video type (video/…), not ${JSON.stringify(mime)}`);
  return { mime, sizeBytes: integer(o.sizeBytes, 'video.sizeBytes') };
}

function headPose(v: unknown, where: string): TakeFrame['headPose'] {
  if (v === null || v === undefined) return null;
  const o = object(v, where);
  return {
    yawRad: number(o.yawRad, `${where}.yawRad`),
    pitchRad: number(o.pitchRad, `${where}.pitchRad`),
    rollRad: number(o.rollRad, `${where}.rollRad`),
    translationCm: numbers(o.translationCm, `${where}.translationCm`, 3) as unknown as [number, number, number],
  };
}

function rig(v: unknown, where: string): TakeRig | null {
  if (v === null || v === undefined) return null;
  const o = object(v, where);
  const out: Record<string, number | boolean> = {};
  for (const key of RIG_KEYS) {
    if (!(key in o)) fail(`${where}.${key} is missing`);
    out[key] = RIG_BOOLEANS.includes(key) ? boolean(o[key], `${where}.${key}`) : number(o[key], `${where}.${key}`);
  }
  const rigOut = out as unknown as TakeRig;
  // Absent in geometric mode (and in takes recorded before retargeting existed).
  return o.retarget === undefined ? rigOut : { ...rigOut, retarget: retarget(o.retarget, `${where}.retarget`) };
}

/** Stylised rigs have 12-30 controls; room for a user's character (server/take_format/schema.py MAX_RETARGET_CONTROLS). */
const MAX_RETARGET_CONTROLS = 64;

function retarget(v: unknown, where: string): NonNullable<TakeRig['retarget']> {
  const o = object(v, where);
  for (const key of ['characterId', 'mode', 'entry', 'label', 'labelSource', 'controls', 'expressionUsed']) if (!(key in o)) fail(`${where}.${key} is missing`);
  const controls = numbers(o.controls, `${where}.controls`, null);
  if (controls.length < 1 || controls.length > MAX_RETARGET_CONTROLS) fail(`${where}.controls has ${controls.length} values; expected 1 to ${MAX_RETARGET_CONTROLS}`);
  controls.forEach((c, i) => {
    if (c < 0 || c > 1) fail(`${where}.controls[${i}] is ${num(c)}; control values are in [0, 1]`);
  });
  return {
    characterId: string(o.characterId, `${where}.characterId`, MAX_LABEL_CHARS),
    mode: choice(o.mode, `${where}.mode`, ['perceptual', 'blend', 'regressed'] as const),
    entry: integer(o.entry, `${where}.entry`),
    label: choice(o.label, `${where}.label`, CANONICAL_LABELS),
    labelSource: choice(o.labelSource, `${where}.labelSource`, LABEL_SOURCES),
    controls: [...controls],
    expressionUsed: boolean(o.expressionUsed, `${where}.expressionUsed`),
  };
}

function features(v: unknown, where: string): TakeFrame['features'] {
  if (v === null || v === undefined) return null;
  const o = object(v, where);
  for (const name of Object.keys(o)) {
    if (!(TAKE_FEATURE_BLOCKS as readonly string[]).includes(name)) {
      fail(`${where} has an unknown block ${JSON.stringify(name)}; a take keeps only ${TAKE_FEATURE_BLOCKS.join(', ')}`);
    }
  }
  // Schema order, so a serialised take does not depend on the order the blocks were computed in.
  const out: Record<string, number[]> = {};
  for (const name of TAKE_FEATURE_BLOCKS) if (name in o) out[name] = numbers(o[name], `${where}.${name}`, blockSize(name));
  return out;
}

function canonical(v: unknown, where: string): TakeFrame['canonical'] {
  if (v === null || v === undefined) return null;
  const o = object(v, where);
  const label = choice(o.label, `${where}.label`, CANONICAL_LABELS);
  const probabilities = numbers(o.probabilities, `${where}.probabilities`, CANONICAL_LABELS.length);
  // Absent in takes recorded before the smoothed posterior was kept.
  if (o.posterior === undefined) return { label, probabilities };
  return { label, probabilities, posterior: numbers(o.posterior, `${where}.posterior`, CANONICAL_LABELS.length) };
}

/** Frame `i` checked and rebuilt in canonical key order; `labels` are the recognizer's (or null). */
export function validateFrame(v: unknown, i: number, labels: readonly string[] | null): TakeFrame {
  const where = `frame ${i}`;
  const o = object(v, where);
  for (const key of ['tMs', 'face']) if (!(key in o)) fail(`${where}: ${key} is missing`);
  const face = boolean(o.face, `${where}: face`);
  const arr = (key: string, length: number, what = '') => (o[key] === null || o[key] === undefined ? null : numbers(o[key], `${where}: ${key}`, length, what));
  const landmarks = arr('landmarks', LANDMARK_VALUES, ' (478 points × x, y, z)');
  if (!face && landmarks !== null) fail(`${where}: face is false but landmarks are given`);
  let posterior: number[] | null = null;
  if (o.posterior !== null && o.posterior !== undefined) {
    if (labels === null) fail(`${where}: posterior is given but the take has no recognizer`);
    posterior = numbers(o.posterior, `${where}: posterior`, labels!.length, ' (one per recognizer label)');
  }
  let label: string | null = null;
  if (o.label !== null && o.label !== undefined) {
    label = string(o.label, `${where}: label`, MAX_LABEL_CHARS);
    if (labels !== null && !labels.includes(label)) {
      fail(`${where}: label ${JSON.stringify(label)} is not one of the recognizer's labels (${labels.join(', ')})`);
    }
  }
  return {
    tMs: time(o.tMs, `${where}: tMs`),
    face,
    landmarks,
    blendshapes: arr('blendshapes', BLENDSHAPE_COUNT),
    rigBlendshapes: arr('rigBlendshapes', BLENDSHAPE_COUNT),
    matrix: arr('matrix', MATRIX_VALUES, ' (4×4)'),
    headPose: headPose(o.headPose, `${where}: headPose`),
    rig: rig(o.rig, `${where}: rig`),
    features: features(o.features, `${where}: features`),
    posterior,
    label,
    canonical: canonical(o.canonical, `${where}: canonical`),
  };
}

/**
 * A list of frames (a whole take's, or one chunk's) with strictly increasing tMs. `firstIndex`
 * numbers frames as in the whole take; `afterMs` is the last earlier frame's time; with neither the
 * first frame must be at 0 ms.
 */
export function validateFrames(v: unknown, labels: readonly string[] | null, firstIndex = 0, afterMs: number | null = null): TakeFrame[] {
  if (!Array.isArray(v)) fail(`frames must be a list, not ${typeName(v)}`);
  const a = v as unknown[];
  if (firstIndex + a.length > MAX_FRAMES) {
    fail(`the take would have ${firstIndex + a.length} frames; at most ${MAX_FRAMES} (two hours at 30 fps)`);
  }
  const out: TakeFrame[] = [];
  let previous = afterMs;
  for (let j = 0; j < a.length; j++) {
    const i = firstIndex + j;
    const frame = validateFrame(a[j], i, labels);
    const t = frame.tMs;
    if (previous === null && t !== 0) fail(`frame ${i}: tMs is ${num(t)}; the first frame must be at 0 ms`);
    if (previous !== null && !(t > previous)) {
      fail(`frame ${i}: tMs ${num(t)} is not after the previous frame's ${num(previous)}; times must increase`);
    }
    previous = t;
    out.push(frame);
  }
  return out;
}

/** The expression track: labels, then segments covering [0, durationMs] without gaps or overlaps. */
export function validateTrack(v: unknown, durationMs: number, where = 'track'): ExpressionTrack {
  const o = object(v, where);
  const labels = labelList(o.labels, `${where}.labels`);
  const origin = choice(o.origin, `${where}.origin`, TRACK_ORIGINS);
  const modelId = optionalId(o.modelId, `${where}.modelId`);
  if (!Array.isArray(o.segments) || o.segments.length === 0) fail(`${where}.segments must be a non-empty list`);
  const segments = o.segments as unknown[];
  if (segments.length > MAX_SEGMENTS) fail(`${where} has ${segments.length} segments; at most ${MAX_SEGMENTS}`);
  const out: TrackSegment[] = [];
  let end = 0;
  segments.forEach((raw, k) => {
    const sw = `${where} segment ${k}`;
    const s = object(raw, sw);
    const start = time(s.startMs, `${sw}.startMs`);
    const stop = time(s.endMs, `${sw}.endMs`);
    const label = string(s.label, `${sw}.label`, MAX_LABEL_CHARS);
    if (!labels.includes(label)) fail(`${sw}: label ${JSON.stringify(label)} is not in ${where}.labels (${labels.join(', ')})`);
    if (k === 0 && start !== 0) fail(`${where} starts at ${num(start)} ms; it must start at 0 ms`);
    if (k > 0 && start < end) fail(`${sw} starts at ${num(start)} ms, before segment ${k - 1} ends (${num(end)} ms): segments overlap`);
    if (k > 0 && start > end) fail(`${where} has a gap from ${num(end)} to ${num(start)} ms before segment ${k}`);
    if (!(stop > start)) fail(`${sw} ends at ${num(stop)} ms, not after its start (${num(start)} ms)`);
    end = stop;
    out.push({ startMs: start, endMs: stop, label });
  });
  if (end !== durationMs) fail(`${where} ends at ${num(end)} ms but the take lasts ${num(durationMs)} ms; it must cover the whole take`);
  return { labels, segments: out, origin, modelId };
}

/** format and schemaVersion: is this a take at all, and one this app can read? */
export function validateHeader(o: Obj): void {
  const fmt = o.format;
  if (fmt !== TAKE_FORMAT) {
    const said = fmt === undefined || fmt === null ? 'missing' : typeof fmt === 'string' ? JSON.stringify(fmt) : typeName(fmt);
    const hint = fmt === 'mimic.expression-set' ? ' (it is an expression-set export: use Import… in the Expressions panel)' : '';
    fail(`this is not a Mimic take (format field is ${said})${hint}`);
  }
  const version = o.schemaVersion;
  if (typeof version !== 'number' || !Number.isInteger(version)) fail(`schemaVersion must be a whole number, not ${typeName(version)}`);
  const ver = version as number;
  if (ver > TAKE_SCHEMA_VERSION) fail(`take schema version ${ver} is newer than this app (${TAKE_SCHEMA_VERSION}): update Mimic`);
  if (ver < 1) fail(`take schema version ${ver} is unknown (this app reads version ${TAKE_SCHEMA_VERSION})`);
}

/** Frames per second: finite and in (0, MAX_FPS]. */
export function validateFps(v: unknown, where = 'fps'): number {
  const fps = number(v, where);
  if (!(fps > 0 && fps <= MAX_FPS)) fail(`${where} is ${num(fps)}; it must be above 0 and at most ${MAX_FPS}`);
  return fps;
}

/** durationMs: after the last frame (the last frame lasts until the take ends), at most MAX_TAKE_MS. */
export function validateDuration(v: unknown, frames: readonly TakeFrame[], where = 'durationMs'): number {
  const duration = time(v, where);
  const last = frames.length ? frames[frames.length - 1].tMs : 0;
  if (!(duration > last)) fail(`${where} is ${num(duration)} but the last frame is at ${num(last)} ms; it must end after it`);
  return duration;
}

/** A parsed JSON value → the take in canonical shape (known keys, format.ts order); throws TakeFormatError. */
export function validateTake(json: unknown): Take {
  if (json === null || typeof json !== 'object' || Array.isArray(json)) {
    fail(`this is not a Mimic take (the file holds ${typeName(json)}, not an object)`);
  }
  const v = json as Obj;
  validateHeader(v);
  for (const key of ['name', 'createdAt', 'source', 'fps', 'durationMs', 'character', 'frames', 'track']) {
    if (!(key in v)) fail(`${key} is missing`);
  }
  const rec = recognizer(v.recognizer);
  const frames = validateFrames(v.frames, rec ? rec.labels : null);
  if (frames.length === 0) fail('the take has no frames: there is nothing to play');
  const durationMs = validateDuration(v.durationMs, frames);
  return {
    format: TAKE_FORMAT,
    schemaVersion: TAKE_SCHEMA_VERSION,
    id: optionalId(v.id, 'id'),
    name: takeName(v.name, 'name'),
    createdAt: string(v.createdAt, 'createdAt', 64),
    source: source(v.source),
    fps: validateFps(v.fps),
    durationMs,
    character: character(v.character),
    recognizer: rec,
    frames,
    track: validateTrack(v.track, durationMs),
    video: video(v.video),
  };
}

// --- canonical serialisation ------------------------------------------------------------------------

const TAKE_KEYS: readonly (keyof Take)[] = [
  'format', 'schemaVersion', 'id', 'name', 'createdAt', 'source', 'fps', 'durationMs', 'character',
  'recognizer', 'frames', 'track', 'video',
]; // prettier-ignore

/**
 * The take as text: canonical key order (format.ts), compact, one frame per line, a final newline.
 * The take is re-validated first, so what is written always imports back (and a take built in
 * memory with extra keys or another key order still serialises the same). Throws TakeFormatError.
 */
export function serializeTake(take: Take): string {
  const t = validateTake(take);
  const parts = TAKE_KEYS.map((key) => {
    const value = key === 'frames' ? `[${t.frames.map((f) => JSON.stringify(f)).join(',\n')}]` : JSON.stringify(t[key]);
    return `${JSON.stringify(key)}:${value}`;
  });
  return `{${parts.join(',\n')}}\n`;
}
