// @vitest-environment jsdom
import { afterEach, describe, expect, it, vi } from 'vitest';
import { restRig } from '../../../testing/rigFrames';
import { CANONICAL_EXPRESSIONS } from '../../types';
import { keyPoseInto } from '../../mesh/stylised/rig';
import type { ControllableCutoutCharacter } from '../CutoutRenderer';
import { createControllableCutout, createCutoutCharacter, CONTROLLABLE_CUTOUTS, FOX_RIG } from '../index';
import { createRigPartBuffer, RigPart } from './controlRig';
import { foxDeformInto } from './foxDeform';

// Mounting parses all artwork; jsdom's XML parser is slow, so allow more than the default 5 s.
vi.setConfig({ testTimeout: 20000 });

const N = FOX_RIG.controlNames.length;
let live: { dispose(): void }[] = [];
afterEach(() => {
  for (const c of live) c.dispose();
  live = [];
});

function mounted(): { c: ControllableCutoutCharacter; root: SVGSVGElement } {
  const container = document.createElement('div');
  document.body.appendChild(container);
  const c = createControllableCutout('fox');
  c.mount(container);
  live.push(c);
  return { c, root: container.querySelector<SVGSVGElement>('[data-testid="cutout-character"]')! };
}

function only(name: string, value = 1): Float32Array {
  const v = new Float32Array(N);
  v[FOX_RIG.controlIndex[name as keyof typeof FOX_RIG.controlIndex]] = value;
  return v;
}

/** Every transform in the svg, by a path of data-* names that identifies its element. */
function transforms(root: Element): Map<string, string> {
  const out = new Map<string, string>();
  root.querySelectorAll('[transform]').forEach((el, i) => {
    const name = ['data-part', 'data-rig-part', 'data-role', 'data-art'].map((a) => el.getAttribute(a)).find((v) => v !== null) ?? 'el';
    const art = el.closest('[data-art]')?.getAttribute('data-art') ?? '';
    out.set(`${i}:${art}/${name}`, el.getAttribute('transform')!);
  });
  return out;
}

const matrix = (el: Element) => /matrix\(([^)]*)\)/.exec(el.getAttribute('transform') ?? '')![1].split(' ').map(Number);
const visibleArt = (root: Element, part: string) =>
  Array.from(root.querySelectorAll(`[data-part="${part}"] > [data-art]`)).filter((g) => g.getAttribute('display') !== 'none').map((g) => g.getAttribute('data-art'));

describe('control mode of the fox cutout', () => {
  it('is offered for the fox only, and a plain cutout refuses controls', () => {
    expect(CONTROLLABLE_CUTOUTS.map((c) => c.id)).toEqual(['fox']);
    expect(CONTROLLABLE_CUTOUTS[0].rig).toBe(FOX_RIG);
    expect(() => createControllableCutout('robot')).toThrow(/no continuous rig/);
    const plain = createCutoutCharacter('fox') as unknown as ControllableCutoutCharacter;
    expect(() => plain.setControls(new Float32Array(N))).toThrow(/no control rig/);
  });

  it('at rest draws the same layer transforms as the normal mode, with the rig mouth shown instead of the mouth artwork', () => {
    const { c, root } = mounted();
    c.render(restRig());
    const normal = transforms(root);
    c.setControls(new Float32Array(N));
    c.render(restRig());
    for (const part of ['body', 'head', 'back', 'features', 'eye-left', 'eye-right', 'brow-left', 'brow-right', 'mouth']) {
      const el = root.querySelector(`[data-part="${part}"]`)!;
      expect(el.getAttribute('transform'), part).toBe([...normal].find(([k]) => k.endsWith(`/${part}`))![1]);
    }
    expect(visibleArt(root, 'mouth')).toEqual([]);
    expect(root.querySelector('[data-rig="mouth"]')!.getAttribute('display')).toBe('inline');
    expect(visibleArt(root, 'eye-left')).toEqual(['open']);
    expect(visibleArt(root, 'brow-right')).toEqual(['neutral']);
    expect(root.dataset).toMatchObject({ controls: 'fox', mouth: 'controls', eyes: 'open', brows: 'neutral', pose: 'controls', jawOpen: '0.00' });
    expect(c.debugState()).toMatchObject({ controls: 'fox', mouth: 'controls', pose: 'controls' });
  });

  it('changes the rendered transforms for every control', () => {
    const { c, root } = mounted();
    c.setControls(new Float32Array(N));
    c.render(restRig());
    const rest = transforms(root);
    for (const name of FOX_RIG.controlNames) {
      c.setControls(only(name));
      c.render(restRig());
      const now = transforms(root);
      const changed = [...now].filter(([k, v]) => rest.get(k) !== v).map(([k]) => k);
      expect(changed.length, name).toBeGreaterThan(0);
    }
  });

  it('writes the deformation it computes: the lower lip, lids and ears at a key pose', () => {
    const { c, root } = mounted();
    const surprise = keyPoseInto(FOX_RIG, 'surprise', new Float32Array(N));
    c.setControls(surprise);
    c.render(restRig());
    const parts = foxDeformInto(surprise, createRigPartBuffer());
    const expectMatrix = (el: Element, at: number) => matrix(el).forEach((v, i) => expect(v).toBeCloseTo(parts[at + i], i < 4 ? 3 : 2));
    expectMatrix(root.querySelector('[data-rig-part="LowerLipScreenRight"]')!, RigPart.LowerLipScreenRight);
    expectMatrix(root.querySelector('[data-rig-part="EarScreenLeft"]')!, RigPart.EarScreenLeft);
    expectMatrix(root.querySelector('[data-part="eye-right"]')!, RigPart.EyeScreenRight);
    expectMatrix(root.querySelector('[data-part="eye-left"] > [data-art="open"] [data-role="lid"]')!, RigPart.LidScreenLeft);
    expect(root.dataset.jawOpen).toBe('0.70');
  });

  it('never swaps artwork per expression, even when the RigFrame would', () => {
    const { c, root } = mounted();
    c.setSwap('pose', 'joy');
    // Channels that swap to open mouths, shut eyes and raised brows in normal mode.
    const loud = restRig({ jawOpen: 0.9, eyeOpenScreenLeft: 0, eyeOpenScreenRight: 0, browRaiseScreenLeft: 1, browRaiseScreenRight: 1, mouthSmile: 1 });
    for (const e of CANONICAL_EXPRESSIONS) {
      c.setControls(keyPoseInto(FOX_RIG, e, new Float32Array(N)));
      c.render(loud);
      expect(visibleArt(root, 'mouth'), e).toEqual([]);
      expect(visibleArt(root, 'eye-left'), e).toEqual(['open']);
      expect(visibleArt(root, 'eye-right'), e).toEqual(['open']);
      expect(visibleArt(root, 'brow-left'), e).toEqual(['neutral']);
      expect(visibleArt(root, 'pose'), e).toEqual([]);
      expect(root.dataset, e).toMatchObject({ mouth: 'controls', eyes: 'open', brows: 'neutral', pose: 'controls' });
    }
    // The pin is kept and applies again once control mode ends; the ears and nose go back to the artwork.
    c.setControls(null);
    c.render(loud);
    expect(root.dataset).toMatchObject({ controls: 'off', pose: 'joy', mouth: 'grin', eyes: 'happy' });
    expect(root.querySelector('[data-rig="mouth"]')!.getAttribute('display')).toBe('none');
    for (const p of ['EarScreenLeft', 'EarScreenRight', 'Nose']) expect(matrix(root.querySelector(`[data-rig-part="${p}"]`)!)).toEqual([1, 0, 0, 1, 0, 0]);
  });

  it('keeps head pose, body follow and gaze from the RigFrame', () => {
    const { c, root } = mounted();
    c.setControls(only('jawDrop', 0.5));
    c.render(restRig());
    const head = () => root.querySelector('[data-part="head"]')!.getAttribute('transform');
    const body = () => root.querySelector('[data-part="body"]')!.getAttribute('transform');
    const pupil = () => matrix(root.querySelector('[data-part="eye-left"] > [data-art="open"] [data-role="pupil"]')!);
    const still = [head(), body()];
    c.render(restRig({ headRollRad: 0.3, headOffsetX: 0.2 }));
    expect(head()).not.toBe(still[0]);
    expect(body()).not.toBe(still[1]);
    c.render(restRig({ gazeX: 1 }));
    expect(pupil()[4]).toBeGreaterThan(1);
    // The rig's pupil scale and the gaze travel combine.
    c.setControls(only('lidsWide'));
    c.render(restRig({ gazeX: 1 }));
    expect(pupil()[0]).toBeLessThan(0.8);
    expect(pupil()[4]).toBeGreaterThan(1);
  });

  it('clamps NaN and out-of-range controls: no NaN in any transform', () => {
    const { c, root } = mounted();
    c.setControls(Float32Array.from({ length: N }, (_, i) => [Number.NaN, 9, -4, Number.POSITIVE_INFINITY][i % 4]));
    c.render(restRig());
    for (const [k, v] of transforms(root)) expect(v, k).not.toMatch(/NaN|Infinity/);
    expect(root.dataset.jawOpen).toMatch(/^[01]\.\d\d$/);
  });

  it('writes nothing to the DOM when neither the controls nor the frame changed', () => {
    const { c } = mounted();
    const joy = keyPoseInto(FOX_RIG, 'joy', new Float32Array(N));
    c.setControls(joy);
    c.render(restRig({ gazeX: 0.3 }));
    const setAttr = vi.spyOn(Element.prototype, 'setAttribute');
    const removeAttr = vi.spyOn(Element.prototype, 'removeAttribute');
    try {
      c.setControls(joy);
      c.render(restRig({ gazeX: 0.3, timestampMs: 16 }));
      expect(setAttr).not.toHaveBeenCalled();
      expect(removeAttr).not.toHaveBeenCalled();
    } finally {
      setAttr.mockRestore();
      removeAttr.mockRestore();
    }
  });
});
