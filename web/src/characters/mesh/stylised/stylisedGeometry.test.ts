import { Vector3, type BufferAttribute } from 'three';
import { describe, expect, it } from 'vitest';
import { CANONICAL_EXPRESSIONS, type CanonicalExpression } from '../../types';
import type { StylisedDesign } from './design';
import { STYLISED_LANDMARK_GROUPS, STYLISED_LANDMARK_INDICES, type StylisedLandmarkGroup } from './landmarks';
import { keyPoseInto } from './rig';
import { STYLISED_DESIGNS } from './stylisedCharacter';
import { FIGURE_POSE, StylisedFigure } from './stylisedFigure';
import { buildHeadData, buildHeadGeometry, headData, landmarkPositionsInto, prepareHeadData } from './stylisedGeometry';
import { LandmarkReader } from '../../../testing/landmarkReader';

/** Landmark positions (head space, y up) of a design at some control values. */
class Face extends LandmarkReader {
  constructor(design: StylisedDesign, controls: ArrayLike<number>) {
    super(landmarkPositionsInto(headData(design), controls, new Float32Array(STYLISED_LANDMARK_INDICES.length * 3)), 3, false);
  }
}

function pose(design: StylisedDesign, e: CanonicalExpression): Face {
  return new Face(design, keyPoseInto(design.rig, e, new Float32Array(design.rig.controlNames.length)));
}

function only(design: StylisedDesign, control: string, value = 1): Face {
  const c = new Float32Array(design.rig.controlNames.length);
  c[design.rig.controlNames.indexOf(control)] = value;
  return new Face(design, c);
}

describe.each(STYLISED_DESIGNS.map((d) => [d.rig.id, d] as const))('%s geometry', (_id, design) => {
  const data = headData(design);
  const geometry = buildHeadGeometry(data);
  const base = geometry.getAttribute('position') as BufferAttribute;
  const morphs = geometry.morphAttributes.position as BufferAttribute[];
  const rig = design.rig;
  const rest = new Face(design, new Float32Array(rig.controlNames.length));

  it('carries one relative morph target per rig control, named as the control, in rig order', () => {
    expect(geometry.morphTargetsRelative).toBe(true);
    expect(morphs.map((m) => m.name)).toEqual([...rig.controlNames]);
    for (const m of morphs) expect(m.count).toBe(base.count);
    const figure = new StylisedFigure(design, data);
    expect(Object.keys(figure.head.morphTargetDictionary!)).toEqual([...rig.controlNames]);
    expect(figure.head.morphTargetDictionary!).toEqual(rig.controlIndex);
    expect(figure.head.morphTargetInfluences).toHaveLength(rig.controlNames.length);
    figure.dispose();
  });

  it('has finite geometry, in-range indices and a visible displacement for every control', () => {
    expect((base.array as Float32Array).every(Number.isFinite)).toBe(true);
    const index = geometry.getIndex()!;
    let maxIndex = 0;
    for (let i = 0; i < index.count; i++) maxIndex = Math.max(maxIndex, index.getX(i));
    expect(maxIndex).toBeLessThan(base.count);
    for (const m of morphs) {
      const a = m.array as Float32Array;
      expect(a.every(Number.isFinite), m.name).toBe(true);
      let max = 0;
      for (const v of a) max = Math.max(max, Math.abs(v));
      expect(max, m.name).toBeGreaterThan(0.01);
    }
  });

  it('moves only its own side for one-sided …L / …R controls (own left = +x)', () => {
    // A jaw slide "L" is a direction, not a side: it moves the whole jaw.
    const oneSided = rig.controlNames.filter((n) => /[LR]$/.test(n) && design.morphs[n].every((e) => 'side' in e && e.side !== 0));
    expect(oneSided.length).toBeGreaterThanOrEqual(8);
    for (const name of oneSided) {
      const m = morphs[rig.controlIndex[name]];
      let plus = 0;
      let minus = 0;
      for (let i = 0; i < m.count; i++) {
        const d = Math.hypot(m.getX(i), m.getY(i), m.getZ(i));
        if (base.getX(i) > 0.02) plus += d;
        else if (base.getX(i) < -0.02) minus += d;
      }
      const [mine, other] = name.endsWith('L') ? [plus, minus] : [minus, plus];
      expect(mine, name).toBeGreaterThan(3 * other);
    }
  });

  it('is skinned to a root → neck → head skeleton, with a bone named "head"', () => {
    const figure = new StylisedFigure(design, data);
    const bones = figure.head.skeleton.bones;
    expect(bones.map((b) => b.name)).toEqual(['root', 'neck', 'head']);
    expect(figure.head.skeleton.getBoneByName('head')).toBe(figure.bones.head);
    expect(figure.bones.head.parent).toBe(figure.bones.neck);
    const idx = geometry.getAttribute('skinIndex') as BufferAttribute;
    const w = geometry.getAttribute('skinWeight') as BufferAttribute;
    let onHead = 0;
    let onNeck = 0;
    for (let i = 0; i < w.count; i++) {
      expect(w.getX(i) + w.getY(i) + w.getZ(i) + w.getW(i)).toBeCloseTo(1, 5);
      expect(Math.max(idx.getX(i), idx.getY(i), idx.getZ(i), idx.getW(i))).toBeLessThan(bones.length);
      if (w.getZ(i) === 1) onHead++;
      if (w.getY(i) > 0.5) onNeck++;
    }
    expect(onHead).toBeGreaterThan(0.8 * w.count);
    expect(onNeck).toBeGreaterThan(0);
    // The eyes ride the head bone.
    for (const eye of figure.eyes) expect(eye.parent).toBe(figure.bones.head);
    figure.dispose();
  });

  it('turns the head on its bones, clamped, and leaves the shoulders put', () => {
    const figure = new StylisedFigure(design, data);
    const nose = data.landmarkVertex.get(STYLISED_LANDMARK_GROUPS.noseBottom[0])!;
    let shoulder = 0;
    for (let i = 0; i < data.skinWeight.length / 4; i++) if (data.skinWeight[4 * i] > 0.99) shoulder = i;
    const at = (v: number) => {
      figure.object.updateMatrixWorld(true);
      return figure.head.getVertexPosition(v, new Vector3());
    };
    const restNose = at(nose);
    const restShoulder = at(shoulder);
    // Yaw + turns the face to screen-right.
    figure.setHeadRotation(0, 0.5, 0);
    expect(at(nose).x).toBeGreaterThan(restNose.x + 0.1);
    expect(at(shoulder).distanceTo(restShoulder)).toBeLessThan(1e-5);
    // Pitch + raises the chin: the nose moves up.
    figure.setHeadRotation(0.4, 0, 0);
    expect(at(nose).y).toBeGreaterThan(restNose.y + 0.05);
    figure.setHeadRotation(0, 50, 0);
    const clamped = figure.bones.head.rotation.y + figure.bones.neck.rotation.y;
    expect(clamped).toBeCloseTo(FIGURE_POSE.maxAngle, 6);
    figure.setHeadRotation(Number.NaN, Number.NaN, Number.NaN);
    expect(at(nose).distanceTo(restNose)).toBeLessThan(1e-5);
    figure.setGaze(1, 0);
    expect(figure.eyes[0].rotation.y).toBeCloseTo(design.eye.yawRad + FIGURE_POSE.gazeYaw, 6);
    figure.dispose();
  });

  it('puts every landmark on its own valid vertex, and the CPU morph agrees with three.js', () => {
    const count = data.position.length / 3;
    const used = new Set<number>();
    for (const mp of STYLISED_LANDMARK_INDICES) {
      const v = data.landmarkVertex.get(mp)!;
      expect(Number.isInteger(v) && v >= 0 && v < count, `landmark ${mp}`).toBe(true);
      used.add(v);
    }
    expect(used.size).toBe(STYLISED_LANDMARK_INDICES.length);
    const controls = keyPoseInto(rig, 'surprise', new Float32Array(rig.controlNames.length));
    const cpu = landmarkPositionsInto(data, controls, new Float32Array(STYLISED_LANDMARK_INDICES.length * 3));
    const figure = new StylisedFigure(design, data);
    figure.setControls(controls);
    figure.object.position.set(0, 0, 0);
    figure.object.updateMatrixWorld(true);
    STYLISED_LANDMARK_INDICES.forEach((mp, k) => {
      const p = figure.head.getVertexPosition(data.landmarkVertex.get(mp)!, new Vector3());
      expect(p.distanceTo(new Vector3(cpu[3 * k], cpu[3 * k + 1], cpu[3 * k + 2]))).toBeLessThan(1e-4);
    });
    figure.dispose();
  });

  it('lays the landmarks out like a face at rest', () => {
    expect(rest.browY()).toBeGreaterThan(rest.meanY('leftUpperLid'));
    expect(rest.meanY('leftUpperLid')).toBeGreaterThan(rest.meanY('leftLowerLid'));
    expect(rest.meanY('leftLowerLid')).toBeGreaterThan(rest.y(rest.one('noseBottom')));
    expect(rest.y(rest.one('noseTop'))).toBeGreaterThan(rest.y(rest.one('noseBottom')));
    expect(rest.y(rest.one('noseBottom'))).toBeGreaterThan(rest.y(rest.one('upperLipTop')));
    expect(rest.y(rest.one('upperLipTop'))).toBeGreaterThan(rest.y(rest.one('lowerLipBottom')));
    expect(rest.y(rest.one('upperLipInner'))).toBeCloseTo(rest.y(rest.one('lowerLipInner')), 6);
    // Own left is +x.
    expect(rest.x(rest.one('mouthCornerLeft'))).toBeGreaterThan(0);
    expect(rest.x(rest.one('noseWingLeft'))).toBeGreaterThan(rest.x(rest.one('noseWingRight')));
    expect(rest.x(STYLISED_LANDMARK_GROUPS.leftEyeContour[0])).toBeGreaterThan(rest.x(STYLISED_LANDMARK_GROUPS.leftEyeContour[8]));
    expect(rest.lidGap('left')).toBeGreaterThan(0.02);
  });

  it('moves the landmarks with the controls that should move them', () => {
    const jaw = only(design, rig.roles.jaw);
    const drop = rest.y(rest.one('lowerLipBottom')) - jaw.y(rest.one('lowerLipBottom'));
    expect(drop).toBeGreaterThan(0.05);
    expect(Math.abs(jaw.y(rest.one('upperLipTop')) - rest.y(rest.one('upperLipTop')))).toBeLessThan(0.25 * drop);
    expect(rest.y(rest.one('lowerLipInner')) - jaw.y(rest.one('lowerLipInner'))).toBeGreaterThan(0.05);
    for (const name of rig.controlNames) {
      // A jaw slide carries the lower lip its way.
      const slide = design.morphs[name].find((e) => e.kind === 'jawSlide');
      if (slide?.kind === 'jawSlide' && slide.dx !== 0) {
        const moved = only(design, name).x(rest.one('lowerLipBottom')) - rest.x(rest.one('lowerLipBottom'));
        expect(Math.sign(moved), name).toBe(Math.sign(slide.dx));
        expect(Math.abs(moved), name).toBeGreaterThan(0.5 * Math.abs(slide.dx));
      }
    }
    const blink = only(design, rig.roles.blinkL);
    expect(blink.lidGap('left')).toBeLessThan(0.15 * rest.lidGap('left'));
    expect(blink.lidGap('right')).toBeCloseTo(rest.lidGap('right'), 6);
  });

  it('key poses move the landmarks as the expressions should', () => {
    const surprise = pose(design, 'surprise');
    expect(surprise.browY()).toBeGreaterThan(rest.browY() + 0.03);
    expect(surprise.y(rest.one('lowerLipBottom'))).toBeLessThan(rest.y(rest.one('lowerLipBottom')) - 0.04);
    expect(surprise.lidGap('left')).toBeGreaterThan(rest.lidGap('left'));
    expect(surprise.lidGap('right')).toBeGreaterThan(rest.lidGap('right'));

    const joy = pose(design, 'joy');
    expect(joy.mouthWidth()).toBeGreaterThan(rest.mouthWidth() + 0.02);
    expect(joy.cornerY()).toBeGreaterThan(rest.cornerY() + 0.02);

    const anger = pose(design, 'anger');
    expect(anger.innerBrowY()).toBeLessThan(rest.innerBrowY() - 0.03);

    const sadness = pose(design, 'sadness');
    expect(sadness.innerBrowY()).toBeGreaterThan(rest.innerBrowY() + 0.03);
    expect(sadness.cornerY()).toBeLessThan(rest.cornerY() - 0.02);

    const disgust = pose(design, 'disgust');
    expect(disgust.y(rest.one('upperLipTop'))).toBeGreaterThan(rest.y(rest.one('upperLipTop')) + 0.01);
    expect(disgust.y(rest.one('noseBottom'))).toBeGreaterThan(rest.y(rest.one('noseBottom')) + 0.005);

    const fear = pose(design, 'fear');
    expect(fear.browY()).toBeGreaterThan(rest.browY() + 0.02);
    expect(fear.lidGap('left')).toBeGreaterThan(rest.lidGap('left'));
    expect(fear.mouthWidth()).toBeGreaterThan(rest.mouthWidth() + 0.02);

    const neutral = pose(design, 'neutral');
    expect(neutral.browY()).toBe(rest.browY());
    // Each expression is its own face.
    const shapes = CANONICAL_EXPRESSIONS.map((e) => pose(design, e)).map((f) => [f.browY(), f.mouthWidth(), f.cornerY(), f.lidGap('left'), f.y(rest.one('lowerLipBottom'))].map((v) => v.toFixed(3)).join());
    expect(new Set(shapes).size).toBe(CANONICAL_EXPRESSIONS.length);
  });

  it('is deterministic: a second build gives the same arrays', () => {
    // Element by element: vitest's deep equality is slow on arrays this long.
    const same = (a: ArrayLike<number>, b: ArrayLike<number>) => a.length === b.length && Array.prototype.every.call(a, (v: number, i: number) => v === b[i]);
    const again = buildHeadData(design);
    // A boolean, not expect(again).not.toBe(data), which formats both builds (seconds).
    expect(again === data).toBe(false);
    for (const key of ['position', 'normal', 'color', 'index', 'skinIndex', 'skinWeight'] as const) expect(same(again[key], data[key]), key).toBe(true);
    again.morphs.forEach((m, i) => expect(same(m, data.morphs[i]), rig.controlNames[i]).toBe(true));
    expect([...again.landmarkVertex]).toEqual([...data.landmarkVertex]);
  });
});

describe('the three designs', () => {
  const byId = Object.fromEntries(STYLISED_DESIGNS.map((d) => [d.rig.id, d]));
  const { pip, grumbold, fennick } = byId;

  it('have deliberately different proportions', () => {
    // Pip: the biggest eyes and the smallest mouth, relative to the head.
    const eyeRatio = (d: StylisedDesign) => d.eye.radius / d.head.rx;
    const mouthRatio = (d: StylisedDesign) => d.mouth.width / d.head.rx;
    expect(eyeRatio(pip)).toBeGreaterThan(2 * Math.max(eyeRatio(grumbold), eyeRatio(fennick)));
    expect(mouthRatio(pip)).toBeLessThan(0.5 * Math.min(mouthRatio(grumbold), mouthRatio(fennick)));
    // Grumbold: the longest jaw and the heaviest brows.
    expect(grumbold.head.ryBottom / grumbold.head.ryTop).toBeGreaterThan(1.3);
    expect(grumbold.brow.thickness).toBeGreaterThan(2 * Math.max(pip.brow.thickness, fennick.brow.thickness));
    // Fennick: a snout standing far out of the face, and tall ears.
    const snout = Math.max(...fennick.head.bumps.map((b) => b.height));
    expect(snout).toBeGreaterThan(0.4);
    expect(Math.max(...pip.head.bumps.map((b) => b.height), ...grumbold.head.bumps.map((b) => b.height))).toBeLessThan(0.2);
    expect(fennick.ears?.shape).toBe('cone');
  });

  it('build in slices when asked, concurrent callers sharing one build that the cache keeps', async () => {
    // A copy under another id, so the page cache has not built it yet.
    const copy: StylisedDesign = { ...pip, rig: { ...pip.rig, id: 'pip-sliced' } };
    let pauses = 0;
    const pause = async () => void pauses++;
    const [a, b] = await Promise.all([prepareHeadData(copy, pause, 0), prepareHeadData(copy, pause, 0)]);
    expect(a).toBe(b);
    expect(pauses).toBeGreaterThan(5);
    expect(headData(copy)).toBe(a);
    expect(a.position).toEqual(headData(pip).position);
  });
});
