/**
 * The linear blendshape baseline (port of training/vae/linear.py `LinearBlendshapeModel.predict`):
 * mesh = neutral + Σ_k b_k · Δ_k, one delta shape per blendweight, `_neutral` (index 0) ignored.
 * The deltas ship as linear.bin next to vae.json: little-endian float32, 52 × (468 × 3) cm,
 * blendshape-major (the layout vae.json's `linear` entry names). The demos put it beside the VAE.
 */

/** Blendweights the baseline has a delta for (MediaPipe's 52, `_neutral` first). */
export const LINEAR_WEIGHT_COUNT = 52;
/** `_neutral` is a detector score, not a shape (training/vae/topology.py NEUTRAL_INDEX). */
export const NEUTRAL_INDEX = 0;

export interface LinearBaseline {
  /** 52 × (nVertices × 3) centimetres, blendshape-major. */
  readonly deltas: Float32Array;
  readonly nVertices: number;
}

/** Read linear.bin; throws naming the size it expected when the file does not fit the model. */
export function parseLinearBaseline(bytes: ArrayBuffer | Uint8Array, nVertices: number, source = 'linear.bin'): LinearBaseline {
  const buf = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  const want = LINEAR_WEIGHT_COUNT * nVertices * 3 * 4;
  if (buf.byteLength !== want) {
    throw new Error(`${source} has ${buf.byteLength} bytes; a linear baseline for ${nVertices} vertices has ${want} (52 × ${nVertices} × 3 float32): re-export the face model`);
  }
  // Copy: the view must be 4-byte aligned and little-endian whatever the platform.
  const deltas = new Float32Array(LINEAR_WEIGHT_COUNT * nVertices * 3);
  const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  for (let i = 0; i < deltas.length; i++) deltas[i] = view.getFloat32(4 * i, true);
  for (let i = 0; i < deltas.length; i++) {
    if (!Number.isFinite(deltas[i])) throw new Error(`${source}: value ${i} is not a finite number; re-export the face model`);
  }
  return { deltas, nVertices };
}

/** neutral (nVertices × 3) + Σ weights[k] · Δ_k → `out` (may be the same array as neutral). */
export function linearDecode(model: LinearBaseline, neutral: ArrayLike<number>, weights: ArrayLike<number>, out = new Float32Array(model.nVertices * 3)): Float32Array {
  const n3 = model.nVertices * 3;
  if (neutral.length !== n3) throw new Error(`linearDecode: neutral has ${neutral.length} numbers, expected ${n3}`);
  if (weights.length !== LINEAR_WEIGHT_COUNT) throw new Error(`linearDecode: ${weights.length} blendweights, expected ${LINEAR_WEIGHT_COUNT}`);
  if (out !== neutral) for (let i = 0; i < n3; i++) out[i] = neutral[i];
  const d = model.deltas;
  for (let k = 0; k < LINEAR_WEIGHT_COUNT; k++) {
    const w = weights[k];
    if (k === NEUTRAL_INDEX || w === 0) continue;
    const base = k * n3;
    for (let i = 0; i < n3; i++) out[i] += w * d[base + i];
  }
  return out;
}
