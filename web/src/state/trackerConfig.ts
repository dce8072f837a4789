/**
 * What the tracking worker is configured with, from the user's settings: the landmarker and its
 * models, face selection, the rig's smoothing, the built-in canonical network. The live session
 * and the clip analyser (uploaded examples) both configure their workers through this.
 */
import { DEFAULT_RIG_SETTINGS, type RigSettings } from '../rig/rig';
import { CANONICAL_MODELS, MEDIAPIPE_WASM_BASE, MODELS, ORT_WASM_BASE } from '../models/manifest';
import type { CanonicalModelInfo } from '../canonical/modelInfo';
import type { FeatureMode } from '../inference/frameResult';
import type { FaceSelection, TrackerConfig } from '../inference/protocol';
import { parseFeatureSchema } from '../inference/recognition';
import type { Settings } from './settings';

export function rigSettingsFrom(s: Settings): RigSettings {
  return {
    ...DEFAULT_RIG_SETTINGS,
    mirror: s.mirror,
    smoothingEnabled: s.smoothingEnabled,
    smoothing: { ...DEFAULT_RIG_SETTINGS.smoothing, minCutoffHz: s.minCutoffHz, beta: s.beta },
  };
}

/** The built-in network a choice names (user models are resolved by the live session through the server). */
function builtInCanonical(s: Settings): CanonicalModelInfo | null {
  return s.canonicalModel === 'face-expression' || s.canonicalModel === 'fer' ? CANONICAL_MODELS[s.canonicalModel] : null;
}

/** Whether a model document's feature schema reads the `cnn` block. */
export function modelReadsCnn(doc: unknown): boolean {
  const schema = doc && typeof doc === 'object' ? (doc as { featureSchema?: unknown }).featureSchema : undefined;
  if (typeof schema !== 'string' && typeof schema !== 'number') return false;
  try {
    return parseFeatureSchema(schema).includes('cnn');
  } catch {
    return false; // the worker refuses the model with the reason
  }
}

export function trackerConfigFrom(s: Settings, features: FeatureMode = 'off'): TrackerConfig {
  return {
    modelUrl: MODELS.faceLandmarker.url,
    wasmBaseUrl: MEDIAPIPE_WASM_BASE,
    delegate: s.delegate,
    maxFaces: s.maxFaces,
    faceSelection: s.faceSelection as FaceSelection,
    rig: rigSettingsFrom(s),
    features,
    canonical: builtInCanonical(s),
    ortWasmBaseUrl: ORT_WASM_BASE,
  };
}

