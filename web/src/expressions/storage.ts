/**
 * What the browser remembers about custom expressions between visits: the last set used, each
 * set's artwork bindings and each model's tuning. Recordings and models themselves live on the
 * server; this is only the performer's choices. Malformed stored data is ignored, never fatal.
 */
import type { ExpressionBindings } from '../characters/expressionBindings';
import { SWAP_SLOTS } from '../characters/types';
import { validateTuning, type ModelTuning } from './tuning';

const KEY = 'mimic.expressions.v1';

export interface ExpressionPrefs {
  readonly lastSetId: number | null;
  /** setId → label → slot → artwork id. */
  readonly bindings: Readonly<Record<string, ExpressionBindings>>;
  /** modelId → tuning. */
  readonly tuning: Readonly<Record<string, ModelTuning>>;
}

export const EMPTY_PREFS: ExpressionPrefs = { lastSetId: null, bindings: {}, tuning: {} };

function validateBindings(input: unknown): ExpressionBindings {
  const out: Record<string, Record<string, string | null>> = {};
  if (!input || typeof input !== 'object') return out;
  for (const [label, binding] of Object.entries(input as Record<string, unknown>)) {
    if (!binding || typeof binding !== 'object') continue;
    const b: Record<string, string | null> = {};
    for (const slot of SWAP_SLOTS) {
      const v = (binding as Record<string, unknown>)[slot];
      if (typeof v === 'string' || v === null) b[slot] = v;
    }
    out[label] = b;
  }
  return out;
}

export function validatePrefs(input: unknown): ExpressionPrefs {
  if (!input || typeof input !== 'object') return EMPTY_PREFS;
  const o = input as Record<string, unknown>;
  const lastSetId = typeof o.lastSetId === 'number' && Number.isInteger(o.lastSetId) && o.lastSetId > 0 ? o.lastSetId : null;
  const bindings: Record<string, ExpressionBindings> = {};
  if (o.bindings && typeof o.bindings === 'object') {
    for (const [k, v] of Object.entries(o.bindings as Record<string, unknown>)) bindings[k] = validateBindings(v);
  }
  const tuning: Record<string, ModelTuning> = {};
  if (o.tuning && typeof o.tuning === 'object') {
    for (const [k, v] of Object.entries(o.tuning as Record<string, unknown>)) tuning[k] = validateTuning(v);
  }
  return { lastSetId, bindings, tuning };
}

export function loadPrefs(storage: Pick<Storage, 'getItem'> | undefined = globalThis.localStorage): ExpressionPrefs {
  try {
    const raw = storage?.getItem(KEY);
    return raw ? validatePrefs(JSON.parse(raw)) : EMPTY_PREFS;
  } catch {
    return EMPTY_PREFS;
  }
}

export function savePrefs(p: ExpressionPrefs, storage: Pick<Storage, 'setItem'> | undefined = globalThis.localStorage) {
  try {
    storage?.setItem(KEY, JSON.stringify(p));
  } catch {
    // Storage full or disabled: the choices last for this visit only.
  }
}
