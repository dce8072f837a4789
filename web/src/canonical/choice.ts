/**
 * The canonical network the settings choose: a built-in one ('face-expression', 'fer'), none
 * ('off'), or a user-trained one ('user:<id>', listed by GET /api/canonical-models). Resolving a
 * choice never throws: a model that cannot be used gives a message for the canonical panel and no
 * network, and the rest of the app keeps running.
 */
import type { CanonicalModelList } from '../api/client';
import { userModelInfo, type CanonicalModelInfo } from './modelInfo';

export type CanonicalChoice = 'face-expression' | 'fer' | 'off' | `user:${string}`;

const USER = /^user:[A-Za-z0-9][A-Za-z0-9._-]{0,63}$/;

/** Whether a stored value is a choice (settings validation). */
export function isCanonicalChoice(v: unknown): v is CanonicalChoice {
  return v === 'face-expression' || v === 'fer' || v === 'off' || (typeof v === 'string' && USER.test(v));
}

export interface ResolvedCanonical {
  readonly info: CanonicalModelInfo | null;
  /** Why the chosen network is not running (shown in the canonical panel), or null. */
  readonly error: string | null;
}

/**
 * The network for a choice.
 * @param builtIn the built-in networks by id (models/manifest.ts CANONICAL_MODELS).
 * @param listUser the server's listing (only called for a user model).
 */
export async function resolveCanonical(
  choice: CanonicalChoice,
  builtIn: Readonly<Record<'face-expression' | 'fer', CanonicalModelInfo>>,
  listUser: () => Promise<CanonicalModelList>,
): Promise<ResolvedCanonical> {
  if (choice === 'off') return { info: null, error: null };
  if (choice === 'face-expression' || choice === 'fer') return { info: builtIn[choice], error: null };
  const id = choice.slice('user:'.length);
  let list: CanonicalModelList;
  try {
    list = await listUser();
  } catch (err) {
    return { info: null, error: `Your canonical model "${id}" could not be listed: ${err instanceof Error ? err.message : String(err)}` };
  }
  const m = list.models.find((x) => x.id === id);
  if (!m) {
    const problem = list.problems.find((p) => p.file.startsWith(`${id}.onnx`));
    return { info: null, error: `Your canonical model "${id}" is not available${problem ? `: ${problem.file}: ${problem.message}` : ' (no longer in the data folder)'}. Choose another in Settings → Tracking.` };
  }
  const info = userModelInfo({ id: m.id, name: m.name, labels: m.labels, url: m.url, input: m.input, outputName: m.outputName });
  return 'error' in info ? { info: null, error: info.error } : { info, error: null };
}
