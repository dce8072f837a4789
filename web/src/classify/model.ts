/**
 * The trained expression model (written by `recognition/classify/model.py`) and its validating
 * loader. The file's shape is `ExpressionModelDocument` (api/schema.d.ts), generated from its one
 * description, recognition/classify/model_document.py; this loader checks it again (a file may come
 * from anywhere) together with what a schema cannot say (lengths that follow featureCount, one
 * ensemble per label).
 * Labels[0] is always the neutral state. Weights are the trained (initial) ensemble weights and are
 * renormalised to unit sum on load, as in Python.
 *
 * With `inputTransform` (region selection and PCA fitted at training time) a frame x of
 * featureCount values goes x → x[selectedIndices] (d_sel) → z = (· − mean) / std (standardisation
 * has d_sel entries) → p = components · (z − projection.mean) (k) → SVM margins w · p + b, w having
 * k entries (d_sel without a projection). A model without it is the original version 1.
 */

import { transitionMatrix, type HmmConfig } from './hmm';

/** `format` field of a model file. */
export const MODEL_FORMAT = 'mimic.expression-model';
/** The only model version this reader knows. */
export const MODEL_VERSION = 1;

/** The JSON is not a valid version-1 expression model; the message names the offending field. */
export class ModelFormatError extends Error {
  override name = 'ModelFormatError';
}

/** Selection + projection in front of the SVMs (see the header). Treat as immutable. */
export interface InputTransform {
  /** (d_sel) ascending indices into the raw feature vector, or null for all of them. */
  readonly selected: Int32Array | null;
  /** d_sel: the standardisation length. */
  readonly nSelected: number;
  /** (d_sel) subtracted from z before the projection, or null without one. */
  readonly projectionMean: Float64Array | null;
  /** Row-major (k × d_sel) components, or null without a projection. */
  readonly components: Float64Array | null;
  /** What the SVMs act on: k with a projection, else d_sel. */
  readonly nOutputs: number;
}

/**
 * A loaded model, ensembles of all labels stacked: SVM rows `svmStart[l]..svmStart[l + 1]` belong
 * to label l. Arrays are shared between sessions — treat them as immutable.
 */
export interface ExpressionModel {
  readonly labels: readonly string[];
  /** Opaque identifier of the feature extractor the model was trained on. */
  readonly featureSchema: string | number;
  /** Raw feature vector length d (what a caller passes per frame). */
  readonly featureCount: number;
  /** (d_sel) — d without a transform. */
  readonly mean: Float64Array;
  /** Per-feature std (> 0); z = (x − mean) / std. */
  readonly std: Float64Array;
  /** Null for a plain version-1 model: the SVMs act on z. */
  readonly transform: InputTransform | null;
  /** Length of each SVM's w: d, or transform.nOutputs. */
  readonly svmInputCount: number;
  /** Row-major (K × svmInputCount) SVM weights. */
  readonly svmW: Float64Array;
  readonly svmB: Float64Array;
  /** (L + 1) row offsets of each label's SVMs. */
  readonly svmStart: Int32Array;
  /** (K) label index of each SVM row. */
  readonly svmOwner: Int32Array;
  /** (K) trained weights; each label's block sums to 1. */
  readonly initialWeights: Float64Array;
  readonly hmm: HmmConfig;
  /** Row-major (L × L) transition matrix built from `hmm.params` at load time. */
  readonly transition: Float64Array;
  /** Eq. 12 decay per conflicting frame, in [0, 1). */
  readonly beta: number;
  readonly trainedWith: Readonly<Record<string, unknown>>;
}

function fail(msg: string): never {
  throw new ModelFormatError(msg);
}

function isObj(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

function obj(v: unknown, where: string): Record<string, unknown> {
  return isObj(v) ? v : fail(`${where} must be an object`);
}

function num(v: unknown, where: string): number {
  return typeof v === 'number' && Number.isFinite(v) ? v : fail(`${where} must be a finite number, got ${String(v)}`);
}

function parseSelection(v: unknown, d: number): Int32Array | null {
  const raw = obj(v, 'inputTransform').selectedIndices;
  if (raw == null) return null;
  if (!Array.isArray(raw) || raw.length === 0) fail('inputTransform.selectedIndices must be a non-empty array');
  const selected = new Int32Array(raw.length);
  let prev = -1;
  raw.forEach((x, i) => {
    if (typeof x !== 'number' || !Number.isInteger(x) || !(prev < x && x < d)) {
      fail(`inputTransform.selectedIndices[${i}] must be an integer in 0..${d - 1}, above the one before`);
    }
    selected[i] = x;
    prev = x;
  });
  return selected;
}

/** The transform, its selection already read (standardisation is checked in between, as in Python). */
function parseTransform(v: unknown, d: number, selected: Int32Array | null): InputTransform {
  const tj = obj(v, 'inputTransform');
  const nSelected = selected ? selected.length : d;
  let projectionMean: Float64Array | null = null;
  let components: Float64Array | null = null;
  let nOutputs = nSelected;
  if (tj.projection != null) {
    const pj = obj(tj.projection, 'inputTransform.projection');
    projectionMean = vec(pj.mean, nSelected, 'inputTransform.projection.mean');
    const rows = pj.components;
    if (!Array.isArray(rows) || rows.length === 0) fail('inputTransform.projection.components must be a non-empty array of rows');
    const comps = new Float64Array(rows.length * nSelected);
    rows.forEach((r, i) => vec(r, nSelected, `inputTransform.projection.components[${i}]`, comps, i * nSelected));
    components = comps;
    nOutputs = rows.length;
  }
  return { selected, nSelected, projectionMean, components, nOutputs };
}

function vec(v: unknown, length: number, where: string, out?: Float64Array, offset = 0): Float64Array {
  if (!Array.isArray(v) || v.length !== length) {
    fail(`${where} must be an array of ${length} numbers, got ${Array.isArray(v) ? `length ${v.length}` : typeof v}`);
  }
  const dst = out ?? new Float64Array(length);
  for (let i = 0; i < length; i++) dst[offset + i] = num(v[i], `${where}[${i}]`);
  return dst;
}

/** Validate and load a parsed model JSON. Throws ModelFormatError naming the bad field. */
export function parseExpressionModel(json: unknown): ExpressionModel {
  const root = obj(json, 'model');
  if (root.format !== MODEL_FORMAT) fail(`format must be '${MODEL_FORMAT}', got ${JSON.stringify(root.format)}`);
  if (root.version !== MODEL_VERSION) fail(`unsupported version ${JSON.stringify(root.version)} (this reader knows ${MODEL_VERSION})`);
  const labels = root.labels;
  if (
    !Array.isArray(labels) ||
    labels.length < 2 ||
    !labels.every((s) => typeof s === 'string' && s.length > 0) ||
    new Set(labels).size !== labels.length
  ) {
    fail('labels must be at least 2 distinct non-empty strings (neutral first)');
  }
  const labelList = labels as string[];
  const schema = root.featureSchema;
  if (typeof schema !== 'string' && !(typeof schema === 'number' && Number.isFinite(schema))) fail('featureSchema must be a string or number');
  const d = root.featureCount;
  if (typeof d !== 'number' || !Number.isInteger(d) || d < 1) fail(`featureCount must be a positive integer, got ${String(d)}`);
  // null counts as absent (a schema-validated document may carry "inputTransform": null)
  const hasTransform = root.inputTransform != null;
  const selected = hasTransform ? parseSelection(root.inputTransform, d) : null;
  const dSel = selected ? selected.length : d;
  const st = obj(root.standardisation, 'standardisation');
  const mean = vec(st.mean, dSel, 'standardisation.mean');
  const std = vec(st.std, dSel, 'standardisation.std');
  if (std.some((v) => v <= 0)) fail('standardisation.std must be > 0');
  const transform = hasTransform ? parseTransform(root.inputTransform, d, selected) : null;
  const dSvm = transform ? transform.nOutputs : d;

  const ens = obj(root.ensembles, 'ensembles');
  const blocks = labelList.map((label) => {
    const e = obj(ens[label], `ensembles['${label}']`);
    const svms = e.svms;
    if (!Array.isArray(svms) || svms.length === 0) fail(`ensembles['${label}'].svms must be a non-empty array`);
    return { label, e, svms: svms as unknown[] };
  });
  const k = blocks.reduce((acc, b) => acc + b.svms.length, 0);
  const svmW = new Float64Array(k * dSvm);
  const svmB = new Float64Array(k);
  const svmOwner = new Int32Array(k);
  const initialWeights = new Float64Array(k);
  const svmStart = new Int32Array(labelList.length + 1);
  let row = 0;
  blocks.forEach(({ label, e, svms }, li) => {
    svmStart[li] = row;
    svms.forEach((s, j) => {
      const where = `ensembles['${label}'].svms[${j}]`;
      const so = obj(s, where);
      vec(so.w, dSvm, `${where}.w`, svmW, (row + j) * dSvm);
      svmB[row + j] = num(so.b, `${where}.b`);
      svmOwner[row + j] = li;
    });
    const w = vec(e.weights, svms.length, `ensembles['${label}'].weights`);
    const sum = w.reduce((a, b) => a + b, 0);
    if (w.some((v) => v < 0) || !(sum > 0)) fail(`ensembles['${label}'].weights must be >= 0 with a positive sum`);
    for (let j = 0; j < w.length; j++) initialWeights[row + j] = w[j] / sum;
    row += svms.length;
  });
  svmStart[labelList.length] = row;

  const hmm = obj(root.hmm, 'hmm');
  const pj = obj(hmm.params, 'hmm.params');
  const params = {
    neutralStay: num(pj.neutralStay, 'hmm.params.neutralStay'),
    neutralLeave: num(pj.neutralLeave, 'hmm.params.neutralLeave'),
    expressionStay: num(pj.expressionStay, 'hmm.params.expressionStay'),
    expressionSwitch: num(pj.expressionSwitch, 'hmm.params.expressionSwitch'),
  };
  const thj = obj(hmm.thresholds, 'hmm.thresholds');
  const thresholds = new Float64Array(labelList.length);
  for (let i = 1; i < labelList.length; i++) thresholds[i] = num(thj[labelList[i]], `hmm.thresholds['${labelList[i]}']`);
  const temperature = num(hmm.temperature, 'hmm.temperature');
  if (temperature <= 0) fail('hmm.temperature must be > 0');
  const beta = num(root.beta, 'beta');
  if (!(beta >= 0 && beta < 1)) fail(`beta must be in [0, 1), got ${beta}`);
  let transition: Float64Array;
  try {
    transition = transitionMatrix(params, labelList.length);
  } catch (err) {
    fail(`hmm.params: ${(err as Error).message}`);
  }
  return {
    labels: labelList,
    featureSchema: schema as string | number,
    featureCount: d,
    mean,
    std,
    transform,
    svmInputCount: dSvm,
    svmW,
    svmB,
    svmStart,
    svmOwner,
    initialWeights,
    hmm: { params, thresholds, temperature },
    transition,
    beta,
    trainedWith: isObj(root.trainedWith) ? root.trainedWith : {},
  };
}
