/**
 * User settings: one validated object, persisted in localStorage. Anything stored that does not
 * validate falls back to its default field by field, so a stale or hand-edited entry never breaks
 * the page.
 */
import { DEFAULT_ONE_EURO } from '../smoothing/oneEuro';
import type { Delegate, FaceSelection } from '../inference/protocol';
import { isCanonicalChoice, type CanonicalChoice } from '../canonical/choice';
import { isRetargetMode, type RetargetMode } from '../rig/retarget';

export interface Settings {
  readonly delegate: Delegate;
  readonly maxFaces: number;
  readonly faceSelection: FaceSelection;
  readonly mirror: boolean;
  readonly smoothingEnabled: boolean;
  readonly minCutoffHz: number;
  readonly beta: number;
  readonly showPoints: boolean;
  readonly showMesh: boolean;
  readonly showAxes: boolean;
  readonly cutoutId: string;
  readonly meshId: string;
  /** Preferred camera (deviceId) and capture size. */
  readonly cameraId: string | null;
  readonly resolution: string;
  /** "Tracking only": characters hidden, the landmarker alone runs (the benchmark's baseline). */
  readonly trackingOnly: boolean;
  /** Reopen the camera on page load: set after the camera was started, cleared by Stop. */
  readonly autoStartCamera: boolean;
  /**
   * The canonical-expression network: face-api's (default), fer's mini-Xception, a user-trained one
   * ('user:<id>', from the data folder) or 'off' (saves its few ms per frame).
   */
  readonly canonicalModel: CanonicalChoice;
  /** Retarget mode per mesh character id (seed 001); absent: geometric. */
  readonly retargetModes: Readonly<Record<string, RetargetMode>>;
}

export const DEFAULT_SETTINGS: Settings = {
  delegate: 'CPU',
  maxFaces: 2,
  faceSelection: 'largest',
  mirror: true,
  smoothingEnabled: true,
  minCutoffHz: DEFAULT_ONE_EURO.minCutoffHz,
  beta: DEFAULT_ONE_EURO.beta,
  showPoints: false,
  showMesh: true,
  showAxes: true,
  cutoutId: '',
  meshId: '',
  cameraId: null,
  resolution: '640x480',
  trackingOnly: false,
  autoStartCamera: false,
  canonicalModel: 'face-expression',
  retargetModes: {},
};

const STORAGE_KEY = 'mimic.settings.v1';

type Validator = (v: unknown) => boolean;
const isBool: Validator = (v) => typeof v === 'boolean';
const inRange = (lo: number, hi: number): Validator => (v) => typeof v === 'number' && Number.isFinite(v) && v >= lo && v <= hi;
const oneOf = (...xs: readonly unknown[]): Validator => (v) => xs.includes(v);
const isString: Validator = (v) => typeof v === 'string';

const VALIDATORS: { [K in keyof Settings]: Validator } = {
  delegate: oneOf('CPU', 'GPU'),
  maxFaces: (v) => inRange(1, 4)(v) && Number.isInteger(v),
  faceSelection: oneOf('largest', 'central', 'screenLeft', 'screenRight'),
  mirror: isBool,
  smoothingEnabled: isBool,
  minCutoffHz: inRange(0.01, 30),
  beta: inRange(0, 50),
  showPoints: isBool,
  showMesh: isBool,
  showAxes: isBool,
  cutoutId: isString,
  meshId: isString,
  cameraId: (v) => v === null || isString(v),
  resolution: oneOf('640x480', '1280x720', '1920x1080'),
  trackingOnly: isBool,
  autoStartCamera: isBool,
  canonicalModel: isCanonicalChoice,
  retargetModes: (v) => !!v && typeof v === 'object' && !Array.isArray(v) && Object.keys(v).length <= 64 && Object.values(v).every(isRetargetMode),
};

/** Merge untrusted input over the defaults, keeping only fields that validate. */
export function validateSettings(input: unknown): Settings {
  const out: Record<string, unknown> = { ...DEFAULT_SETTINGS };
  if (input && typeof input === 'object') {
    for (const key of Object.keys(VALIDATORS) as (keyof Settings)[]) {
      const v = (input as Record<string, unknown>)[key];
      if (v !== undefined && VALIDATORS[key](v)) out[key] = v;
    }
  }
  return out as unknown as Settings;
}

export function loadSettings(storage: Pick<Storage, 'getItem'> | undefined = globalThis.localStorage): Settings {
  try {
    const raw = storage?.getItem(STORAGE_KEY);
    return validateSettings(raw ? JSON.parse(raw) : null);
  } catch {
    return DEFAULT_SETTINGS;
  }
}

export function saveSettings(s: Settings, storage: Pick<Storage, 'setItem'> | undefined = globalThis.localStorage) {
  try {
    storage?.setItem(STORAGE_KEY, JSON.stringify(s));
  } catch {
    // Storage full or disabled (private mode): settings simply do not persist.
  }
}

export function parseResolution(r: string): { width: number; height: number } {
  const [w, h] = r.split('x').map(Number);
  return { width: w || 640, height: h || 480 };
}
