/**
 * Takes end to end: record a take from the generated performance on the fake camera (O), replay
 * it on the characters, edit its expression track (relabel, drag a boundary, delete, undo/redo,
 * saved on the server), export every format and check each file (GLB through three's GLTFLoader
 * in Node, WebM in a <video>, the Live Link Face CSV, the PNG zip, the JSON that imports back to
 * an identical take), rename and delete; and the bad input: a truncated or foreign JSON, an empty
 * take, a take whose character no longer exists.
 */
import { expect, test, type Page } from '@playwright/test';
import fs from 'node:fs';
import { GLTFLoader, type GLTF } from 'three/examples/jsm/loaders/GLTFLoader.js';
import type { Mesh } from 'three';
import { makeTestTake } from '../web/src/takes/testTake';
import { serializeTake } from '../web/src/takes/validate';
import { outsideRequests, watchPage, whileProgressing } from './helpers';

const CSV_HEAD = 'Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft';
/** Frames the recorded take holds at least: a count, not a duration, so it means the same on any machine. */
const RECORD_FRAMES = 40;

async function apiJson<T>(page: Page, url: string, init?: { method?: string; body?: unknown }): Promise<T> {
  const res = await page.request.fetch(url, { method: init?.method ?? 'GET', data: init?.body });
  expect(res.ok(), `${url}: ${res.status()} ${await res.text()}`).toBeTruthy();
  return (await res.json()) as T;
}

/** Export the open take in `format` and return the downloaded file's path. */
async function exportAs(page: Page, format: string, character?: string): Promise<string> {
  const bar = page.getByTestId('take-export');
  await bar.getByTestId('export-format').selectOption(format);
  if (character) await bar.getByTestId('export-character').selectOption(character);
  await bar.getByTestId('export-run').click();
  const link = bar.getByTestId('export-download');
  // Rendering runs as long as it keeps moving: a slow machine only takes longer.
  const state = () =>
    bar.evaluate((el) => ({
      progress: (el.querySelector('[data-testid="export-progress"]') as HTMLProgressElement | null)?.value ?? null,
      error: el.querySelector('[data-testid="export-error"]')?.textContent ?? null,
      done: el.querySelector('[data-testid="export-download"]') !== null,
    }));
  await whileProgressing(page, `exporting ${format}`, async () => { const s = await state(); return s.done || s.error !== null; }, async () => (await state()).progress);
  expect((await state()).error, `exporting ${format}`).toBeNull();
  const [download] = await Promise.all([page.waitForEvent('download'), link.click()]);
  const file = test.info().outputPath(download.suggestedFilename());
  await download.saveAs(file);
  return file;
}

function parseGlb(file: string): Promise<GLTF> {
  const b = fs.readFileSync(file);
  const ab = b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
  return new Promise((resolve, reject) => new GLTFLoader().parse(ab, '', resolve, reject));
}

/** Entries of a store-or-deflate zip, from its central directory. */
function zipEntries(file: string): { name: string; offset: number }[] {
  const b = fs.readFileSync(file);
  const eocd = b.lastIndexOf(Buffer.from([0x50, 0x4b, 0x05, 0x06]));
  expect(eocd).toBeGreaterThan(0);
  const count = b.readUInt16LE(eocd + 10);
  let p = b.readUInt32LE(eocd + 16);
  const out: { name: string; offset: number }[] = [];
  for (let i = 0; i < count; i++) {
    expect(b.readUInt32LE(p)).toBe(0x02014b50);
    const nameLen = b.readUInt16LE(p + 28);
    const extra = b.readUInt16LE(p + 30);
    const comment = b.readUInt16LE(p + 32);
    out.push({ name: b.toString('utf8', p + 46, p + 46 + nameLen), offset: b.readUInt32LE(p + 42) });
    p += 46 + nameLen + extra + comment;
  }
  return out;
}

async function importFile(page: Page, file: string) {
  await page.getByTestId('take-import-input').setInputFiles(file);
}

test('record a take, replay, edit, export every format, import it back, rename and delete', async ({ page }) => {
  test.setTimeout(1_200_000);
  const { requests, consoleErrors } = watchPage(page);
  page.on('dialog', (d) => void d.accept());
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');

  // Rehearse first: the clock runs, nothing is stored.
  const panel = page.getByTestId('takes-panel');
  await page.keyboard.press('h');
  await expect(panel).toHaveAttribute('data-mode', 'rehearsing');
  await expect.poll(async () => Number(await page.getByTestId('take-clock').locator('span').getAttribute('data-frames')), { timeout: 60_000 }).toBeGreaterThan(5);
  await page.keyboard.press('h');
  await expect(panel).toHaveAttribute('data-mode', 'idle');
  expect((await apiJson<unknown[]>(page, '/api/takes')).length).toBe(0);

  // Record RECORD_FRAMES frames with O (2 s here, longer on a slow machine), stop with O: the take opens in the editor.
  await page.getByTestId('take-name').fill('Astronaut jaw');
  await page.getByTestId('take-name').blur(); // shortcuts are ignored while typing
  await page.keyboard.press('o');
  await expect(panel).toHaveAttribute('data-mode', 'recording');
  // Frames reach the server once a second while recording (a crash loses at most a second).
  await expect.poll(async () => (await apiJson<{ frameCount: number }[]>(page, '/api/takes'))[0]?.frameCount ?? 0, { timeout: 60_000 }).toBeGreaterThan(3);
  expect(await panel.getAttribute('data-mode'), 'frames stored while still recording').toBe('recording');
  await expect.poll(async () => Number(await page.getByTestId('take-clock').locator('span').getAttribute('data-frames')), { timeout: 240_000 }).toBeGreaterThan(RECORD_FRAMES);
  await page.keyboard.press('o');
  const editor = page.getByTestId('take-editor');
  await expect(editor).toBeVisible();
  const takeId = Number(await editor.getAttribute('data-take-id'));
  const stored = await apiJson<{ frames: unknown[]; fps: number; durationMs: number; track: { segments: { label: string }[] }; name: string }>(page, `/api/takes/${takeId}`);
  expect(stored.name).toBe('Astronaut jaw');
  expect(stored.frames.length).toBeGreaterThan(RECORD_FRAMES);
  expect(stored.fps).toBeGreaterThan(1);
  const frames = stored.frames.length;

  // Replay: the playhead moves and the characters follow the take; switching characters keeps playing.
  await page.getByTestId('take-play').click();
  await expect.poll(async () => Number(await page.getByTestId('take-position').getAttribute('data-position-ms'))).toBeGreaterThan(500);
  const cutoutSelect = page.getByTestId('cutout-panel').locator('select');
  const options = await cutoutSelect.locator('option').evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value));
  await cutoutSelect.selectOption(options[options.length - 1]);
  await expect(page.getByTestId('take-play')).toHaveAttribute('data-playing', 'true');
  await page.getByTestId('take-play').click();
  await expect(page.getByTestId('take-play')).toHaveAttribute('data-playing', 'false');

  // Edit: relabel the first segment, undo, redo; the edit is saved on the server.
  const first = page.getByTestId('take-segment-0');
  const before = await first.getAttribute('data-label');
  await first.click();
  const labels = await page.getByTestId('take-relabel').locator('option').evaluateAll((os) => os.map((o) => (o as HTMLOptionElement).value));
  const other = labels.find((l) => l !== before)!;
  await page.getByTestId('take-relabel').selectOption(other);
  await expect(page.getByTestId('take-segment-0')).toHaveAttribute('data-label', other);
  await page.getByTestId('take-undo').click();
  await expect(page.getByTestId('take-segment-0')).toHaveAttribute('data-label', before!);
  await page.getByTestId('take-redo').click();
  await expect(page.getByTestId('take-segment-0')).toHaveAttribute('data-label', other);
  await expect(editor).toHaveAttribute('data-save-state', 'saved');
  await expect.poll(async () => (await apiJson<typeof stored>(page, `/api/takes/${takeId}`)).track.segments[0].label).toBe(other);

  // Export every format and check each file.
  const csv = fs.readFileSync(await exportAs(page, 'csv'), 'utf8').trim().split(/\r?\n/);
  expect(csv[0].startsWith(CSV_HEAD)).toBe(true);
  expect(csv[0].split(',')).toHaveLength(63);
  expect(csv).toHaveLength(frames + 1);
  expect(csv[1]).toMatch(/^\d\d:\d\d:\d\d:\d\d\.\d{3},61,/);

  const glb = await parseGlb(await exportAs(page, 'glb', 'mesh:mochi'));
  expect(glb.animations).toHaveLength(1);
  const weights = glb.animations[0].tracks.find((t) => t.name.endsWith('.morphTargetInfluences'))!;
  expect(weights.times.length).toBe(frames);
  let morphs = 0;
  glb.scene.traverse((o) => {
    const m = o as Mesh;
    if (m.isMesh && m.morphTargetDictionary) morphs = Math.max(morphs, Object.keys(m.morphTargetDictionary).length);
  });
  expect(morphs).toBeGreaterThanOrEqual(20);

  const zip = zipEntries(await exportAs(page, 'png-zip', `cutout:${options[0]}`));
  // Video and PNG frames come at the take's constant frame rate (a recorded frame per output frame
  // at or before its time), as editors expect an image sequence.
  const outputFrames = Math.max(1, Math.round((stored.durationMs * stored.fps) / 1000));
  expect(zip.filter((e) => e.name.endsWith('.png'))).toHaveLength(outputFrames);

  await exportAs(page, 'webm', `cutout:${options[0]}`);
  const href = await page.getByTestId('take-export').getByTestId('export-download').getAttribute('href');
  const video = await page.evaluate(async (url) => {
    const v = document.createElement('video');
    v.muted = true;
    v.src = url!;
    await new Promise((resolve, reject) => {
      v.onloadedmetadata = resolve;
      v.onerror = () => reject(new Error(`video error ${v.error?.code}`));
    });
    return { duration: v.duration, width: v.videoWidth, height: v.videoHeight };
  }, href);
  expect(video.duration).toBeGreaterThan(1);
  expect(Number.isFinite(video.duration)).toBe(true);
  expect(video.width).toBe(512);
  expect(video.height).toBe(512);

  // The JSON imports back to an identical take (a new id, everything else the same).
  const jsonFile = await exportAs(page, 'json');
  await importFile(page, jsonFile);
  await expect(page.getByTestId('takes-message')).toContainText('Imported');
  const list = await apiJson<{ id: number }[]>(page, '/api/takes');
  expect(list).toHaveLength(2);
  const importedId = Math.max(...list.map((t) => t.id));
  const a = await apiJson<Record<string, unknown>>(page, `/api/takes/${takeId}`);
  const b = await apiJson<Record<string, unknown>>(page, `/api/takes/${importedId}`);
  expect({ ...b, id: null }).toEqual({ ...a, id: null });

  // Rename and delete from the list.
  await page.getByTestId(`take-rename-${importedId}`).click();
  await page.getByTestId('take-rename-input').fill('Copy');
  await page.getByTestId('take-rename-input').press('Enter');
  await expect(page.getByTestId(`take-row-${importedId}`)).toHaveAttribute('data-name', 'Copy');
  await page.getByTestId(`take-delete-${importedId}`).click();
  await expect(page.getByTestId(`take-row-${importedId}`)).toHaveCount(0);
  await expect(page.getByTestId(`take-row-${takeId}`)).toBeVisible();

  expect(outsideRequests(requests)).toEqual([]);
  expect(consoleErrors).toEqual([]);
});

test('edit a boundary by dragging; bad imports, an empty take and a missing character get clear messages', async ({ page }) => {
  test.setTimeout(600_000);
  const { consoleErrors } = watchPage(page);
  await page.goto('/');
  const panel = page.getByTestId('takes-panel');
  await expect(panel).toHaveAttribute('data-count', /\d+/);
  const count = async () => (await apiJson<unknown[]>(page, '/api/takes')).length;
  const start = await count();

  // A synthetic take (neutral, then joy) imports and opens; drag its boundary 1 s later.
  const take = makeTestTake({ frames: 120, fps: 30, name: 'Synthetic' });
  const file = test.info().outputPath('synthetic.json');
  fs.writeFileSync(file, serializeTake(take));
  await importFile(page, file);
  const editor = page.getByTestId('take-editor');
  await expect(editor).toBeVisible();
  await expect(editor).toHaveAttribute('data-segments', '2');
  const boundaryMs = Number(await page.getByTestId('take-segment-1').getAttribute('data-start-ms'));
  const canvas = page.getByTestId('take-timeline').locator('canvas');
  await canvas.scrollIntoViewIfNeeded();
  const box = (await canvas.boundingBox())!;
  const x = (ms: number) => box.x + (ms / take.durationMs) * box.width;
  const y = box.y + 18 + 15; // the middle of the track strip, under the ruler
  await page.mouse.move(x(boundaryMs), y);
  await page.mouse.down();
  await page.mouse.move(x(boundaryMs + 500), y, { steps: 5 });
  await page.mouse.move(x(boundaryMs + 1000), y, { steps: 5 });
  await page.mouse.up();
  const moved = Number(await page.getByTestId('take-segment-1').getAttribute('data-start-ms'));
  expect(moved - boundaryMs).toBeGreaterThan(800);
  expect(moved - boundaryMs).toBeLessThan(1200);
  // Delete the joy segment (Del), then undo it with Ctrl+Z.
  await page.getByTestId('take-segment-1').click();
  await page.keyboard.press('Delete');
  await expect(editor).toHaveAttribute('data-segments', '1');
  await page.keyboard.press('Control+z');
  await expect(editor).toHaveAttribute('data-segments', '2');
  await expect(editor).toHaveAttribute('data-save-state', 'saved');
  const id = Number(await editor.getAttribute('data-take-id'));
  const saved = await apiJson<{ track: { segments: { startMs: number }[] } }>(page, `/api/takes/${id}`);
  expect(saved.track.segments[1].startMs).toBeCloseTo(moved, 0);
  await page.getByTestId('take-close').click();

  // A truncated file and a foreign JSON: a message each, nothing stored.
  const text = serializeTake(take);
  const cut = test.info().outputPath('cut.json');
  fs.writeFileSync(cut, text.slice(0, Math.floor(text.length / 2)));
  await importFile(page, cut);
  await expect(page.getByTestId('takes-message')).toContainText('cut.json');
  await expect(page.getByTestId('takes-message')).toContainText(/cut off|not JSON|ends/i);
  const foreign = test.info().outputPath('foreign.json');
  fs.writeFileSync(foreign, JSON.stringify({ type: 'FeatureCollection', features: [] }));
  await importFile(page, foreign);
  await expect(page.getByTestId('takes-message')).toContainText(/not a Mimic take/i);
  expect(await count()).toBe(start + 1);

  // A take whose character no longer exists: it replays on the characters shown, and exporting on
  // the missing character says to pick another.
  const orphan = test.info().outputPath('orphan.json');
  fs.writeFileSync(orphan, serializeTake({ ...makeTestTake({ frames: 30, name: 'Orphan' }), character: { kind: 'cutout', id: 'retired-robot' } }));
  await importFile(page, orphan);
  await expect(page.getByTestId('take-character-missing')).toContainText('retired-robot');
  // The export offers a character that exists; the missing one is still listed, and says why not.
  await page.getByTestId('take-export').getByTestId('export-format').selectOption('webm');
  await expect(page.getByTestId('export-character')).not.toHaveValue('cutout:retired-robot');
  await page.getByTestId('export-character').selectOption('cutout:retired-robot');
  await page.getByTestId('take-export').getByTestId('export-run').click();
  await expect(page.getByTestId('export-error')).toContainText(/retired-robot.*(no longer exists|pick another)/i);
  await expect(page.getByTestId('export-download')).toHaveCount(0);

  // An empty take (a recording that stopped before its first second was saved): opening and
  // exporting it explain what happened; it stays listed for the performer to delete.
  const empty = await apiJson<{ id: number }>(page, '/api/takes', {
    method: 'POST',
    body: { name: 'Empty', source: { kind: 'camera', label: 'Camera', widthPx: 640, heightPx: 480 }, character: { kind: 'cutout', id: 'fox' }, recognizer: null },
  });
  await page.getByTestId('take-close').click();
  await page.reload();
  await page.getByTestId(`take-open-${empty.id}`).click();
  await expect(page.getByTestId('takes-message')).toContainText('no frames');
  await page.getByTestId(`take-json-${empty.id}`).click();
  await expect(page.getByTestId('takes-message')).toContainText(/Exporting “Empty” failed: .*no frames/);
  await expect(page.getByTestId(`take-row-${empty.id}`)).toBeVisible();
  // The two refusals above are the server's expected 409s; Chromium logs every failed response.
  expect(consoleErrors.filter((e) => !/status of 409 \(Conflict\)/.test(e))).toEqual([]);
});
