import { describe, expect, it } from 'vitest';
import { CANONICAL_EXPRESSIONS } from '../types';
import { ArtworkRegistry } from './registry';
import { FOX_ART } from './art/fox';
import { ROBOT_ART } from './art/robot';
import { REQUIRED_ARTWORK, type CutoutArt } from './art/types';

const ARTS = [FOX_ART, ROBOT_ART];

describe.each(ARTS.map((a) => [a.id, a] as const))('built-in art of %s', (_id, art) => {
  const reg = ArtworkRegistry.fromArt(art);

  it('has a pose for every canonical expression, each naming existing parts', () => {
    for (const e of CANONICAL_EXPRESSIONS) {
      const pose = reg.get('pose', e);
      for (const part of ['mouth', 'eyes', 'brows'] as const) {
        expect(pose[part], `${e}.${part}`).toBeDefined();
        expect(reg.has(part, pose[part]!)).toBe(true);
      }
    }
  });

  it('has every artwork id the automatic choice relies on', () => {
    for (const slot of ['mouth', 'eyes', 'brows'] as const) {
      for (const id of REQUIRED_ARTWORK[slot]) expect(reg.has(slot, id), `${slot}/${id}`).toBe(true);
    }
  });

  it('gives the seven poses distinct part combinations', () => {
    const combos = CANONICAL_EXPRESSIONS.map((e) => {
      const p = reg.get('pose', e);
      return `${p.mouth}|${p.eyes}|${p.brows}`;
    });
    expect(new Set(combos).size).toBe(CANONICAL_EXPRESSIONS.length);
  });

  it('live eye artwork carries pupil, lid and lash roles; fixed eyes do not blink', () => {
    for (const def of reg.list('eyes')) {
      const live = ['pupil', 'lid', 'lash'].every((r) => def.svg.includes(`data-role="${r}"`));
      expect(live, def.id).toBe(def.blinks === true);
    }
  });

  it('offers slot info for the UI, stable until artwork is added', () => {
    const r = ArtworkRegistry.fromArt(art);
    const before = r.slotInfo();
    expect(r.slotInfo()).toBe(before);
    expect(before.find((s) => s.slot === 'pose')!.artwork.map((a) => a.id)).toEqual(expect.arrayContaining([...CANONICAL_EXPRESSIONS]));
    r.add('mouth', { id: 'custom-mouth', label: 'Custom', svg: '' });
    expect(r.slotInfo()).not.toBe(before);
    expect(r.slotInfo().find((s) => s.slot === 'mouth')!.artwork.at(-1)).toEqual({ id: 'custom-mouth', label: 'Custom' });
  });
});

describe('ArtworkRegistry validation', () => {
  const reg = () => ArtworkRegistry.fromArt(FOX_ART);

  it('rejects art missing a canonical pose or a required part', () => {
    const noJoy: CutoutArt = { ...FOX_ART, poses: FOX_ART.poses.filter((p) => p.id !== 'joy') };
    expect(() => ArtworkRegistry.fromArt(noJoy)).toThrow(/pose for canonical expression "joy"/);
    const noClosed: CutoutArt = { ...FOX_ART, eyes: FOX_ART.eyes.filter((p) => p.id !== 'closed') };
    expect(() => ArtworkRegistry.fromArt(noClosed)).toThrow(/required eyes artwork "closed"/);
  });

  it('rejects duplicate, malformed and dangling ids', () => {
    expect(() => reg().add('mouth', { id: 'open', label: 'x', svg: '' })).toThrow(/already has mouth artwork "open"/);
    expect(() => reg().add('mouth', { id: 'bad id"', label: 'x', svg: '' })).toThrow(/invalid/);
    expect(() => reg().add('pose', { id: 'smug', label: 'Smug', svg: '', mouth: 'nope' })).toThrow(/unknown mouth artwork "nope"/);
    expect(() => reg().add('hat' as never, { id: 'x', label: 'x', svg: '' })).toThrow(/Unknown swap slot "hat"/);
  });

  it('get() on an unknown id lists what exists', () => {
    expect(() => reg().get('brows', 'unibrow')).toThrow(/no brows artwork "unibrow"; available: neutral, raised/);
  });
});
