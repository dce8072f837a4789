// The face-model client (client.ts) against a scripted worker: load status, one live frame in
// flight with the newest waiting, promise requests, and failures that reach every caller.
import { describe, expect, it } from 'vitest';
import { FaceModelClient, type FaceModelStatus } from './client';
import type { FaceModelInfo, FromFaceModelWorker, ToFaceModelWorker } from './protocol';

/** A Worker stand-in: records what it was sent; the test answers by hand. */
class ScriptedWorker {
  sent: ToFaceModelWorker[] = [];
  onmessage: ((ev: MessageEvent<FromFaceModelWorker>) => void) | null = null;
  onerror: ((ev: ErrorEvent) => void) | null = null;
  postMessage(m: ToFaceModelWorker) {
    this.sent.push(m);
  }
  terminate() {}
  reply(m: FromFaceModelWorker) {
    this.onmessage?.({ data: m } as MessageEvent<FromFaceModelWorker>);
  }
  decodes() {
    return this.sent.filter((m): m is Extract<ToFaceModelWorker, { type: 'decode' }> => m.type === 'decode');
  }
}

const INFO: FaceModelInfo = {
  preset: 'test', nId: 2, nExp: 3, nVertices: 1, blendshapeNames: [], reference: new Float32Array(3), triangles: null,
  hasLandmarkModel: true, linearDeltas: null, linearError: 'no linear.bin',
};
const timings = { expressionMs: 0.3, decodeMs: 0.2, totalMs: 0.5 };
const flush = () => new Promise((r) => setTimeout(r, 0));

function setup() {
  const worker = new ScriptedWorker();
  const client = new FaceModelClient('/models/face/vae.json', null, '/wasm/ort/', 'worker', () => worker as unknown as Worker);
  const statuses: FaceModelStatus['kind'][] = [];
  client.onStatus((s) => statuses.push(s.kind));
  return { worker, client, statuses };
}

describe('FaceModelClient', () => {
  it('starts the worker once and reports loading → ready', async () => {
    const { worker, client, statuses } = setup();
    const ready = client.start();
    client.start();
    expect(worker.sent.filter((m) => m.type === 'init')).toHaveLength(1);
    worker.reply({ type: 'ready', info: INFO });
    await expect(ready).resolves.toBe(INFO);
    expect(statuses).toEqual(['loading', 'ready']);
  });

  it('keeps one live frame in flight: the newest waits, the ones it replaces are dropped', async () => {
    const { worker, client } = setup();
    client.start();
    worker.reply({ type: 'ready', info: INFO });
    const seen: number[] = [];
    const offer = (v: number) => client.offerLive({ kind: 'code', zExp: Float32Array.of(v, 0, 0) }, (f) => seen.push(f.vertices[0]));
    offer(1);
    offer(2);
    offer(3);
    expect(worker.decodes()).toHaveLength(1);
    expect(client.droppedFrames).toBe(1);
    const first = worker.decodes()[0];
    worker.reply({ type: 'vertices', id: first.id, vertices: Float32Array.of(1, 0, 0), zExp: new Float32Array(3), timings });
    await flush();
    // The waiting frame is the newest one (3), sent the moment the first came back.
    expect(worker.decodes()).toHaveLength(2);
    const second = worker.decodes()[1];
    expect(second.expression.kind === 'code' && second.expression.zExp[0]).toBe(3);
    worker.reply({ type: 'vertices', id: second.id, vertices: Float32Array.of(3, 0, 0), zExp: new Float32Array(3), timings });
    await flush();
    expect(seen).toEqual([1, 3]);
    expect(client.stats.summary().find((s) => s.stage === 'model')?.count).toBe(2);
  });

  it('answers requests by id, errors included', async () => {
    const { worker, client } = setup();
    client.start();
    worker.reply({ type: 'ready', info: INFO });
    const a = client.decode({ kind: 'weights', weights: new Float32Array(52) });
    const b = client.encodeIdentity(new Float32Array(3));
    await flush();
    const [da, eb] = [worker.sent.find((m) => m.type === 'decode')!, worker.sent.find((m) => m.type === 'encodeIdentity')!];
    worker.reply({ type: 'identityCode', id: (eb as { id: number }).id, zId: Float32Array.of(7, 8) });
    worker.reply({ type: 'error', id: (da as { id: number }).id, message: 'decoder: input z_id has 3 numbers' });
    await expect(b).resolves.toEqual(Float32Array.of(7, 8));
    await expect(a).rejects.toThrow('decoder: input z_id has 3 numbers');
  });

  it('a model that cannot load fails every waiting caller with the reason, and later ones at once', async () => {
    const { worker, client, statuses } = setup();
    const ready = client.start();
    const pending = client.decode({ kind: 'weights', weights: new Float32Array(52) });
    worker.reply({ type: 'unavailable', message: 'Semantic face model unavailable: /models/face/vae.json is missing (HTTP 404)' });
    await expect(ready).rejects.toThrow(/vae.json is missing/);
    await expect(pending).rejects.toThrow(/vae.json is missing/);
    await expect(client.encodeIdentity(new Float32Array(3))).rejects.toThrow(/vae.json is missing/);
    expect(statuses).toEqual(['loading', 'unavailable']);
    // Live frames are ignored rather than queued for a model that is not there.
    client.offerLive({ kind: 'code', zExp: new Float32Array(3) }, () => {});
    expect(worker.decodes()).toHaveLength(0);
  });

  it('says when the worker itself cannot start', async () => {
    const client = new FaceModelClient('/x/vae.json', null, '/wasm/ort/', 'worker', () => {
      throw new Error('workers are disabled');
    });
    await expect(client.start()).rejects.toThrow(/the worker did not start \(workers are disabled\)/);
    expect(client.status.kind).toBe('unavailable');
  });

  it('copies the identity it is given (the caller may reuse its array)', () => {
    const { worker, client } = setup();
    client.start();
    const z = Float32Array.of(1, 2);
    client.setIdentity(z);
    z[0] = 9;
    const sent = worker.sent.find((m) => m.type === 'setIdentity') as { zId: Float32Array };
    expect(Array.from(sent.zId)).toEqual([1, 2]);
  });
});
