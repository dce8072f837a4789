import { describe, expect, it } from 'vitest';
import { swapsForLabel, swapsOnChange } from './expressionBindings';
import type { SwapSlotInfo } from './types';

const slots: SwapSlotInfo[] = [
  { slot: 'pose', artwork: ['joy', 'anger', 'neutral'].map((id) => ({ id, label: id })) },
  { slot: 'mouth', artwork: ['open', 'bleh'].map((id) => ({ id, label: id })) },
  { slot: 'eyes', artwork: ['closed', 'open'].map((id) => ({ id, label: id })) },
  { slot: 'brows', artwork: [{ id: 'raised', label: 'raised' }] },
];

describe('swapsForLabel', () => {
  it('neutral hands every slot back to automatic', () => {
    expect(swapsForLabel('neutral', { neutral: { pose: 'joy' } }, slots)).toEqual({ pose: null, mouth: null, eyes: null, brows: null });
  });

  it('a canonical label shows the pose of the same name without a binding', () => {
    expect(swapsForLabel('joy', {}, slots).pose).toBe('joy');
  });

  it('a custom label uses its binding, slot by slot', () => {
    const s = swapsForLabel('tongue out', { 'tongue out': { mouth: 'bleh', eyes: 'closed' } }, slots);
    expect(s).toEqual({ pose: null, mouth: 'bleh', eyes: 'closed', brows: null });
  });

  it('ignores artwork the character does not have instead of failing mid-performance', () => {
    expect(swapsForLabel('wink', { wink: { eyes: 'wink-left', brows: 'raised' } }, slots)).toEqual({ pose: null, mouth: null, eyes: null, brows: 'raised' });
    expect(swapsForLabel('unbound', {}, slots).pose).toBeNull();
  });
});

describe('swapsOnChange', () => {
  it('swaps only when the smoothed label changes', () => {
    let t = { label: null as string | null };
    let s;
    [t, s] = swapsOnChange(t, 'joy', {}, slots);
    expect(s?.pose).toBe('joy');
    [t, s] = swapsOnChange(t, 'joy', {}, slots);
    expect(s).toBeNull();
    [t, s] = swapsOnChange(t, 'neutral', {}, slots);
    expect(s?.pose).toBeNull();
    expect(t.label).toBe('neutral');
  });
});
