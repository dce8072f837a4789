import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { LEFT_EYE_CONTOUR, RIGHT_BROW_TOP, RIGHT_EYE_CONTOUR, RIGHT_LOWER_LID, RIGHT_UPPER_LID } from '../../../features/landmarks';
import { BLENDSHAPE_NAMES, type BlendshapeName } from '../../../geometry/blendshapes';
import { readGraph } from '../../../testing/importGraph';
import { CANONICAL_EXPRESSIONS } from '../../types';
import { swapSide } from '../blendshapeMorphs';
import { STYLISED_LANDMARK_ANCHORS, STYLISED_LANDMARK_GROUPS, STYLISED_LANDMARK_INDICES } from './landmarks';
import { MAX_CONTROLS, MIN_CONTROLS, applyRigMapping, compileRigMapping, defineRig, isBlendshapeName, keyPoseInto, type StylisedRig } from './rig';
import { STYLISED_RIGS, stylisedRig } from './rigs';

const zeros = (): Record<BlendshapeName, number> => Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, 0])) as Record<BlendshapeName, number>;

function controlsFor(rig: StylisedRig, scores: Partial<Record<BlendshapeName, number>>, mirror = true): Record<string, number> {
  const out = applyRigMapping(compileRigMapping(rig, mirror), { ...zeros(), ...scores }, new Float32Array(rig.controlNames.length));
  return Object.fromEntries(rig.controlNames.map((n, i) => [n, out[i]]));
}

/** Controls above `min` for the scores. */
const risen = (rig: StylisedRig, scores: Partial<Record<BlendshapeName, number>>, mirror = true, min = 0.05) =>
  Object.entries(controlsFor(rig, scores, mirror))
    .filter(([, v]) => v > min)
    .map(([n]) => n);

describe.each(STYLISED_RIGS.map((r) => [r.id, r] as const))('%s rig', (_id, rig) => {
  it('has 12-30 unique artist-named controls, none of them a blendshape name, each over [0, 1]', () => {
    const names = rig.controls.map((c) => c.name);
    expect(names.length).toBeGreaterThanOrEqual(MIN_CONTROLS);
    expect(names.length).toBeLessThanOrEqual(MAX_CONTROLS);
    expect(new Set(names).size).toBe(names.length);
    expect(names).toEqual(rig.controlNames);
    for (const c of rig.controls) {
      expect(isBlendshapeName(c.name), c.name).toBe(false);
      expect(BLENDSHAPE_NAMES as readonly string[]).not.toContain(c.name);
      expect(c.range).toEqual([0, 1]);
      expect(c.doc.length).toBeGreaterThan(5);
      expect(rig.controlIndex[c.name]).toBe(names.indexOf(c.name));
    }
    expect(rig.displayName[0]).toBe(rig.displayName[0].toUpperCase());
    expect(stylisedRig(rig.id)).toBe(rig);
  });

  it('opens the jaw control with jawOpen, monotonically', () => {
    const jaw = rig.roles.jaw;
    let last = -1;
    for (let t = 0; t <= 1.0001; t += 0.1) {
      const v = controlsFor(rig, { jawOpen: t })[jaw];
      expect(v).toBeGreaterThanOrEqual(last);
      last = v;
    }
    expect(last).toBeGreaterThan(0.9);
    expect(controlsFor(rig, {})[jaw]).toBe(0);
  });

  it("mirrors sides as blendshapeMorphs: the performer's left drives the character's own right (screen-left)", () => {
    for (const bs of ['mouthSmileLeft', 'eyeBlinkLeft', 'browDownLeft'] as const) {
      const mirrored = risen(rig, { [bs]: 0.8 });
      expect(mirrored.length, bs).toBeGreaterThan(0);
      // Own-right controls rise, no own-left one does (centred controls may take both sides).
      expect(mirrored.some((n) => n.endsWith('R')), `${bs}: ${mirrored}`).toBe(true);
      expect(mirrored.filter((n) => n.endsWith('L')), bs).toEqual([]);
      const puppet = risen(rig, { [bs]: 0.8 }, false);
      expect(puppet.filter((n) => n.endsWith('R')), bs).toEqual([]);
      expect(puppet.some((n) => n.endsWith('L'))).toBe(true);
    }
    expect(risen(rig, { eyeBlinkLeft: 1 })).toContain(rig.roles.blinkR);
    expect(risen(rig, { eyeBlinkRight: 1 })).toContain(rig.roles.blinkL);
  });

  it("raises the smile controls with the performer's smile", () => {
    const smile = risen(rig, { mouthSmileLeft: 1, mouthSmileRight: 1 });
    expect(smile.length).toBeGreaterThanOrEqual(2);
    // Both sides, and every one rises monotonically with the smile.
    expect(smile.some((n) => n.endsWith('L')) && smile.some((n) => n.endsWith('R'))).toBe(true);
    let last = controlsFor(rig, {});
    for (let t = 0.1; t <= 1.0001; t += 0.1) {
      const now = controlsFor(rig, { mouthSmileLeft: t, mouthSmileRight: t });
      for (const n of smile) expect(now[n]).toBeGreaterThanOrEqual(last[n]);
      last = now;
    }
  });

  it('is monotone in every positively weighted channel, and mirroring is exactly a side swap', () => {
    for (const name of rig.controlNames) {
      for (const [bs, w] of rig.mapping[name].terms) {
        if (w <= 0) continue;
        let last = -1;
        for (let t = 0; t <= 1.0001; t += 0.25) {
          const v = controlsFor(rig, { [bs]: t }, false)[name];
          expect(v, `${name} ← ${bs}`).toBeGreaterThanOrEqual(last);
          last = v;
        }
        expect(last, `${name} ← ${bs}`).toBeGreaterThan(0);
        expect(controlsFor(rig, { [swapSide(bs)]: 0.7 }, true)[name]).toBeCloseTo(controlsFor(rig, { [bs]: 0.7 }, false)[name], 6);
      }
    }
  });

  it('stays in [0, 1] for extreme, negative and non-finite scores', () => {
    const m = compileRigMapping(rig);
    const out = new Float32Array(rig.controlNames.length);
    const cases: Record<string, number>[] = [
      Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, 1])),
      Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, 1e6])),
      Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, -1e6])),
      Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, Number.NaN])),
      Object.fromEntries(BLENDSHAPE_NAMES.map((n, i) => [n, i % 2 ? Number.POSITIVE_INFINITY : Number.NEGATIVE_INFINITY])),
      Object.fromEntries(BLENDSHAPE_NAMES.map((n, i) => [n, ((i * 7919) % 13) / 6 - 0.5])),
      {},
    ];
    for (const scores of cases) {
      expect(applyRigMapping(m, scores, out)).toBe(out);
      for (const v of out) {
        expect(Number.isFinite(v)).toBe(true);
        expect(v).toBeGreaterThanOrEqual(0);
        expect(v).toBeLessThanOrEqual(1);
      }
    }
    // A NaN channel counts as 0: it cannot stick the jaw open.
    applyRigMapping(m, { jawOpen: Number.NaN }, out);
    expect(out[rig.controlIndex[rig.roles.jaw]]).toBe(0);
  });

  it('reads scores by name or indexed like BLENDSHAPE_NAMES alike', () => {
    const m = compileRigMapping(rig);
    const indexed = Float32Array.from(BLENDSHAPE_NAMES, (_, i) => ((i * 37) % 11) / 10);
    const named = Object.fromEntries(BLENDSHAPE_NAMES.map((n, i) => [n, indexed[i]]));
    const a = applyRigMapping(m, indexed, new Float32Array(rig.controlNames.length));
    const b = applyRigMapping(m, named, new Float32Array(rig.controlNames.length));
    expect(Array.from(a)).toEqual(Array.from(b));
  });

  it('has a key pose per canonical expression: neutral all zero, the others several controls in [0, 1]', () => {
    const out = new Float32Array(rig.controlNames.length);
    for (const e of CANONICAL_EXPRESSIONS) {
      keyPoseInto(rig, e, out);
      const on = Array.from(out).filter((v) => v > 0);
      if (e === 'neutral') expect(on).toEqual([]);
      else expect(on.length, e).toBeGreaterThanOrEqual(3);
      for (const v of out) expect(v >= 0 && v <= 1).toBe(true);
    }
    keyPoseInto(rig, 'surprise', out, 0.5);
    const full = keyPoseInto(rig, 'surprise', new Float32Array(out.length));
    out.forEach((v, i) => expect(v).toBeCloseTo(full[i] / 2, 6));
    keyPoseInto(rig, 'surprise', out, Number.NaN);
    expect(Array.from(out).every((v) => v === 0)).toBe(true);
  });

  it('keeps its key poses distinct from each other', () => {
    const seen = new Set<string>();
    for (const e of CANONICAL_EXPRESSIONS) seen.add(Array.from(keyPoseInto(rig, e, new Float32Array(rig.controlNames.length))).join());
    expect(seen.size).toBe(CANONICAL_EXPRESSIONS.length);
  });
});

describe('STYLISED_RIGS', () => {
  it('are three characters with different control sets', () => {
    expect(STYLISED_RIGS.map((r) => r.id)).toEqual(['pip', 'grumbold', 'fennick']);
    const sets = STYLISED_RIGS.map((r) => r.controlNames.join());
    expect(new Set(sets).size).toBe(3);
  });
});

describe('defineRig', () => {
  const controls = Object.fromEntries(Array.from({ length: 12 }, (_, i) => [`shape${i}`, 'a test shape'])) as Record<string, string>;
  const mapping = Object.fromEntries(Object.keys(controls).map((n) => [n, [['jawOpen', 1]]])) as Record<string, [BlendshapeName, number][]>;
  const keyPoses = Object.fromEntries(CANONICAL_EXPRESSIONS.map((e) => [e, {}])) as Record<(typeof CANONICAL_EXPRESSIONS)[number], Record<string, number>>;
  const roles = { jaw: 'shape0', blinkL: 'shape1', blinkR: 'shape2' };
  const base = { id: 't', displayName: 'T', controls, mapping, keyPoses, roles };

  it('accepts a sound rig and refuses broken ones, saying why', () => {
    expect(() => defineRig(base)).not.toThrow();
    const bad = (spec: Partial<typeof base>, why: RegExp) => expect(() => defineRig({ ...base, ...spec })).toThrow(why);
    bad({ controls: { ...controls, jawOpen: 'copies ARKit' }, mapping: { ...mapping, jawOpen: [['jawOpen', 1]] } }, /"jawOpen" is a blendshape name/);
    bad({ controls: { a: 'x' }, mapping: { a: [['jawOpen', 1]] }, roles: { jaw: 'a', blinkL: 'a', blinkR: 'a' } }, /1 controls \(want 12-30\)/);
    bad({ mapping: { ...mapping, shape3: [['jawWide' as BlendshapeName, 1]] } }, /unknown blendshape "jawWide"/);
    bad({ keyPoses: { ...keyPoses, joy: { shape4: 1.5 } } }, /joy: shape4 = 1.5 is outside/);
    bad({ keyPoses: { ...keyPoses, neutral: { shape4: 0.2 } } }, /neutral must be all zero/);
    bad({ keyPoses: { ...keyPoses, fear: { nope: 0.2 } } }, /fear: unknown control "nope"/);
    bad({ roles: { ...roles, jaw: 'nope' } }, /role jaw names unknown control/);
  });
});

describe('stylised landmarks', () => {
  it('cover every group the features use, with the same MediaPipe indices', () => {
    const all = new Set(Object.values(STYLISED_LANDMARK_GROUPS).flat());
    expect([...all].sort((a, b) => a - b)).toEqual(STYLISED_LANDMARK_INDICES);
    for (const mp of all) expect(STYLISED_LANDMARK_ANCHORS.has(mp)).toBe(true);
    expect(STYLISED_LANDMARK_GROUPS.rightEyeContour).toEqual(RIGHT_EYE_CONTOUR);
    expect(STYLISED_LANDMARK_GROUPS.leftEyeContour).toEqual(LEFT_EYE_CONTOUR);
    expect(STYLISED_LANDMARK_GROUPS.rightBrowTop).toEqual(RIGHT_BROW_TOP);
  });

  it('anchor the eye contours on the lid edges: corners where the lids meet, the lid groups mid-lid', () => {
    expect(STYLISED_LANDMARK_ANCHORS.get(33)).toEqual({ part: 'lid', side: -1, lid: 'upper', along: 8 });
    expect(STYLISED_LANDMARK_ANCHORS.get(133)).toEqual({ part: 'lid', side: -1, lid: 'upper', along: 0 });
    for (const mp of RIGHT_UPPER_LID) expect(STYLISED_LANDMARK_ANCHORS.get(mp)).toMatchObject({ lid: 'upper', side: -1 });
    for (const mp of RIGHT_LOWER_LID) expect(STYLISED_LANDMARK_ANCHORS.get(mp)).toMatchObject({ lid: 'lower', side: -1 });
    expect(RIGHT_UPPER_LID.map((mp) => (STYLISED_LANDMARK_ANCHORS.get(mp) as { along: number }).along)).toEqual([3, 4, 5]);
    expect(STYLISED_LANDMARK_ANCHORS.get(291)).toEqual({ part: 'mouthCorner', side: 1 });
  });
});

describe('layers inside stylised/', () => {
  it('keeps three.js and the DOM out of the rig, landmark, design and build files', () => {
    const src = path.resolve(import.meta.dirname, '../../..');
    const graph = readGraph(src).filter((s) => s.file.startsWith('characters/mesh/stylised/'));
    const byFile = new Map(graph.map((s) => [s.file, s]));
    const three = new Set<string>();
    // A file "uses three" when it imports it, or imports a file that does.
    for (let changed = true; changed; ) {
      changed = false;
      for (const s of graph) {
        if (three.has(s.file)) continue;
        if (s.packages.includes('three') || s.imports.some((f) => three.has(f))) {
          three.add(s.file);
          changed = true;
        }
      }
    }
    const stem = (f: string) => path.basename(f, '.ts');
    expect([...three].map(stem).sort()).toEqual(['databaseRenderer', 'stylisedCharacter', 'stylisedFigure', 'stylisedGeometry']);
    for (const pure of ['rig', 'rigs', 'landmarks', 'pipRig', 'grumboldRig', 'fennickRig', 'design', 'pipDesign', 'grumboldDesign', 'fennickDesign', 'headShape', 'faceParts', 'faceMorphs']) {
      const s = byFile.get(`characters/mesh/stylised/${pure}.ts`);
      expect(s, pure).toBeDefined();
      expect(s!.code, pure).not.toMatch(/\b(document|window|HTMLElement|HTMLCanvasElement|OffscreenCanvas|requestAnimationFrame)\b/);
    }
  });
});
