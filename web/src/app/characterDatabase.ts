/**
 * The expression-database page (`npm run characters:db`, scripts/lib/characterDatabase.mjs):
 * plans a character's entries (characters/database/plan.ts), renders each — a stylised mesh
 * character with three.js (DatabaseRenderer), a controllable cutout from its SVG
 * (CutoutDatabaseRenderer) — and cuts the face crop the human expression network reads — face-api's
 * 112 px padded box (canonical/faceBox.ts cropPlacement) around the character's face box
 * (characters/database/faceBox.ts) — so human and character images are framed alike. Each entry
 * also carries its landmarks and the eq. 5 measurements the retrieval's geometric term compares.
 */
import { faceExpressionInfo } from '../canonical/modelInfo';
import { cropPlacement } from '../canonical/faceBox';
import { loadCanonicalFaceMesh } from '../characters/mesh/canonicalMesh';
import { boxAsLandmarks, characterFaceBox, humanFrameMargins, type FrameMargins } from '../characters/database/faceBox';
import { DATABASE_FORMAT, DATABASE_VERSION, planDatabase, type DatabaseEntryPlan } from '../characters/database/plan';
import { DATABASE_RENDER_PX, DatabaseRenderer } from '../characters/mesh/stylised/databaseRenderer';
import { STYLISED_LANDMARK_INDICES } from '../characters/mesh/stylised/landmarks';
import { STYLISED_DESIGNS } from '../characters/mesh/stylised/stylisedCharacter';
import { buildHeadData } from '../characters/mesh/stylised/stylisedGeometry';
import { applyRigMapping, compileRigMapping, type StylisedRig } from '../characters/mesh/stylised/rig';
import { regressedFrame, retargetSequence, type EvalCharacter, type EvalFrame, type EvalSequence } from '../characters/mesh/stylised/retargetEval';
import { createRetriever, type RetargetMode } from '../rig/retarget';
import { fetchRetargetPack } from '../rig/retargetPack';
import { fetchRigRegressor } from '../rig/regressorFetch';
import { CHARACTER_PACKS_BASE } from '../models/manifest';
import { CONTROLLABLE_CUTOUTS } from '../characters/cutout';
import { CutoutDatabaseRenderer, DATABASE_CUTOUT_IDS, cutoutRenderSize } from '../characters/cutout/continuous/databaseRenderer';
import type { StylisedDesign } from '../characters/mesh/stylised/design';
import { EQ5_NAMES, geometricEq5 } from '../features/geometry';
import { MIN_LANDMARKS } from '../features/landmarks';
import { normalizeFace, type NormalizedPoint } from '../features/normalize';

const CROP = faceExpressionInfo('');

export interface RenderedEntry {
  /** x y per landmark (STYLISED_LANDMARK_INDICES order), render px. */
  readonly landmarks: number[];
  /** The same points in the crop's px. */
  readonly cropLandmarks: number[];
  /** features/geometry.ts EQ5_NAMES, crop px of the aligned frame; null when the eyes are degenerate. */
  readonly eq5: number[] | null;
  /** The crop, PNG, base64. */
  readonly png: string;
}

const round2 = (v: number) => Math.round(v * 100) / 100;

function designOf(id: string): StylisedDesign {
  const d = STYLISED_DESIGNS.find((x) => x.rig.id === id);
  if (!d) throw new Error(`no stylised mesh character "${id}"`);
  return d;
}

/** Every character with a database: the stylised mesh characters, then the controllable cutouts. */
const CHARACTERS: readonly { readonly id: string; readonly kind: 'mesh' | 'cutout'; readonly rig: StylisedRig }[] = [
  ...STYLISED_DESIGNS.map((d) => ({ id: d.rig.id, kind: 'mesh' as const, rig: d.rig as StylisedRig })),
  ...CONTROLLABLE_CUTOUTS.filter((c) => DATABASE_CUTOUT_IDS.includes(c.id)).map((c) => ({ id: c.id, kind: 'cutout' as const, rig: c.rig })),
];

function characterOf(id: string) {
  const c = CHARACTERS.find((x) => x.id === id);
  if (!c) throw new Error(`no stylised character "${id}"; expected one of ${CHARACTERS.map((x) => x.id).join(', ')}`);
  return c;
}

let margins: Promise<FrameMargins> | null = null;
const frameMargins = () => (margins ??= loadCanonicalFaceMesh().then((m) => humanFrameMargins(m.positionsCm)));

/** What the page needs of either kind's renderer. */
interface EntryRenderer {
  readonly widthPx: number;
  readonly heightPx: number;
  readonly canvas: OffscreenCanvas;
  render(entry: Pick<DatabaseEntryPlan, 'controls' | 'head' | 'gaze' | 'camera'>): Float32Array | Promise<Float32Array>;
  dispose(): void;
}

function meshRenderer(id: string): EntryRenderer {
  const design = designOf(id);
  const r = new DatabaseRenderer(design, buildHeadData(design));
  return { widthPx: r.sizePx, heightPx: r.sizePx, canvas: r.canvas, render: (e) => r.render(e), dispose: () => r.dispose() };
}

let current: { id: string; renderer: EntryRenderer } | null = null;
function rendererFor(id: string): EntryRenderer {
  if (current?.id !== id) {
    // One renderer at a time: browsers cap live WebGL contexts.
    current?.renderer.dispose();
    current = null;
    const renderer = characterOf(id).kind === 'mesh' ? meshRenderer(id) : new CutoutDatabaseRenderer(id);
    current = { id, renderer };
  }
  return current.renderer;
}

const cropCanvas = new OffscreenCanvas(CROP.size, CROP.size);
const cropCtx = cropCanvas.getContext('2d', { willReadFrequently: true })!;

async function base64Png(canvas: OffscreenCanvas): Promise<string> {
  const bytes = new Uint8Array(await (await canvas.convertToBlob({ type: 'image/png' })).arrayBuffer());
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

/** eq. 5 of a character's landmarks, through the very normalisation a human face goes through. */
function eq5Of(landmarksPx: Float32Array, widthPx: number, heightPx: number): number[] | null {
  const points: NormalizedPoint[] = Array.from({ length: MIN_LANDMARKS }, () => ({ x: 0, y: 0, z: 0 }));
  STYLISED_LANDMARK_INDICES.forEach((mp, k) => {
    points[mp] = { x: landmarksPx[2 * k] / widthPx, y: landmarksPx[2 * k + 1] / heightPx, z: 0 };
  });
  const frame = normalizeFace(points, widthPx, heightPx);
  return frame.ok ? Array.from(geometricEq5(frame.landmarksCropPx), (v) => Math.round(v * 1e4) / 1e4) : null;
}

async function renderEntry(id: string, entry: Pick<DatabaseEntryPlan, 'controls' | 'head' | 'gaze' | 'camera'>): Promise<RenderedEntry> {
  const r = rendererFor(id);
  const lm = await r.render(entry);
  const box = characterFaceBox(lm, await frameMargins());
  const p = cropPlacement(boxAsLandmarks(box, r.widthPx, r.heightPx), r.widthPx, r.heightPx, CROP.size);
  if (!p) throw new Error(`${id}: entry's face box is empty`);
  // face-api's padToSquare pads with black.
  cropCtx.fillStyle = '#000';
  cropCtx.fillRect(0, 0, CROP.size, CROP.size);
  cropCtx.imageSmoothingQuality = 'high';
  cropCtx.drawImage(r.canvas, p.sx, p.sy, p.sw, p.sh, p.dx, p.dy, p.dw, p.dh);
  const kx = p.dw / p.sw;
  const ky = p.dh / p.sh;
  const cropLandmarks: number[] = [];
  for (let k = 0; k < lm.length; k += 2) cropLandmarks.push(round2(p.dx + (lm[k] - p.sx) * kx), round2(p.dy + (lm[k + 1] - p.sy) * ky));
  return { landmarks: Array.from(lm, round2), cropLandmarks, eq5: eq5Of(lm, r.widthPx, r.heightPx), png: await base64Png(cropCanvas) };
}

const REST: Pick<DatabaseEntryPlan, 'head' | 'gaze' | 'camera'> = { head: { pitchRad: 0, yawRad: 0, rollRad: 0 }, gaze: { x: 0, y: 0 }, camera: { panX: 0, panY: 0, zoom: 1 } };

export interface CharacterDatabasePage {
  ready: boolean;
  characters(): { id: string; kind: 'mesh' | 'cutout'; displayName: string; controlNames: readonly string[]; landmarkIndices: readonly number[]; eq5Names: readonly string[] }[];
  /** Everything a database depends on, as one JSON text: its hash names the cache. */
  describe(id: string): Promise<string>;
  plan(id: string, seed: number, count: number): DatabaseEntryPlan[];
  render(id: string, entries: readonly DatabaseEntryPlan[]): Promise<RenderedEntry[]>;
  /** The character at rest, head straight, camera centred: the neutral the geometry is measured from. */
  neutral(id: string): Promise<RenderedEntry>;
  /**
   * Today's geometric retargeting of performer frames (blendshape scores by name), rendered at
   * rest like neutral(): what `npm run eval:retarget` compares perceptual retrieval against.
   */
  geometric(id: string, blendshapes: readonly Readonly<Record<string, number>>[]): Promise<RenderedEntry[]>;
  /**
   * Performer frames retargeted in regressed mode (seed 002), unsmoothed, rendered at rest: null
   * when the character has no rig regressor. `neutral` is the performer's neutral eq. 5.
   */
  regressed(id: string, neutral: readonly number[], frames: readonly EvalFrame[]): Promise<RenderedEntry[] | null>;
  /** A recording frame by frame in a retarget mode, as the live character shows it (controls and decided keys). */
  retargetSequence(id: string, mode: RetargetMode, neutral: readonly number[], frames: readonly EvalFrame[]): Promise<EvalSequence>;
}

/** Packs and regressors as the app serves them (a mesh character with a pack only). */
const evalCharacters = new Map<string, Promise<EvalCharacter>>();
function evalCharacter(id: string): Promise<EvalCharacter> {
  let p = evalCharacters.get(id);
  if (!p) {
    const rig = characterOf(id).rig;
    p = fetchRetargetPack(CHARACTER_PACKS_BASE, id, rig.controlNames).then(async (pack) => ({
      rig: rig as EvalCharacter['rig'],
      retriever: createRetriever(pack),
      regressor: await fetchRigRegressor(CHARACTER_PACKS_BASE, id, rig.controlNames, pack.meta.binary.sha256),
    }));
    evalCharacters.set(id, p);
  }
  return p;
}

const page: CharacterDatabasePage = {
  ready: false,
  characters: () => CHARACTERS.map((c) => ({ id: c.id, kind: c.kind, displayName: c.rig.displayName, controlNames: c.rig.controlNames, landmarkIndices: STYLISED_LANDMARK_INDICES, eq5Names: EQ5_NAMES })),
  describe: async (id) => {
    const c = characterOf(id);
    // The cutout's artwork and deformation are code in the built page, which the cache key holds too.
    const made = c.kind === 'mesh' ? { design: designOf(id), render: { width: DATABASE_RENDER_PX, height: DATABASE_RENDER_PX } } : { rig: c.rig, render: cutoutRenderSize(id) };
    return JSON.stringify({ format: DATABASE_FORMAT, version: DATABASE_VERSION, kind: c.kind, crop: { size: CROP.size, kind: CROP.crop }, margins: await frameMargins(), ...made });
  },
  plan: (id, seed, count) => planDatabase(characterOf(id).rig, { seed, count }),
  render: async (id, entries) => {
    const out: RenderedEntry[] = [];
    for (const e of entries) out.push(await renderEntry(id, e));
    return out;
  },
  neutral: (id) => renderEntry(id, { ...REST, controls: new Array<number>(characterOf(id).rig.controlNames.length).fill(0) }),
  geometric: async (id, blendshapes) => {
    // The app's default: the character mirrors the performer.
    const mapping = compileRigMapping(characterOf(id).rig);
    const controls = new Float32Array(mapping.controlCount);
    const out: RenderedEntry[] = [];
    for (const bs of blendshapes) out.push(await renderEntry(id, { ...REST, controls: Array.from(applyRigMapping(mapping, bs, controls)) }));
    return out;
  },
  regressed: async (id, neutral, frames) => {
    const c = await evalCharacter(id);
    if (!c.regressor) return null;
    const out: RenderedEntry[] = [];
    for (const f of frames) {
      const controls = regressedFrame(c, neutral, f);
      if (!controls) throw new Error(`${id}: regressed mode gave no pose for a frame at ${f.timestampMs} ms`);
      out.push(await renderEntry(id, { ...REST, controls }));
    }
    return out;
  },
  retargetSequence: async (id, mode, neutral, frames) => retargetSequence(await evalCharacter(id), mode, neutral, frames),
};

declare global {
  interface Window {
    characterDb: CharacterDatabasePage;
  }
}
window.characterDb = page;
frameMargins().then(
  () => {
    page.ready = true;
    document.getElementById('status')!.textContent = 'Mimic expression database: ready.';
  },
  (e: unknown) => {
    document.getElementById('status')!.textContent = `Mimic expression database: ${String(e)}`;
  },
);
