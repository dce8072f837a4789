import { afterEach, describe, expect, it, vi } from 'vitest';
import { api, ApiError, apiUrl } from './client';

afterEach(() => vi.unstubAllGlobals());

describe('api client', () => {
  it('fills path parameters and query strings', () => {
    expect(apiUrl('/sets/{setId}', { setId: 3 })).toBe('/api/sets/3');
    expect(apiUrl('/sets/import', {}, { name: 'my set', x: undefined })).toBe('/api/sets/import?name=my+set');
    expect(() => apiUrl('/sets/{setId}')).toThrow(/missing path parameter setId/);
  });

  it("turns a 4xx into an ApiError carrying the server's detail", async () => {
    vi.stubGlobal('fetch', async () => new Response(JSON.stringify({ detail: 'expression set 9 does not exist' }), { status: 404 }));
    const err = await api.getSet(9).catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ApiError);
    expect((err as ApiError).status).toBe(404);
    expect((err as ApiError).message).toBe('Loading the expression set failed: expression set 9 does not exist');
  });

  it('says the server is unreachable when fetch itself fails', async () => {
    vi.stubGlobal('fetch', async () => {
      throw new TypeError('Failed to fetch');
    });
    await expect(api.listSets()).rejects.toThrow(/server is not reachable/);
  });

  it('sends JSON bodies and returns nothing for 204', async () => {
    const calls: RequestInit[] = [];
    vi.stubGlobal('fetch', async (_url: string, init: RequestInit) => {
      calls.push(init);
      return new Response(null, { status: 204 });
    });
    await expect(api.deleteRecording(5)).resolves.toBeUndefined();
    vi.stubGlobal('fetch', async (_url: string, init: RequestInit) => {
      calls.push(init);
      return new Response(JSON.stringify({ id: 1 }), { status: 201 });
    });
    await api.addExpression(2, 'wink');
    expect(calls[1].body).toBe('{"name":"wink"}');
    expect((calls[1].headers as Record<string, string>)['content-type']).toBe('application/json');
  });
});

describe('session renewal', () => {
  it('after a server restart, loads a page once for the new session and sends the request again', async () => {
    const urls: string[] = [];
    let launch = 1;
    vi.stubGlobal('fetch', async (url: string) => {
      urls.push(url);
      if (url === '/') {
        launch = 2; // the page's response carries the new launch's cookie
        return new Response('<!doctype html>', { status: 200 });
      }
      if (launch === 1) return new Response(JSON.stringify({ detail: 'reload Mimic' }), { status: 403, headers: { 'X-Mimic-Session': 'expired' } });
      return new Response(JSON.stringify([]), { status: 200 });
    });
    await expect(api.listSets()).resolves.toEqual([]);
    expect(urls).toEqual(['/api/sets', '/', '/api/sets']);
  });

  it('does not retry other refusals, and says what the server said', async () => {
    const urls: string[] = [];
    vi.stubGlobal('fetch', async (url: string) => {
      urls.push(url);
      return new Response(JSON.stringify({ detail: 'a request from another site is refused' }), { status: 403 });
    });
    await expect(api.listSets()).rejects.toThrow('Listing expression sets failed: a request from another site is refused');
    expect(urls).toEqual(['/api/sets']);
  });
});
