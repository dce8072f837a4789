/**
 * Only Mimic's own page reaches its server, in a real browser with real cookies: while the user has
 * Mimic open (so the browser holds its session cookie), pages on other sites — one on another name
 * (cross-site) and one on another port of the same address (same-site: cookies go along, Origin
 * still differs) — send the simple requests a page may send without asking (text/plain and form
 * posts, no-cors fetches, images). Nothing they send stores or changes anything, and Mimic's page
 * keeps working.
 */
import { expect, test } from '@playwright/test';
import fs from 'node:fs';
import http from 'node:http';
import type { AddressInfo } from 'node:net';
import path from 'node:path';

const ROOT = path.resolve(import.meta.dirname, '..');
const TAKE = JSON.parse(fs.readFileSync(path.join(ROOT, 'tests', 'vectors', 'take_v1.json'), 'utf8')).serialized as string;

/** An attacker's page that fires every request it can at `mimic` and then says it is done. */
function attackerPage(mimic: string): string {
  return `<!doctype html><html><body>
<form id="form" method="post" action="${mimic}/api/sets" enctype="text/plain" target="sink"><input name='{"name":"owned-form","x":"' value='"}'></form>
<iframe name="sink"></iframe>
<img src="${mimic}/api/sets/1/export">
<script>
(async () => {
  const tries = [
    fetch('${mimic}/api/sets', { method: 'POST', mode: 'no-cors', headers: { 'content-type': 'text/plain' }, body: '{"name":"owned-fetch"}' }),
    fetch('${mimic}/api/takes/import', { method: 'POST', mode: 'no-cors', headers: { 'content-type': 'text/plain' }, body: ${JSON.stringify(TAKE)} }),
    fetch('${mimic}/api/sets/1', { method: 'DELETE', mode: 'no-cors' }),
    fetch('${mimic}/api/face-data/performers/1/sessions', { method: 'POST', mode: 'no-cors' }),
    fetch('${mimic}/api/sets', { credentials: 'include' }).then((r) => r.text()).then((t) => { window.readBack = t; }),
  ];
  await Promise.allSettled(tries);
  document.getElementById('form').submit();
  await new Promise((r) => setTimeout(r, 500));
  document.title = 'done';
})();
</script></body></html>`;
}

async function serve(html: string): Promise<http.Server> {
  const server = http.createServer((_req, res) => {
    res.writeHead(200, { 'content-type': 'text/html' });
    res.end(html);
  });
  await new Promise<void>((resolve) => server.listen(0, '127.0.0.1', resolve));
  return server;
}

test('pages on other sites can neither change nor read anything, and Mimic keeps working', async ({ page, context, baseURL }) => {
  await page.goto('/');
  const list = async () => page.evaluate(async () => ({
    sets: await (await fetch('/api/sets')).json(),
    takes: await (await fetch('/api/takes')).json(),
  }));
  const before = await list();
  expect(Array.isArray(before.sets)).toBe(true);

  const evil = await serve(attackerPage(baseURL!));
  try {
    const port = (evil.address() as AddressInfo).port;
    // localhost vs 127.0.0.1: another site. 127.0.0.1 on another port: the same site, another origin.
    for (const origin of [`http://localhost:${port}`, `http://127.0.0.1:${port}`]) {
      const attacker = await context.newPage();
      await attacker.goto(`${origin}/evil.html`);
      await expect(attacker).toHaveTitle('done', { timeout: 30_000 });
      expect(await attacker.evaluate(() => (window as { readBack?: string }).readBack)).toBeUndefined();
      await attacker.close();
    }
  } finally {
    evil.close();
  }

  expect(await list()).toEqual(before);
  // Mimic's own page still creates and deletes as before.
  const created = await page.evaluate(async () => {
    const res = await fetch('/api/sets', { method: 'POST', headers: { 'content-type': 'application/json' }, body: '{"name":"mine"}' });
    return { status: res.status, body: await res.json() };
  });
  expect(created.status).toBe(201);
  expect(await page.evaluate(async (id) => (await fetch(`/api/sets/${id}`, { method: 'DELETE' })).status, created.body.id)).toBe(204);
});
