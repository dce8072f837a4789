/**
 * What the identity panel sets and the semantic face character reads: which identity (or the
 * blend of two), exaggeration, and whether the expression comes from the live face or from the
 * 52 blendweight sliders. One small observable store for the page (panels and the character are
 * created independently); no DOM, no React.
 */
import { blendIdentity, sampleIdentityCode, type Identity } from './identity';

export type DriveMode = 'live' | 'sliders';

/** The prior's mean, z_id = 0: the model's average face. */
export const MEAN_FACE = 'mean';

/** How many fixed samples the panel lists. */
export const SAMPLE_COUNT = 6;

export interface SemanticFaceControls {
  /** Identity A (`mean`, `sample:<n>` or `face:<id>`). */
  readonly identityA: string;
  /** Identity B for interpolation, or null. */
  readonly identityB: string | null;
  /** 0 = A, 1 = B. */
  readonly blend: number;
  readonly exaggeration: number;
  readonly drive: DriveMode;
  /** 52 blendweights for drive = 'sliders', MediaPipe order. */
  readonly weights: Float32Array;
  /** Identities encoded from recorded neutrals ("use my face"). */
  readonly recorded: readonly Identity[];
  /** Bumped for every random sample so each press gives a new face. */
  readonly randomSeeds: readonly number[];
}

export const INITIAL_CONTROLS: SemanticFaceControls = {
  identityA: 'sample:1',
  identityB: null,
  blend: 0,
  exaggeration: 1,
  drive: 'live',
  weights: new Float32Array(52),
  recorded: [],
  randomSeeds: [],
};

/** The code of one identity key for a model with nId entries; null for an unknown key. */
export function identityCode(c: SemanticFaceControls, key: string, nId: number): Float32Array | null {
  if (key === MEAN_FACE) return new Float32Array(nId);
  const m = /^sample:(\d+)$/.exec(key);
  if (m) return sampleIdentityCode(nId, Number(m[1]));
  const rec = c.recorded.find((r) => r.key === key);
  return rec && rec.zId.length === nId ? rec.zId : null;
}

/** The code the character decodes with: A, or A→B at `blend`, times exaggeration. */
export function effectiveIdentity(c: SemanticFaceControls, nId: number): Float32Array {
  const a = identityCode(c, c.identityA, nId) ?? new Float32Array(nId);
  const b = c.identityB ? identityCode(c, c.identityB, nId) : null;
  return blendIdentity(a, b, c.blend, c.exaggeration);
}

/** Every identity the pickers offer: the mean face, the fixed samples, random ones, recorded faces. */
export function identityOptions(c: SemanticFaceControls): { key: string; label: string }[] {
  const samples = Array.from({ length: SAMPLE_COUNT }, (_, i) => ({ key: `sample:${i + 1}`, label: `Sample ${i + 1}` }));
  const random = c.randomSeeds.map((s, i) => ({ key: `sample:${s}`, label: `Random ${i + 1}` }));
  return [{ key: MEAN_FACE, label: 'Mean face' }, ...samples, ...random, ...c.recorded.map((r) => ({ key: r.key, label: r.label }))];
}

export class ControlsStore {
  private value: SemanticFaceControls = INITIAL_CONTROLS;
  private readonly listeners = new Set<(c: SemanticFaceControls) => void>();

  get(): SemanticFaceControls {
    return this.value;
  }

  update(patch: Partial<SemanticFaceControls> | ((c: SemanticFaceControls) => Partial<SemanticFaceControls>)): void {
    const p = typeof patch === 'function' ? patch(this.value) : patch;
    this.value = { ...this.value, ...p };
    for (const l of this.listeners) l(this.value);
  }

  /** Hear every change (called once now); returns the unsubscribe. */
  subscribe(listener: (c: SemanticFaceControls) => void): () => void {
    this.listeners.add(listener);
    listener(this.value);
    return () => this.listeners.delete(listener);
  }
}

/** The page's one store. */
export const semanticFaceControls = new ControlsStore();
