// @vitest-environment jsdom
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { restRig } from '../../testing/rigFrames';
import { MESH_CHARACTERS, WEBGL_UNAVAILABLE_MESSAGE, createMeshCharacter } from './index';

// The exporter mounts with deferSetup and awaits prepare(): without WebGL (jsdom has none) that
// must end in the same message as a live mount, not in a prepare() that never settles.
describe('deferred mount (the exporter) without WebGL', () => {
  let container: HTMLDivElement;
  beforeEach(() => {
    vi.spyOn(HTMLCanvasElement.prototype, 'getContext').mockReturnValue(null);
    container = document.createElement('div');
    document.body.appendChild(container);
  });
  afterEach(() => {
    vi.restoreAllMocks();
    container.remove();
  });

  it.each(MESH_CHARACTERS.map((c) => c.id))('%s: shows the message, prepare() settles, render is a no-op', async (id) => {
    const c = createMeshCharacter(id);
    c.mount(container, { deferSetup: true });
    await c.prepare?.();
    const root = container.querySelector<HTMLElement>('[data-testid="mesh-character"]')!;
    expect(root.dataset.webgl).toBe('unavailable');
    expect(root.textContent).toBe(WEBGL_UNAVAILABLE_MESSAGE);
    expect(() => c.render(restRig())).not.toThrow();
    c.dispose();
    expect(container.children).toHaveLength(0);
    // A prepare() after dispose (an export cancelled while mounting) settles too.
    await c.prepare?.();
  });
});
