// @vitest-environment jsdom
import type { Scene, SkinnedMesh } from 'three';
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { rigWithBlendshapes } from '../../../testing/rigFrames';
import { createMeshCharacter } from '../index';
import { STYLISED_DESIGNS } from './stylisedCharacter';

// jsdom has no WebGL: a stage that keeps the real scene graph and data-* attributes but draws nothing,
// so the render path (mapping → morphs, bones, eyes, debugState) runs as it does in a browser.
vi.mock('../meshStage', async (importOriginal) => {
  const real = await importOriginal<typeof import('../meshStage')>();
  const { Scene: SceneClass } = await import('three');
  class FakeStage {
    readonly scene = new SceneClass();
    readonly webgl = 'ok' as const;
    readonly root: HTMLDivElement;
    draws = 0;
    constructor(container: HTMLElement, options: { characterId: string }) {
      this.root = container.ownerDocument.createElement('div');
      this.root.dataset.testid = 'mesh-character';
      this.root.dataset.character = options.characterId;
      container.appendChild(this.root);
      stages.push(this);
    }
    setAttr(name: string, value: string): void {
      this.root.setAttribute(`data-${name}`, value);
    }
    setNumberAttr(name: string, value: number): void {
      this.setAttr(name, value.toFixed(2));
    }
    resize(): void {}
    draw(): void {
      this.draws++;
    }
    async compile(): Promise<void> {}
    dispose(): void {
      this.root.remove();
    }
  }
  const stages: FakeStage[] = [];
  return { ...real, MeshStage: FakeStage, __stages: stages };
});

const stageModule = (await import('../meshStage')) as unknown as { __stages: { scene: Scene; draws: number; root: HTMLElement }[] };
const headOf = (scene: Scene) => {
  let mesh: SkinnedMesh | null = null;
  scene.traverse((o) => {
    if ((o as SkinnedMesh).isSkinnedMesh) mesh = o as SkinnedMesh;
  });
  return mesh! as SkinnedMesh;
};

describe.each(STYLISED_DESIGNS.map((d) => [d.rig.id, d] as const))('%s character', (id, design) => {
  let container: HTMLDivElement;
  beforeEach(() => {
    container = document.createElement('div');
    document.body.appendChild(container);
  });
  afterEach(() => container.remove());

  it('drives its own controls from the blendshapes, mirrored, and reports the largest', () => {
    const c = createMeshCharacter(id);
    expect(c.displayName).toBe(design.rig.displayName);
    c.mount(container);
    const stage = stageModule.__stages.at(-1)!;
    const head = headOf(stage.scene);
    const influences = head.morphTargetInfluences!;
    const dict = head.morphTargetDictionary!;
    c.render(rigWithBlendshapes({ jawOpen: 0.9, mouthSmileLeft: 0.8 }));
    const jaw = design.rig.roles.jaw;
    expect(influences[dict[jaw]]).toBeGreaterThan(0.9);
    const state = c.debugState();
    expect(state).toMatchObject({ character: id, webgl: 'ok', faceFound: 'true' });
    expect(state.jawOpen).toBeCloseTo(influences[dict[jaw]], 2);
    // The largest controls, largest first (only those above 0, three at most).
    const top = String(state.topControls).split(' ');
    expect(top[0]).toBe(`${jaw}=1`);
    expect(top.length).toBeLessThanOrEqual(3);
    expect(state[`control.${jaw}`]).toBe(1);
    expect(stage.root.dataset.jawOpen).toBe('1.00');
    // Terms are written puppet-side (…R reads …Right); mirrored, the performer's left smile lands
    // on the character's own right (screen-left) and leaves the own left alone.
    const smileR = design.rig.controlNames.filter((n) => n.endsWith('R') && design.rig.mapping[n].terms.some(([b]) => b === 'mouthSmileRight'));
    expect(smileR.length).toBeGreaterThan(0);
    for (const n of smileR) {
      expect(influences[dict[n]], n).toBeGreaterThan(0.5);
      expect(top).toContain(`${n}=${state[`control.${n}`]}`);
      expect(influences[dict[n.replace(/R$/, 'L')]], n).toBe(0);
    }
    // Unmirrored (a puppet) it is the own left.
    c.render(rigWithBlendshapes({ mouthSmileLeft: 0.8 }, { mirrored: false }));
    for (const n of smileR) {
      expect(influences[dict[n.replace(/R$/, 'L')]], n).toBeGreaterThan(0.5);
      expect(influences[dict[n]], n).toBe(0);
    }
    c.dispose();
    expect(container.children).toHaveLength(0);
  });

  it('blinks from the eye-open channels while auto-blinking, and turns the head bone', () => {
    const c = createMeshCharacter(id);
    c.mount(container);
    const stage = stageModule.__stages.at(-1)!;
    const head = headOf(stage.scene);
    const influences = head.morphTargetInfluences!;
    const dict = head.morphTargetDictionary!;
    const drawsBefore = stage.draws;
    c.render(rigWithBlendshapes({ eyeBlinkLeft: 1 }, { autoBlink: true, eyeOpenScreenLeft: 0, eyeOpenScreenRight: 1, headYawRad: 0.4, headPitchRad: 9, gazeX: 1 }));
    // Screen-left is the character's own right.
    expect(influences[dict[design.rig.roles.blinkR]]).toBe(1);
    expect(influences[dict[design.rig.roles.blinkL]]).toBe(0);
    const bone = head.skeleton.getBoneByName('head')!;
    const neck = head.skeleton.getBoneByName('neck')!;
    expect(bone.rotation.y + neck.rotation.y).toBeCloseTo(0.4, 6);
    // Pitch is clamped (9 rad would fold the head over).
    expect(Math.abs(bone.rotation.x + neck.rotation.x)).toBeLessThanOrEqual(0.9 + 1e-9);
    expect(stage.draws).toBe(drawsBefore + 1);
    // The same influence array every frame (no per-frame allocation there).
    c.render(rigWithBlendshapes({}, { faceFound: false, timestampMs: 1000 }));
    expect(head.morphTargetInfluences).toBe(influences);
    expect(c.debugState().faceFound).toBe('false');
    c.dispose();
  });

  it('with deferSetup mounts empty and attaches the figure in prepare()', async () => {
    const c = createMeshCharacter(id);
    c.mount(container, { deferSetup: true });
    const stage = stageModule.__stages.at(-1)!;
    expect(stage.scene.children).toHaveLength(0);
    expect(() => c.render(rigWithBlendshapes({ jawOpen: 1 }))).not.toThrow();
    expect(c.debugState().jawOpen).toBe(0);
    const a = c.prepare!();
    expect(c.prepare!()).toBe(a);
    await a;
    expect(headOf(stage.scene)).toBeTruthy();
    expect(stage.draws).toBeGreaterThan(0);
    c.render(rigWithBlendshapes({ jawOpen: 1 }));
    expect(c.debugState().jawOpen).toBe(1);
    c.dispose();
    await c.prepare!();
  });

  it('stops a prepare() that a dispose() overtook', async () => {
    const c = createMeshCharacter(id);
    c.mount(container, { deferSetup: true });
    const stage = stageModule.__stages.at(-1)!;
    const p = c.prepare!();
    c.dispose();
    await p;
    expect(stage.scene.children).toHaveLength(0);
  });
});
