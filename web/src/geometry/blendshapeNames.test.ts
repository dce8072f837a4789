import { describe, expect, it } from 'vitest';
import names from '../../../common/blendshapes.json' with { type: 'json' };
import { BLENDSHAPE_COUNT, BLENDSHAPE_NAMES, blendshapeIndex } from './blendshapes';

describe('blendshape names', () => {
  it('are common/blendshapes.json, the list Python reads too, in MediaPipe order', () => {
    expect([...BLENDSHAPE_NAMES]).toEqual(names);
    expect(BLENDSHAPE_COUNT).toBe(52);
    expect(new Set(names).size).toBe(52);
    expect(names.map((n) => blendshapeIndex(n))).toEqual(names.map((_, i) => i));
    expect(BLENDSHAPE_NAMES[0]).toBe('_neutral');
  });
});
