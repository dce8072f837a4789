// @vitest-environment jsdom
import { afterEach, describe, expect, it, vi } from 'vitest';
import { restRig } from '../../testing/rigFrames';
import { CANONICAL_EXPRESSIONS, type RigFrame } from '../types';
import { createCutoutCharacter, CUTOUT_CHARACTERS, type EditableCutoutCharacter } from './index';

// Mounting parses all artwork; jsdom's XML parser is slow, so allow more than the default 5 s.
vi.setConfig({ testTimeout: 20000 });

const OPEN_MOUTHS = ['open', 'wide', 'grin', 'o'];
let live: EditableCutoutCharacter[] = [];

function mounted(id: string): { c: EditableCutoutCharacter; root: SVGSVGElement; container: HTMLElement } {
  const container = document.createElement('div');
  document.body.appendChild(container);
  const c = createCutoutCharacter(id);
  c.mount(container);
  live.push(c);
  const root = container.querySelector<SVGSVGElement>('[data-testid="cutout-character"]')!;
  return { c, root, container };
}

/** The artwork group shown in a part layer (exactly one must be displayed). */
function shown(root: Element, part: string): string {
  const visible = Array.from(root.querySelectorAll(`[data-part="${part}"] > [data-art]`)).filter((g) => g.getAttribute('display') !== 'none');
  expect(visible.length, `visible artwork in ${part}`).toBe(1);
  return visible[0].getAttribute('data-art')!;
}

afterEach(() => {
  for (const c of live) c.dispose();
  live = [];
});

it('lists at least two characters with distinct names', () => {
  expect(CUTOUT_CHARACTERS.length).toBeGreaterThanOrEqual(2);
  expect(new Set(CUTOUT_CHARACTERS.map((c) => c.displayName)).size).toBe(CUTOUT_CHARACTERS.length);
  expect(() => createCutoutCharacter('dragon')).toThrow(/Unknown cutout character "dragon"/);
});

describe.each(CUTOUT_CHARACTERS.map((c) => [c.id]))('cutout %s', (id) => {
  it('mounts a scalable, transparent svg with the semantic attributes', () => {
    const { c, root } = mounted(id);
    expect(root.getAttribute('viewBox')).toMatch(/^0 0 \d+ \d+$/);
    expect(root.getAttribute('preserveAspectRatio')).toBe('xMidYMid meet');
    expect(root.querySelector('rect[width="100%"]')).toBeNull();
    c.render(restRig());
    expect(root.dataset).toMatchObject({
      character: id, mouth: 'closed', eyes: 'open', brows: 'neutral', pose: 'auto', jawOpen: '0.00', faceFound: 'true',
    });
    expect(c.debugState()).toMatchObject({ character: id, mouth: 'closed', eyes: 'open', brows: 'neutral', pose: 'auto', jawOpen: '0.00', faceFound: 'true' });
  });

  it('opens the mouth with the jaw and closes it again at rest', () => {
    const { c, root } = mounted(id);
    c.render(restRig({ timestampMs: 0 }));
    expect(root.dataset.mouth).toBe('closed');
    c.render(restRig({ timestampMs: 16, jawOpen: 0.8 }));
    expect(OPEN_MOUTHS).toContain(root.dataset.mouth);
    expect(shown(root, 'mouth')).toBe(root.dataset.mouth);
    expect(root.dataset.jawOpen).toBe('0.80');
    c.render(restRig({ timestampMs: 32 }));
    expect(root.dataset.mouth).toBe('closed');
    expect(shown(root, 'mouth')).toBe('closed');
  });

  it('scales the mouth interior continuously with jawOpen', () => {
    const { c, root } = mounted(id);
    const interiorScaleY = () => {
      const el = root.querySelector('[data-part="mouth"] > [data-art="wide"] [data-role="mouth-open"]')!;
      return Number(/matrix\(\S+ \S+ \S+ (\S+)/.exec(el.getAttribute('transform')!)![1]);
    };
    c.render(restRig({ jawOpen: 0.6 }));
    const at60 = interiorScaleY();
    c.render(restRig({ jawOpen: 0.9 }));
    expect(interiorScaleY()).toBeGreaterThan(at60);
  });

  it('blinks: lids close continuously, then the eyes swap to closed artwork', () => {
    const { c, root } = mounted(id);
    c.render(restRig());
    const lid = () => root.querySelector('[data-part="eye-left"] > [data-art="open"] [data-role="lid"]')!.getAttribute('transform');
    const lidAtRest = lid();
    c.render(restRig({ eyeOpenScreenLeft: 0.5, eyeOpenScreenRight: 0.5 }));
    expect(root.dataset.eyes).toBe('open');
    expect(lid()).not.toBe(lidAtRest);
    c.render(restRig({ eyeOpenScreenLeft: 0.05, eyeOpenScreenRight: 0.05 }));
    expect(root.dataset.eyes).toBe('closed');
    expect(shown(root, 'eye-left')).toBe('closed');
    expect(shown(root, 'eye-right')).toBe('closed');
    c.render(restRig({ eyeOpenScreenLeft: 0.05, eyeOpenScreenRight: 1 }));
    expect(root.dataset).toMatchObject({ eyeLeft: 'closed', eyeRight: 'open', eyes: 'closed/open' });
  });

  it('moves the pupils with gaze', () => {
    const { c, root } = mounted(id);
    const pupil = () => root.querySelector('[data-part="eye-left"] > [data-art="open"] [data-role="pupil"]')!.getAttribute('transform');
    c.render(restRig());
    const centred = pupil();
    c.render(restRig({ gazeX: 1 }));
    expect(pupil()).not.toBe(centred);
    expect(pupil()).toMatch(/^matrix\(1 0 0 1 [1-9]/);
  });

  it('has a pose for every canonical expression, and pinning joy shows the joy artwork', () => {
    const { c, root } = mounted(id);
    const poseIds = c.slots.find((s) => s.slot === 'pose')!.artwork.map((a) => a.id);
    for (const e of CANONICAL_EXPRESSIONS) expect(poseIds).toContain(e);

    c.setSwap('pose', 'joy');
    expect(c.getSwaps()).toEqual({ pose: 'joy', mouth: null, eyes: null, brows: null });
    // Channels that would choose other artwork automatically must not override the pose.
    c.render(restRig({ jawOpen: 0.8, browRaiseScreenLeft: -1, browRaiseScreenRight: -1, eyeOpenScreenLeft: 0, eyeOpenScreenRight: 0 }));
    expect(root.dataset).toMatchObject({ pose: 'joy', mouth: 'grin', eyes: 'happy', brows: 'raised' });
    expect(shown(root, 'pose')).toBe('joy');
    expect(shown(root, 'eye-left')).toBe('happy');

    c.setSwap('pose', null);
    c.render(restRig());
    expect(root.dataset).toMatchObject({ pose: 'auto', mouth: 'closed', eyes: 'open' });
    expect(root.querySelectorAll('[data-part="pose"] > [data-art]:not([display="none"])').length).toBe(0);
  });

  it('keeps head motion running under a pinned pose', () => {
    const { c, root } = mounted(id);
    c.setSwap('pose', 'sadness');
    const head = () => root.querySelector('[data-part="head"]')!.getAttribute('transform');
    c.render(restRig());
    const still = head();
    c.render(restRig({ headRollRad: 0.3, headOffsetX: 0.2 }));
    expect(head()).not.toBe(still);
    expect(root.dataset.pose).toBe('sadness');
  });

  it('a pinned slot shows its artwork regardless of the channels', () => {
    const { c, root } = mounted(id);
    c.setSwap('mouth', 'smirk');
    c.render(restRig({ jawOpen: 0.9 }));
    expect(root.dataset.mouth).toBe('smirk');
    c.setSwap('mouth', null);
    c.render(restRig({ jawOpen: 0.9 }));
    expect(root.dataset.mouth).toBe('wide');
  });

  it('throws clear errors for unknown slots and artwork, leaving swaps unchanged', () => {
    const { c } = mounted(id);
    expect(() => c.setSwap('mouth', 'no-such-mouth')).toThrow(/no mouth artwork "no-such-mouth"/);
    expect(() => c.setSwap('pose', 'elation')).toThrow(/no pose artwork "elation"/);
    expect(() => c.setSwap('tail' as never, 'wag')).toThrow(/Unknown swap slot "tail"/);
    expect(c.getSwaps()).toEqual({ pose: null, mouth: null, eyes: null, brows: null });
  });

  it('holds the last pose when the face is lost, then eases back to rest', () => {
    const { c, root } = mounted(id);
    c.render(restRig({ timestampMs: 0, jawOpen: 0.8 }));
    c.render(restRig({ timestampMs: 16, faceFound: false }));
    expect(root.dataset.faceFound).toBe('false');
    expect(OPEN_MOUTHS).toContain(root.dataset.mouth);
    for (let t = 32; t < 8000; t += 33) c.render(restRig({ timestampMs: t, faceFound: false }));
    expect(root.dataset.mouth).toBe('closed');
    expect(root.dataset.jawOpen).toBe('0.00');
  });

  it('writes nothing to the DOM when the frame did not change', () => {
    const { c, root } = mounted(id);
    const rig: RigFrame = restRig({ jawOpen: 0.5, gazeX: 0.3, headRollRad: 0.1, eyeOpenScreenLeft: 0.6 });
    c.render(rig);
    const setAttr = vi.spyOn(Element.prototype, 'setAttribute');
    const removeAttr = vi.spyOn(Element.prototype, 'removeAttribute');
    try {
      c.render({ ...rig, timestampMs: 16 });
      expect(setAttr).not.toHaveBeenCalled();
      expect(removeAttr).not.toHaveBeenCalled();
      c.render({ ...rig, timestampMs: 32, gazeX: -0.3 });
      // Only the two pupils move.
      expect(setAttr.mock.calls.map((call) => call[0])).toEqual(['transform', 'transform']);
    } finally {
      setAttr.mockRestore();
      removeAttr.mockRestore();
    }
    expect(root.dataset.mouth).toBe('open');
  });

  it('accepts custom pose artwork at runtime and can pin it', () => {
    const { c, root } = mounted(id);
    c.addArtwork('pose', { id: 'smug', label: 'Smug', mouth: 'smirk', eyes: 'half', svg: '<circle data-smug="1" cx="200" cy="100" r="5"/>' });
    expect(c.slots.find((s) => s.slot === 'pose')!.artwork.map((a) => a.id)).toContain('smug');
    c.setSwap('pose', 'smug');
    c.render(restRig());
    expect(root.dataset).toMatchObject({ pose: 'smug', mouth: 'smirk', eyes: 'half', brows: 'neutral' });
    expect(shown(root, 'pose')).toBe('smug');
    expect(() => c.addArtwork('pose', { id: 'smug', label: 'Again', svg: '' })).toThrow(/already has pose artwork "smug"/);
    expect(() => c.addArtwork('mouth', { id: 'broken', label: 'Broken', svg: '<path d="M0 0"' })).toThrow(/Invalid SVG markup/);
    expect(c.slots.find((s) => s.slot === 'mouth')!.artwork.map((a) => a.id)).not.toContain('broken');
  });

  it('a custom pose that replaces the face hides the face layers only while pinned', () => {
    const { c, root } = mounted(id);
    c.addArtwork('pose', { id: 'mask', label: 'Mask', replacesFace: true, svg: '<circle cx="200" cy="190" r="90" fill="#fff"/>' });
    const faceLayers = () => ['nose', 'mouth', 'eye-left', 'eye-right', 'brow-left', 'brow-right']
      .map((p) => root.querySelector(`[data-part="${p}"]`)!.getAttribute('display'));
    c.render(restRig());
    expect(new Set(faceLayers())).toEqual(new Set(['inline']));
    c.setSwap('pose', 'mask');
    c.render(restRig());
    expect(new Set(faceLayers())).toEqual(new Set(['none']));
    c.setSwap('pose', null);
    c.render(restRig());
    expect(new Set(faceLayers())).toEqual(new Set(['inline']));
  });

  it('strips script and event handlers from artwork', () => {
    const { c, root } = mounted(id);
    c.addArtwork('pose', { id: 'evil', label: 'Evil', svg: '<script>alert(1)</script><circle onclick="alert(1)" cx="1" cy="1" r="1"/>' });
    expect(root.querySelector('script')).toBeNull();
    expect(root.querySelector('[onclick]')).toBeNull();
  });

  it('gives every mounted instance its own clipPath ids', () => {
    const a = mounted(id);
    const b = mounted(id);
    const ids = [...a.root.querySelectorAll('clipPath'), ...b.root.querySelectorAll('clipPath')].map((e) => e.id);
    expect(ids.length).toBeGreaterThan(0);
    expect(new Set(ids).size).toBe(ids.length);
  });

  it('dispose removes its DOM', () => {
    const { c, container } = mounted(id);
    c.dispose();
    expect(container.querySelector('svg')).toBeNull();
  });
});
