import { describe, expect, it } from 'vitest';
import { EMPTY_PREFS, loadPrefs, savePrefs, validatePrefs } from './storage';

function memoryStorage() {
  const m = new Map<string, string>();
  return { getItem: (k: string) => m.get(k) ?? null, setItem: (k: string, v: string) => void m.set(k, v) };
}

describe('expression prefs', () => {
  it('round-trip the last set, bindings and tuning', () => {
    const s = memoryStorage();
    const p = { lastSetId: 4, bindings: { '4': { wink: { eyes: 'wink', mouth: null } } }, tuning: { '9': { thresholds: { wink: 0.6 }, stickiness: 2 } } };
    savePrefs(p, s);
    expect(loadPrefs(s)).toEqual(p);
  });
  it('survive corrupt storage', () => {
    const s = memoryStorage();
    s.setItem('mimic.expressions.v1', '{not json');
    expect(loadPrefs(s)).toEqual(EMPTY_PREFS);
  });
  it('drop invalid parts and keep the rest', () => {
    expect(validatePrefs({ lastSetId: -1, bindings: { '1': { smile: { pose: 'joy', bogus: 'x', eyes: 3 } } } })).toEqual({
      lastSetId: null,
      bindings: { '1': { smile: { pose: 'joy' } } },
      tuning: {},
    });
  });
});
