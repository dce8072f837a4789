/**
 * A character's retarget pack (docs/formats/retarget-pack.md, written by
 * `python -m training.characters.ship`): its expression database reduced to what the per-frame
 * retrieval reads — each entry's expression distribution, relative geometry, rig controls and label.
 * Pure: the caller fetches the two files; this checks and unpacks them.
 */
import { CANONICAL_LABELS } from '../classify/canonicalLabels';

export const RETARGET_PACK_FORMAT = 'mimic.retarget-pack';
export const RETARGET_PACK_VERSION = 2;
/**
 * What a pack's expression distributions are: 'decision', each entry's shared-network posterior over
 * the seven canonical expressions, compared with the performer's expression as the app decides it
 * (FrameResult.expression); 'fc6', the seed's shared FC6 on both sides (the canonical worker's).
 */
export const EXPRESSION_FEATURES = ['decision', 'fc6'] as const;
export type ExpressionFeature = (typeof EXPRESSION_FEATURES)[number];
export const LABEL_SOURCES = ['construction', 'network', 'user'] as const;
export type LabelSource = (typeof LABEL_SOURCES)[number];

type Dtype = 'uint8' | 'uint16' | 'float32';
const ARRAYS: readonly { readonly name: string; readonly dtype: Dtype; readonly width: 'one' | 'feature' | 'geometry' | 'controls' }[] = [
  { name: 'index', dtype: 'uint16', width: 'one' },
  { name: 'expression', dtype: 'float32', width: 'feature' },
  { name: 'geometry', dtype: 'float32', width: 'geometry' },
  { name: 'controls', dtype: 'uint8', width: 'controls' },
  { name: 'label', dtype: 'uint8', width: 'one' },
  { name: 'labelSource', dtype: 'uint8', width: 'one' },
];
const BYTES: Record<Dtype, number> = { uint8: 1, uint16: 2, float32: 4 };

export interface RetargetPackMeta {
  readonly format: string;
  readonly version: number;
  readonly character: string;
  readonly displayName: string;
  readonly database: { readonly seed: number; readonly count: number; readonly planVersion: number; readonly key?: string };
  readonly controlNames: readonly string[];
  readonly eq5Names: readonly string[];
  readonly neutralEq5: readonly number[];
  /** Per eq. 5 measurement, its spread over the database (recognition.retrieval.metrics.geometry_scale): both sides are divided by it. */
  readonly geometryScale: readonly number[];
  readonly labels: readonly string[];
  readonly labelSources: readonly string[];
  readonly expressionFeature: ExpressionFeature;
  readonly alpha: number;
  readonly beta: number;
  readonly featureDim: number;
  readonly entries: number;
  readonly binary: { readonly file: string; readonly sha256?: string; readonly bytes: number; readonly arrays: readonly { name: string; dtype: string; shape: number[] }[] };
}

export interface RetargetPack {
  readonly meta: RetargetPackMeta;
  readonly count: number;
  readonly featureDim: number;
  readonly geometryDim: number;
  readonly controlCount: number;
  /** Database entry index of each pack entry. */
  readonly index: Uint16Array;
  /** count × featureDim: each entry's expression distribution (sums to 1). */
  readonly expression: Float32Array;
  /** count × geometryDim: eq. 5 relative to the character's neutral (not yet divided by geometryScale). */
  readonly geometry: Float32Array;
  /** count × controlCount: control value × 255. */
  readonly controls: Uint8Array;
  /** CANONICAL_LABELS index of each entry's label. */
  readonly label: Uint8Array;
  readonly labelSource: Uint8Array;
}

export class RetargetPackError extends Error {}

const isNumberArray = (v: unknown, n?: number): v is number[] => Array.isArray(v) && (n === undefined || v.length === n) && v.every((x) => typeof x === 'number' && Number.isFinite(x));

/** The pack's JSON, checked; throws RetargetPackError saying what is wrong and how to remake it. */
export function checkPackMeta(json: unknown, controlNames?: readonly string[]): RetargetPackMeta {
  const again = 'rebuild it with python -m training.characters.ship';
  const m = json as Partial<RetargetPackMeta> | null;
  if (!m || typeof m !== 'object') throw new RetargetPackError(`a retarget pack is a JSON object; ${again}`);
  if (m.format !== RETARGET_PACK_FORMAT) throw new RetargetPackError(`not a retarget pack (format ${JSON.stringify(m.format)})`);
  if (m.version !== RETARGET_PACK_VERSION) throw new RetargetPackError(`retarget pack version ${m.version}; this app reads version ${RETARGET_PACK_VERSION}: ${again}`);
  const who = `the retarget pack of ${JSON.stringify(m.character)}`;
  if (!Array.isArray(m.labels) || m.labels.join() !== CANONICAL_LABELS.join()) throw new RetargetPackError(`${who} has labels ${JSON.stringify(m.labels)}, not the canonical seven in the app's order; ${again}`);
  if (!Array.isArray(m.controlNames) || !m.controlNames.length) throw new RetargetPackError(`${who} names no controls; ${again}`);
  if (controlNames && m.controlNames.join() !== controlNames.join()) throw new RetargetPackError(`${who} was made for other controls than the character has now (its rig changed): ${again}`);
  if (!Array.isArray(m.eq5Names) || !isNumberArray(m.neutralEq5, m.eq5Names.length)) throw new RetargetPackError(`${who}: neutralEq5 does not match eq5Names; ${again}`);
  if (!isNumberArray(m.geometryScale, m.eq5Names.length) || m.geometryScale.some((v) => !(v > 0))) throw new RetargetPackError(`${who}: geometryScale must give a positive spread per eq. 5 measurement; ${again}`);
  if (!(typeof m.alpha === 'number' && typeof m.beta === 'number' && m.alpha >= 0 && m.beta >= 0 && m.alpha + m.beta > 0)) throw new RetargetPackError(`${who}: α and β must be non-negative and not both 0`);
  if (!(Number.isInteger(m.entries) && m.entries! > 0 && Number.isInteger(m.featureDim) && m.featureDim! > 0)) throw new RetargetPackError(`${who}: entries and featureDim must be positive whole numbers`);
  if (!(EXPRESSION_FEATURES as readonly unknown[]).includes(m.expressionFeature)) throw new RetargetPackError(`${who}: expressionFeature ${JSON.stringify(m.expressionFeature)} is not one of ${EXPRESSION_FEATURES.join(', ')}; ${again}`);
  if (m.expressionFeature === 'decision' && m.featureDim !== CANONICAL_LABELS.length) throw new RetargetPackError(`${who}: a 'decision' pack holds one value per canonical expression (${CANONICAL_LABELS.length}), not ${m.featureDim}; ${again}`);
  if (!m.binary || typeof m.binary.bytes !== 'number' || !Array.isArray(m.binary.arrays)) throw new RetargetPackError(`${who} describes no binary; ${again}`);
  return m as RetargetPackMeta;
}

/** Unpack the binary the meta describes (arrays back to back, each 4-byte aligned, little-endian). */
export function parseRetargetPack(metaJson: unknown, binary: ArrayBuffer, controlNames?: readonly string[]): RetargetPack {
  const meta = checkPackMeta(metaJson, controlNames);
  const n = meta.entries;
  const widths = { one: 1, feature: meta.featureDim, geometry: meta.eq5Names.length, controls: meta.controlNames.length };
  const who = `the retarget pack of ${meta.character}`;
  if (binary.byteLength !== meta.binary.bytes) throw new RetargetPackError(`${who}: ${meta.binary.file} has ${binary.byteLength} bytes, its JSON says ${meta.binary.bytes} (a partial copy?): run npm run setup again`);
  const out: Record<string, Uint8Array | Uint16Array | Float32Array> = {};
  let offset = 0;
  ARRAYS.forEach((want, k) => {
    const desc = meta.binary.arrays[k];
    const width = widths[want.width];
    const shape = want.width === 'one' ? [n] : [n, width];
    if (!desc || desc.name !== want.name || desc.dtype !== want.dtype || desc.shape.join() !== shape.join()) {
      throw new RetargetPackError(`${who}: array ${k} is ${JSON.stringify(desc)}, expected ${want.name} ${want.dtype} [${shape.join(', ')}]`);
    }
    const length = n * width;
    const bytes = length * BYTES[want.dtype];
    if (offset + bytes > binary.byteLength) throw new RetargetPackError(`${who}: the binary ends inside ${want.name}`);
    // Copies, so the typed arrays are aligned whatever the buffer's layout.
    const slice = binary.slice(offset, offset + bytes);
    out[want.name] = want.dtype === 'float32' ? new Float32Array(slice) : want.dtype === 'uint16' ? new Uint16Array(slice) : new Uint8Array(slice);
    offset += Math.ceil(bytes / 4) * 4;
  });
  const label = out.label as Uint8Array;
  const source = out.labelSource as Uint8Array;
  for (let i = 0; i < n; i++) {
    if (label[i] >= CANONICAL_LABELS.length || source[i] >= LABEL_SOURCES.length) throw new RetargetPackError(`${who}: entry ${i} has label ${label[i]} / source ${source[i]} out of range`);
  }
  for (const v of out.geometry as Float32Array) if (!Number.isFinite(v)) throw new RetargetPackError(`${who}: a geometry value is not finite`);
  return {
    meta,
    count: n,
    featureDim: meta.featureDim,
    geometryDim: widths.geometry,
    controlCount: widths.controls,
    index: out.index as Uint16Array,
    expression: out.expression as Float32Array,
    geometry: out.geometry as Float32Array,
    controls: out.controls as Uint8Array,
    label,
    labelSource: source,
  };
}

async function fetchOk(url: string, what: string, missing: string): Promise<Response> {
  let res: Response;
  try {
    // no-cache: a re-shipped pack is picked up at once (an unchanged one costs a 304).
    res = await fetch(url, { cache: 'no-cache' });
  } catch (err) {
    throw new Error(`${what} could not be fetched from ${url} (${err instanceof Error ? err.message : String(err)}); is the Mimic server running?`);
  }
  if (res.status === 404) throw new Error(missing);
  if (!res.ok) throw new Error(`${what} could not be fetched from ${url}: ${res.status} ${res.statusText}`);
  return res;
}

/**
 * Fetch and unpack `character`'s pack from where the app serves it, checked against the rig's
 * `controlNames` when given; throws an Error whose message says what to do. `name` is how the
 * messages call the character.
 */
export async function fetchRetargetPack(baseUrl: string, character: string, controlNames?: readonly string[], name = character): Promise<RetargetPack> {
  const urls = packUrls(baseUrl, character);
  const what = `${name}'s retarget pack`;
  const missing = `${name} has no retarget pack at ${urls.meta}: make it with python -m training.characters.ship, then npm run setup copies it into the app`;
  const [metaRes, binRes] = await Promise.all([fetchOk(urls.meta, what, missing), fetchOk(urls.binary, what, missing)]);
  let meta: unknown;
  try {
    meta = await metaRes.json();
  } catch {
    throw new Error(`${urls.meta} is not JSON (a partial copy?): run npm run setup again`);
  }
  return parseRetargetPack(meta, await binRes.arrayBuffer(), controlNames);
}

/** Where the app serves a character's pack (setup copies models/characters/ there). */
export function packUrls(baseUrl: string, character: string): { meta: string; binary: string } {
  const base = baseUrl.endsWith('/') ? baseUrl : `${baseUrl}/`;
  return { meta: `${base}models/characters/${character}.pack.json`, binary: `${base}models/characters/${character}.pack.bin` };
}
