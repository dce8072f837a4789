import { describe, expect, it } from 'vitest';
import { DEFAULT_SETTINGS, loadSettings, saveSettings, validateSettings } from './settings';

describe('settings', () => {
  it('keeps valid fields and drops invalid ones field by field', () => {
    const s = validateSettings({ delegate: 'GPU', maxFaces: 9, beta: -1, mirror: false, junk: 1 });
    expect(s.delegate).toBe('GPU');
    expect(s.mirror).toBe(false);
    expect(s.maxFaces).toBe(DEFAULT_SETTINGS.maxFaces);
    expect(s.beta).toBe(DEFAULT_SETTINGS.beta);
    expect('junk' in s).toBe(false);
  });

  it('survives corrupt storage', () => {
    expect(loadSettings({ getItem: () => '{not json' })).toEqual(DEFAULT_SETTINGS);
    expect(loadSettings(undefined)).toEqual(DEFAULT_SETTINGS);
  });

  it('round-trips through storage', () => {
    const store = new Map<string, string>();
    const storage = { getItem: (k: string) => store.get(k) ?? null, setItem: (k: string, v: string) => void store.set(k, v) };
    saveSettings({ ...DEFAULT_SETTINGS, showPoints: true, minCutoffHz: 2.5 }, storage);
    expect(loadSettings(storage)).toMatchObject({ showPoints: true, minCutoffHz: 2.5 });
  });

  it('defaults to the CPU delegate (GPU is emulated slowly without a GPU)', () => {
    expect(DEFAULT_SETTINGS.delegate).toBe('CPU');
  });

  it('canonical model: the two built-in networks, off, and user models by id; anything else falls back to face-api', () => {
    expect(DEFAULT_SETTINGS.canonicalModel).toBe('face-expression');
    for (const v of ['face-expression', 'fer', 'off', 'user:my-cnn', 'user:run_3.v2']) expect(validateSettings({ canonicalModel: v }).canonicalModel).toBe(v);
    for (const v of ['FER', 'user:', 'user:../x', 'user:a b', 'tfjs', 3, null]) expect(validateSettings({ canonicalModel: v }).canonicalModel).toBe('face-expression');
  });
});
