/** The take client: the server's words in every error, raw bodies sent as they are, takes checked on load. */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { ApiError } from '../api/client';
import { takesApi } from './api';
import { TakeFormatError } from './validate';

afterEach(() => vi.unstubAllGlobals());
const VECTORS = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/take_v1.json'), 'utf8')) as { serialized: string };

function recordFetch(response: () => Response) {
  const calls: { url: string; init: RequestInit }[] = [];
  vi.stubGlobal('fetch', async (url: string, init: RequestInit) => {
    calls.push({ url, init });
    return response();
  });
  return calls;
}

describe('takesApi', () => {
  it("carries the server's detail in errors", async () => {
    recordFetch(() => new Response(JSON.stringify({ detail: 'take 3 is finished; frames can only be added while it is recording' }), { status: 409 }));
    const err = await takesApi.appendFrames(3, []).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ApiError);
    expect((err as ApiError).status).toBe(409);
    expect((err as ApiError).message).toBe('Saving the recorded frames failed: take 3 is finished; frames can only be added while it is recording');
  });

  it('sends chunks as JSON, imports as the file text, videos as raw bytes with their type', async () => {
    const calls = recordFetch(() => new Response(JSON.stringify({ id: 1 }), { status: 200 }));
    await takesApi.appendFrames(7, []);
    await takesApi.importTake('{"format":"mimic-take"}');
    await takesApi.putVideo(7, new Blob(['abc'], { type: 'video/webm' }));
    expect(calls.map((c) => [c.init.method, c.url])).toEqual([
      ['POST', '/api/takes/7/frames'],
      ['POST', '/api/takes/import'],
      ['PUT', '/api/takes/7/video'],
    ]);
    expect(calls[0].init.body).toBe('{"frames":[]}');
    expect(calls[1].init.body).toBe('{"format":"mimic-take"}');
    expect(calls[2].init.headers).toEqual({ 'content-type': 'video/webm' });
    expect(takesApi.exportUrl(7)).toBe('/api/takes/7/export.json');
  });

  it('checks a loaded take with the import rules', async () => {
    recordFetch(() => new Response(VECTORS.serialized, { status: 200 }));
    expect((await takesApi.get(1)).frames).toHaveLength(4);
    recordFetch(() => new Response('{"format":"mimic-take","schemaVersion":2}', { status: 200 }));
    await expect(takesApi.get(1)).rejects.toThrow(TakeFormatError);
  });
});
