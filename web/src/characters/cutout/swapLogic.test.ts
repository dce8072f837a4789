import { describe, expect, it } from 'vitest';
import type { SwapState } from '../types';
import {
  autoEyeId, autoMouthId, createAutoLatches, createResolvedSwaps, eyesLabel, resolveSwaps, updateLatches,
  type PoseParts, type SwapChannels,
} from './swapLogic';

const REST: SwapChannels = {
  jawOpen: 0, mouthSmile: 0, mouthFrown: 0, mouthPucker: 0, mouthFunnel: 0,
  eyeOpenScreenLeft: 1, eyeOpenScreenRight: 1, browRaiseScreenLeft: 0, browRaiseScreenRight: 0, browInnerUp: 0,
};
const ch = (o: Partial<SwapChannels>): SwapChannels => ({ ...REST, ...o });
const AUTO: SwapState = { pose: null, mouth: null, eyes: null, brows: null };

/** Feed a sequence of frames through fresh latches and return the mouth id after each. */
function mouthSequence(frames: Partial<SwapChannels>[]): string[] {
  const l = createAutoLatches();
  return frames.map((f) => {
    updateLatches(l, ch(f));
    return autoMouthId(l);
  });
}

describe('automatic mouth', () => {
  it.each([
    [{}, 'closed'],
    [{ jawOpen: 0.3 }, 'open'],
    [{ jawOpen: 0.8 }, 'wide'],
    [{ mouthSmile: 0.6 }, 'smile'],
    [{ mouthSmile: 0.6, jawOpen: 0.3 }, 'grin'],
    [{ mouthFrown: 0.6 }, 'frown'],
    [{ mouthPucker: 0.7 }, 'pucker'],
    [{ mouthFunnel: 0.7, jawOpen: 0.4 }, 'o'],
    [{ mouthSmile: 0.6, mouthFrown: 0.6 }, 'smile'],
  ] as [Partial<SwapChannels>, string][])('%j → %s from rest', (frame, expected) => {
    expect(mouthSequence([frame])).toEqual([expected]);
  });

  it('jaw has hysteresis: opens at 0.22, stays open down to 0.14', () => {
    expect(mouthSequence([{ jawOpen: 0.18 }, { jawOpen: 0.23 }, { jawOpen: 0.18 }, { jawOpen: 0.15 }, { jawOpen: 0.13 }, { jawOpen: 0.18 }]))
      .toEqual(['closed', 'open', 'open', 'open', 'closed', 'closed']);
  });

  it('wide has hysteresis and falls back to open, then closed', () => {
    expect(mouthSequence([{ jawOpen: 0.6 }, { jawOpen: 0.5 }, { jawOpen: 0.44 }, { jawOpen: 0.5 }, { jawOpen: 0.1 }]))
      .toEqual(['wide', 'wide', 'open', 'open', 'closed']);
  });

  it('jitter around one threshold does not flicker', () => {
    const frames = Array.from({ length: 20 }, (_, i) => ({ jawOpen: 0.22 + (i % 2 === 0 ? 0.03 : -0.03) }));
    const seq = mouthSequence(frames);
    expect(new Set(seq.slice(1))).toEqual(new Set(['open']));
  });

  it('smile latch holds between its off and on thresholds', () => {
    expect(mouthSequence([{ mouthSmile: 0.3 }, { mouthSmile: 0.4 }, { mouthSmile: 0.25 }, { mouthSmile: 0.2 }]))
      .toEqual(['closed', 'smile', 'smile', 'closed']);
  });
});

describe('automatic eyes', () => {
  function eyeSequence(opens: [number, number][]): string[] {
    const l = createAutoLatches();
    return opens.map(([left, right]) => {
      updateLatches(l, ch({ eyeOpenScreenLeft: left, eyeOpenScreenRight: right }));
      return `${autoEyeId(l, 'left')}|${autoEyeId(l, 'right')}`;
    });
  }

  it('closes below 0.2 and reopens only above 0.35 (hysteresis)', () => {
    expect(eyeSequence([[0.5, 0.5], [0.15, 0.15], [0.3, 0.3], [0.34, 0.34], [0.4, 0.4]]))
      .toEqual(['open|open', 'closed|closed', 'closed|closed', 'closed|closed', 'open|open']);
  });

  it('each eye latches on its own (wink)', () => {
    expect(eyeSequence([[0.05, 1]])).toEqual(['closed|open']);
  });

  it('goes wide above 1.25 and back below 1.12', () => {
    expect(eyeSequence([[1.2, 1.2], [1.3, 1.3], [1.15, 1.15], [1.1, 1.1]]))
      .toEqual(['open|open', 'wide|wide', 'wide|wide', 'open|open']);
  });
});

describe('automatic brows', () => {
  function browSequence(frames: Partial<SwapChannels>[]): string[] {
    const l = createAutoLatches();
    return frames.map((f) => {
      updateLatches(l, ch(f));
      return l.brows;
    });
  }

  it.each([
    [{}, 'neutral'],
    [{ browRaiseScreenLeft: 0.6, browRaiseScreenRight: 0.6 }, 'raised'],
    [{ browRaiseScreenLeft: -0.6, browRaiseScreenRight: -0.6 }, 'lowered'],
    [{ browInnerUp: 0.7 }, 'worried'],
    [{ browInnerUp: 0.7, browRaiseScreenLeft: 0.6, browRaiseScreenRight: 0.6 }, 'raised'],
    // One brow up alone averages below the threshold.
    [{ browRaiseScreenLeft: 0.6 }, 'neutral'],
  ] as [Partial<SwapChannels>, string][])('%j → %s', (frame, expected) => {
    expect(browSequence([frame])).toEqual([expected]);
  });

  it('raised holds until the mean drops below 0.3', () => {
    const up = (v: number) => ({ browRaiseScreenLeft: v, browRaiseScreenRight: v });
    expect(browSequence([up(0.5), up(0.35), up(0.25)])).toEqual(['raised', 'raised', 'neutral']);
  });

  it('worried gives way to raised when the whole brow goes up', () => {
    expect(browSequence([{ browInnerUp: 0.7 }, { browInnerUp: 0.7, browRaiseScreenLeft: 0.5, browRaiseScreenRight: 0.5 }]))
      .toEqual(['worried', 'raised']);
  });
});

describe('resolveSwaps', () => {
  const JOY: PoseParts = { mouth: 'grin', eyes: 'happy', brows: 'raised' };
  const ANGER: PoseParts = { mouth: 'grimace', eyes: 'narrow', brows: 'lowered' };
  const blinks = (id: string) => id === 'open' || id === 'narrow';

  function resolve(swaps: Partial<SwapState>, pose: PoseParts | null, channels: Partial<SwapChannels> = {}) {
    const l = createAutoLatches();
    updateLatches(l, ch(channels));
    return resolveSwaps({ ...AUTO, ...swaps }, pose, l, blinks, createResolvedSwaps());
  }

  it('all automatic', () => {
    expect(resolve({}, null, { jawOpen: 0.8, eyeOpenScreenLeft: 0 })).toEqual({
      pose: 'auto', mouth: 'wide', eyeLeft: 'closed', eyeRight: 'open', brows: 'neutral',
    });
  });

  it('a pinned slot wins over the automatic choice', () => {
    const r = resolve({ mouth: 'smirk', eyes: 'half', brows: 'worried' }, null, { jawOpen: 0.8, eyeOpenScreenLeft: 0 });
    expect(r).toMatchObject({ mouth: 'smirk', eyeLeft: 'half', eyeRight: 'half', brows: 'worried' });
  });

  it('a pose pins every part it names, whatever the channels say', () => {
    expect(resolve({ pose: 'joy' }, JOY, { jawOpen: 0.8, browRaiseScreenLeft: -1, browRaiseScreenRight: -1 })).toEqual({
      pose: 'joy', mouth: 'grin', eyeLeft: 'happy', eyeRight: 'happy', brows: 'raised',
    });
  });

  it('fixed pose eyes do not blink; blinking pose eyes still close', () => {
    expect(resolve({ pose: 'joy' }, JOY, { eyeOpenScreenLeft: 0, eyeOpenScreenRight: 0 })).toMatchObject({ eyeLeft: 'happy', eyeRight: 'happy' });
    expect(resolve({ pose: 'anger' }, ANGER, { eyeOpenScreenLeft: 0 })).toMatchObject({ eyeLeft: 'closed', eyeRight: 'narrow' });
  });

  it('a pinned slot wins over the pose', () => {
    expect(resolve({ pose: 'joy', mouth: 'o' }, JOY)).toMatchObject({ pose: 'joy', mouth: 'o', brows: 'raised' });
  });

  it('parts a pose leaves out stay automatic', () => {
    expect(resolve({ pose: 'custom' }, { eyes: 'happy' }, { jawOpen: 0.3 })).toMatchObject({ pose: 'custom', mouth: 'open', brows: 'neutral', eyeLeft: 'happy' });
  });

  it('pose parts are ignored when no pose is pinned', () => {
    expect(resolve({}, JOY)).toMatchObject({ pose: 'auto', mouth: 'closed', eyeLeft: 'open' });
  });

  it('pinned eyes never swap to closed', () => {
    expect(resolve({ eyes: 'open' }, null, { eyeOpenScreenLeft: 0, eyeOpenScreenRight: 0 })).toMatchObject({ eyeLeft: 'open', eyeRight: 'open' });
  });

  it('eyesLabel joins differing eyes', () => {
    expect(eyesLabel({ ...createResolvedSwaps(), eyeLeft: 'closed' })).toBe('closed/open');
    expect(eyesLabel(createResolvedSwaps())).toBe('open');
  });
});
