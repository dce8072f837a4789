/**
 * The custom-expression recogniser as a pipeline stage: a trained model (JSON from the server) and
 * its per-session state; each frame's feature blocks → ensemble scores, HMM posterior, label.
 * Pure state-in/state-out; runs in the worker, in batch mode and in tests.
 */
import { concatBlocks, neededRegions, prepareHog, BLOCK_NAMES, FEATURE_SCHEMA_VERSION, type AppearanceNeeds, type BlockName, type FeatureBlocks, type FeatureMode } from '../features';
import { initialRecognizerState, parseExpressionModel, recognizeStep, type ExpressionModel, type RecognizerState } from '../classify';

/** A loaded model and which feature blocks, in which order, make its input vector. */
export interface LoadedRecognizer {
  readonly model: ExpressionModel;
  readonly blocks: readonly BlockName[];
  /** The worker must compute at least these features for the model. */
  readonly featureMode: Exclude<FeatureMode, 'off'>;
  /**
   * The crop regions the model reads (from its selection), for extractFeatures' `needs`; null when
   * it reads every value. Values outside them are never read, so computing them as 0 changes nothing.
   */
  readonly needs: AppearanceNeeds | null;
  /** The model reads the `cnn` block: the canonical network must run (face-api's, unpaused). */
  readonly readsCnn: boolean;
  readonly state: RecognizerState;
}

/** One frame's recognition, for renderers, the probability plot and takes. */
export interface RecognitionResult {
  readonly labels: readonly string[];
  /** Eq. 11 ensemble score per label. */
  readonly scores: Float64Array;
  /** HMM posterior per label (sums to 1). */
  readonly posterior: Float64Array;
  /** The smoothed, thresholded label ([0084]): neutral unless an expression clears its threshold. */
  readonly label: string;
}

/**
 * Parse "v1:eq5+mesh+blendshapes" (the feature schema the server writes into a model) into block
 * names. Throws with a message naming what is wrong.
 */
export function parseFeatureSchema(schema: string | number): BlockName[] {
  const m = /^v(\d+):([a-z0-9+]+)$/.exec(String(schema));
  if (!m) throw new Error(`model feature schema "${schema}" is not of the form v${FEATURE_SCHEMA_VERSION}:block+block`);
  if (Number(m[1]) !== FEATURE_SCHEMA_VERSION) {
    throw new Error(`the model was trained on feature schema v${m[1]}; this app computes v${FEATURE_SCHEMA_VERSION}: retrain the set`);
  }
  const names = m[2].split('+');
  for (const n of names) {
    if (!(BLOCK_NAMES as readonly string[]).includes(n)) throw new Error(`unknown feature block "${n}" in the model's schema`);
  }
  return names as BlockName[];
}

/** Validate and load a model document; throws ModelFormatError / Error with a readable message. */
export function loadRecognizer(json: unknown): LoadedRecognizer {
  const model = parseExpressionModel(json);
  const blocks = parseFeatureSchema(model.featureSchema);
  const featureMode = blocks.includes('hog') || blocks.includes('lbp') ? 'all' : 'geometry';
  const needs = featureMode === 'all' ? neededRegions(blocks, model.transform?.selected ?? null) : null;
  // Build HoG's lookup tables now rather than on the first frame (~15 ms once).
  if (needs === null ? blocks.includes('hog') : needs.hog === null || needs.hog.length > 0) prepareHog();
  return { model, blocks, featureMode, needs, readsCnn: blocks.includes('cnn'), state: initialRecognizerState(model) };
}

/** Start a new performance: trained weights back, HMM back to neutral. */
export function resetRecognizer(r: LoadedRecognizer): LoadedRecognizer {
  return { ...r, state: initialRecognizerState(r.model) };
}

let inputScratch: Float64Array = new Float64Array(0);

/**
 * One frame. Without features (no face, or extraction failed) nothing is decided and the state is
 * kept, so a dropped frame does not reset the smoothing.
 */
export function recognitionStep(r: LoadedRecognizer, features: FeatureBlocks | null): [LoadedRecognizer, RecognitionResult | null] {
  if (!features) return [r, null];
  // The embedding arrives from the canonical worker a few frames after a face appears: until then
  // nothing is decided and the state is kept, as for a frame without a face.
  if (r.readsCnn && !features.cnn) return [r, null];
  // The input vector is read during the step only: one buffer per thread, grown as needed.
  const x = concatBlocks(features, r.blocks, inputScratch);
  if (x.buffer !== inputScratch.buffer) inputScratch = x;
  if (x.length !== r.model.featureCount) {
    throw new Error(`the model expects ${r.model.featureCount} features, the frame has ${x.length}`);
  }
  const { state, output } = recognizeStep(r.model, r.state, x);
  return [{ ...r, state }, { labels: r.model.labels, scores: output.scores, posterior: output.posterior, label: output.label }];
}
