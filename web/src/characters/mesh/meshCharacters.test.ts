// @vitest-environment jsdom
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { restRig, rigWithBlendshapes } from '../../testing/rigFrames';
import { MESH_CHARACTERS, WEBGL_UNAVAILABLE_MESSAGE, createMeshCharacter } from './index';
import { fitCameraDistance } from './meshStage';

describe('MESH_CHARACTERS / createMeshCharacter', () => {
  it('lists each character once and creates it by id', () => {
    expect(MESH_CHARACTERS.map((c) => c.id)).toEqual(['face-mesh', 'mochi', 'semantic-face', 'pip', 'grumbold', 'fennick']);
    expect(MESH_CHARACTERS.map((c) => c.displayName)).toEqual(['Face mesh', 'Mochi', 'Semantic face', 'Pip', 'Grumbold', 'Fennick']);
    for (const { id, displayName } of MESH_CHARACTERS) {
      const c = createMeshCharacter(id);
      expect(c.id).toBe(id);
      expect(c.displayName).toBe(displayName);
      expect(c.kind).toBe('mesh');
    }
  });

  it('throws for an unknown id, naming the known ones', () => {
    expect(() => createMeshCharacter('nope')).toThrow(/Unknown mesh character "nope" \(known: face-mesh, mochi, semantic-face, pip, grumbold, fennick\)/);
  });
});

describe('without WebGL (jsdom has none)', () => {
  let container: HTMLDivElement;
  beforeEach(() => {
    // jsdom's getContext logs "not implemented" and returns null; stub it to the quiet null a browser with WebGL off gives.
    vi.spyOn(HTMLCanvasElement.prototype, 'getContext').mockReturnValue(null);
    container = document.createElement('div');
    document.body.appendChild(container);
  });
  afterEach(() => {
    vi.restoreAllMocks();
    container.remove();
  });

  it.each(MESH_CHARACTERS.map((c) => c.id))('%s: mount shows the message instead of throwing; render is a no-op', (id) => {
    const c = createMeshCharacter(id);
    expect(() => c.mount(container)).not.toThrow();
    const root = container.querySelector<HTMLElement>('[data-testid="mesh-character"]')!;
    expect(root).not.toBeNull();
    expect(root.dataset.character).toBe(id);
    expect(root.dataset.webgl).toBe('unavailable');
    expect(root.querySelector('canvas')).toBeNull();
    expect(root.textContent).toContain('3D view needs WebGL, which this browser has turned off');
    expect(root.textContent).toBe(WEBGL_UNAVAILABLE_MESSAGE);
    expect(() => c.render(rigWithBlendshapes({ jawOpen: 1 }, { landmarksScreen: new Float32Array(478 * 3) }))).not.toThrow();
    expect(() => c.resize(200, 100)).not.toThrow();
    expect(c.debugState()).toMatchObject({ webgl: 'unavailable', character: id, jawOpen: 0 });
    expect(root.dataset.jawOpen).toBe('0.00');
    c.dispose();
    expect(container.children).toHaveLength(0);
    expect(() => c.render(restRig())).not.toThrow();
  });
});

describe('fitCameraDistance', () => {
  it('backs off for narrow panels so the width still fits', () => {
    const wide = fitCameraDistance(2, 1, 1, 30);
    const square = fitCameraDistance(1, 1, 1, 30);
    const tall = fitCameraDistance(0.5, 1, 1, 30);
    expect(wide).toBeCloseTo(1 / Math.tan((15 * Math.PI) / 180));
    expect(square).toBeCloseTo(wide);
    expect(tall).toBeCloseTo(2 * square);
  });
});
