/** TakeBuilder: FrameResults → a valid take, with the live track, chunks for the server and rounding. */
import { describe, expect, it } from 'vitest';
import { TAKE_DECIMALS } from './format';
import { TakeBuilder, roundTake } from './builder';
import { fakeFrame } from './testFrames';
import { TakeFormatError, parseTake, serializeTake, validateTake } from './validate';

const REC = { setId: 1, modelId: 4, setName: 'mine', labels: ['neutral', 'wink'], blocks: ['eq5', 'mesh', 'blendshapes'] };
const recog = (label: string) => ({ labels: REC.labels, posterior: label === 'wink' ? [0.1, 0.9] : [0.8, 0.2], label });

function builder(recognizer: typeof REC | null = REC) {
  return new TakeBuilder({
    name: 'take 1',
    source: { kind: 'camera', label: 'FaceTime HD' },
    character: { kind: 'cutout', id: 'fox' },
    recognizer,
    createdAt: '2026-12-14T10:00:00.000Z',
  });
}

describe('TakeBuilder', () => {
  it('times frames from the first one, rounds every value, and drops timestamps that do not increase', () => {
    const b = builder();
    expect(b.push(fakeFrame(5000, { recognition: recog('neutral') }))).not.toBeNull();
    b.push(fakeFrame(5033.3333333, { recognition: recog('neutral') }));
    expect(b.push(fakeFrame(5033.3333333))).toBeNull(); // repeated
    expect(b.push(fakeFrame(4000))).toBeNull(); // went back
    b.push(fakeFrame(5066.6666667, { recognition: recog('wink') }));
    expect(b.droppedFrames).toBe(2);
    expect(b.frames.map((f) => f.tMs)).toEqual([0, 33.33333, 66.66667]);
    const f = b.frames[0];
    const decimals = (v: number) => (String(v).split('.')[1] ?? '').length;
    for (const v of [...f.landmarks!, ...f.blendshapes!, ...f.matrix!, ...f.rigBlendshapes!]) expect(decimals(v)).toBeLessThanOrEqual(TAKE_DECIMALS);
    expect(f.matrix![12]).toBe(0.12346);
    expect(Object.is(f.headPose!.rollRad, 0)).toBe(true); // 1e-7 rounds to +0, never -0
    expect(f.rig!.headYawRad).toBe(0.1);
    expect(f.landmarks).toHaveLength(478 * 3);
    expect(f.posterior).toEqual([0.8, 0.2]);
  });

  it('measures fps as the median interval (a dropped frame does not change it) and lasts one frame past the last', () => {
    const b = builder(null);
    for (const t of [0, 33.3, 66.7, 100, 166.7, 200]) b.push(fakeFrame(t));
    expect(b.fps).toBeCloseTo(30, 0);
    expect(b.durationMs).toBeCloseTo(200 + 33.3, 1);
    const single = builder(null);
    single.push(fakeFrame(10));
    expect(single.fps).toBe(30);
    expect(single.durationMs).toBeCloseTo(1000 / 30, 4);
  });

  it('builds the live track from the recognizer labels, frames without a label counting as neutral', () => {
    const b = builder();
    b.push(fakeFrame(0, { recognition: recog('neutral') }));
    b.push(fakeFrame(40, { recognition: recog('wink') }));
    b.push(fakeFrame(80, { recognition: recog('wink') }));
    b.push(fakeFrame(120, { face: false }));
    b.push(fakeFrame(160, { recognition: recog('wink') }));
    const track = b.track();
    expect(track).toEqual({
      labels: ['neutral', 'wink'],
      segments: [
        { startMs: 0, endMs: 40, label: 'neutral' },
        { startMs: 40, endMs: 120, label: 'wink' },
        { startMs: 120, endMs: 160, label: 'neutral' },
        { startMs: 160, endMs: 200, label: 'wink' },
      ],
      origin: 'live',
      modelId: 4,
    });
    // The face-less frame keeps no per-face data.
    expect(b.frames[3]).toMatchObject({ face: false, landmarks: null, blendshapes: null, posterior: null, label: null });
  });

  it('without a recognizer follows the canonical network, or holds one neutral segment', () => {
    const c = builder(null);
    c.push(fakeFrame(0, { canonicalLabel: 'joy' }));
    c.push(fakeFrame(50, { canonicalLabel: 'joy' }));
    c.push(fakeFrame(100, { canonicalLabel: 'surprise' }));
    expect(c.track().segments).toEqual([
      { startMs: 0, endMs: 100, label: 'joy' },
      { startMs: 100, endMs: 150, label: 'surprise' },
    ]);
    expect(c.track().labels).toContain('neutral');
    const n = builder(null);
    n.push(fakeFrame(0));
    n.push(fakeFrame(50));
    expect(n.track()).toEqual({ labels: ['neutral'], segments: [{ startMs: 0, endMs: 100, label: 'neutral' }], origin: 'live', modelId: null });
  });

  it("records the frame's decided expression: the blended posterior, a held label, the rest-pose label as neutral", () => {
    const b = builder();
    const blended = fakeFrame(0, { recognition: recog('neutral') });
    const posterior = Float64Array.of(0.3, 0.7);
    b.push({ ...blended, expression: { label: 'wink', source: 'blend', labels: REC.labels, posterior, held: false } });
    b.push({ ...fakeFrame(33), expression: { label: 'wink', source: 'custom', labels: REC.labels, posterior, held: true } });
    expect(b.frames.map((f) => [f.label, f.posterior])).toEqual([['wink', [0.3, 0.7]], ['wink', [0.3, 0.7]]]);
    expect(b.track().segments.map((s) => s.label)).toEqual(['wink']);
    const c = builder(null);
    const atRest = fakeFrame(0, { canonicalLabel: 'joy' });
    c.push({ ...atRest, expression: { ...atRest.expression, label: 'neutral' } });
    c.push(fakeFrame(50, { canonicalLabel: 'surprise' }));
    expect(c.frames.map((f) => f.canonical?.label)).toEqual(['neutral', 'surprise']);
    expect(c.track().segments.map((s) => s.label)).toEqual(['neutral', 'surprise']);
  });

  it('drops a posterior that is not in the recognizer label order (a model swapped mid-take)', () => {
    const b = builder();
    b.push(fakeFrame(0, { recognition: { labels: ['neutral', 'smile'], posterior: [0.5, 0.5], label: 'smile' } }));
    expect(b.frames[0].posterior).toBeNull();
    expect(b.frames[0].label).toBeNull();
  });

  it('hands out each frame once in chunks, and takes a failed chunk back', () => {
    const b = builder(null);
    b.push(fakeFrame(0));
    b.push(fakeFrame(33));
    expect(b.drainChunk().map((f) => f.tMs)).toEqual([0, 33]);
    expect(b.drainChunk()).toEqual([]);
    b.push(fakeFrame(66));
    const chunk = b.drainChunk();
    expect(chunk.map((f) => f.tMs)).toEqual([66]);
    b.requeue(chunk.length);
    b.push(fakeFrame(99));
    expect(b.pendingCount).toBe(2);
    expect(b.drainChunk().map((f) => f.tMs)).toEqual([66, 99]);
  });

  it('produces a valid take that survives serialise → parse unchanged', () => {
    const b = builder();
    for (let i = 0; i < 20; i++) b.push(fakeFrame(1000 + i * 33.3667, { features: true, jawOpen: i / 20, recognition: recog(i > 10 ? 'wink' : 'neutral'), canonicalLabel: 'joy' }));
    const take = b.toTake();
    expect(validateTake(take)).toEqual(take);
    expect(take.source).toEqual({ kind: 'camera', label: 'FaceTime HD', widthPx: 640, heightPx: 480 });
    expect(take.frames[0].features!.eq5).toHaveLength(10);
    const text = serializeTake(take);
    expect(parseTake(text)).toEqual(take);
    expect(serializeTake(parseTake(text))).toBe(text);
  });

  it('refuses to make a take of nothing', () => {
    expect(() => builder().toTake()).toThrow(TakeFormatError);
    expect(() => builder().toTake()).toThrow(/the take is empty/);
  });

  it('rounds to TAKE_DECIMALS places', () => {
    expect(roundTake(0.123456789)).toBe(0.12346);
    expect(Object.is(roundTake(-0.000001), 0)).toBe(true);
  });
});
