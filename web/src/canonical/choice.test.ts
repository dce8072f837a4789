import { describe, expect, it } from 'vitest';
import type { CanonicalModelList } from '../api/client';
import { resolveCanonical } from './choice';
import { faceExpressionInfo, ferInfo } from './modelInfo';

const BUILT_IN = { 'face-expression': faceExpressionInfo('/models/fe.onnx'), fer: ferInfo('/models/fer.onnx') };
const LABELS = ['anger', 'disgust', 'fear', 'joy', 'neutral', 'sadness', 'surprise'];
const listing = (over: Partial<CanonicalModelList> = {}): CanonicalModelList => ({
  models: [{ id: 'mine', name: 'Mine', labels: LABELS, url: '/api/canonical-models/mine/model', sha256: '0'.repeat(64), outputName: 'probabilities',
    input: { name: 'image', shape: ['batch', 1, 100, 100], layout: 'NCHW', range: 'grey / 255', crop: 'aligned' } }],
  problems: [{ file: 'broken.onnx.json', message: 'the sidecar is not readable JSON' }],
  ...over,
});
const never = () => Promise.reject(new Error('not called'));

describe('resolveCanonical', () => {
  it('built-in networks and off need no server', async () => {
    expect((await resolveCanonical('fer', BUILT_IN, never)).info?.id).toBe('fer');
    expect((await resolveCanonical('fer', BUILT_IN, never)).info?.crop).toBe('fer-box');
    expect(await resolveCanonical('off', BUILT_IN, never)).toEqual({ info: null, error: null });
  });
  it('a listed user model is fed its aligned crop from the server URL', async () => {
    const r = await resolveCanonical('user:mine', BUILT_IN, async () => listing());
    expect(r.error).toBeNull();
    expect([r.info?.url, r.info?.crop, r.info?.input]).toEqual(['/api/canonical-models/mine/model', 'aligned', 'nchw-grey-unit']);
  });
  it('a missing, broken or unreachable user model gives a message and no network', async () => {
    const gone = await resolveCanonical('user:old', BUILT_IN, async () => listing());
    expect(gone.info).toBeNull();
    expect(gone.error).toMatch(/"old" is not available.*Settings → Tracking/);
    const broken = await resolveCanonical('user:broken', BUILT_IN, async () => listing());
    expect(broken.error).toMatch(/broken.onnx.json: the sidecar is not readable JSON/);
    const down = await resolveCanonical('user:mine', BUILT_IN, () => Promise.reject(new Error('the Mimic server is not reachable')));
    expect(down).toEqual({ info: null, error: expect.stringMatching(/could not be listed: the Mimic server is not reachable/) });
  });
});
