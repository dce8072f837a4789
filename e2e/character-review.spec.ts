/**
 * The expression-database review grid (issue 13 item 3): Pip's database by class, each tile's
 * thumbnail drawn and its label source shown; a network-labelled tile relabelled, undone, redone
 * and saved; after a reload the relabel is still there, marked as the user's, and the server's
 * labels.json (what the next training reads) holds it. Errors (no pack, no server, a damaged file)
 * are said in words and stop nothing. Waits on the grid's data-state, never on the clock.
 */
import { expect, test, type Page } from '@playwright/test';
import fs from 'node:fs';
import path from 'node:path';
import { outsideRequests, watchPage } from './helpers';

const LABELS = path.join(process.env.MIMIC_E2E_DATA_DIR!, 'characters', 'pip', 'labels.json');
// Thumbnails render in software WebGL here: generous, as the state is waited on, not the time.
const RENDERED = { timeout: 240_000 };

async function openGrid(page: Page) {
  await page.goto('/');
  await page.getByLabel('Mesh character').selectOption('pip');
  await page.getByTestId('review-database').click();
  await expect(page.getByTestId('review-grid')).not.toHaveAttribute('data-state', 'loading');
}

/** Show `tab` (filtered to one label source) and wait until its page of thumbnails is drawn. */
async function showTab(page: Page, tab: string, filter = 'all') {
  await page.getByTestId(`review-tab-${tab}`).click();
  await page.getByTestId('review-filter').selectOption(filter);
  await expect(page.getByTestId(`review-tab-${tab}`)).toHaveAttribute('aria-selected', 'true');
  await expect(page.getByTestId('review-grid')).toHaveAttribute('data-state', 'ready', RENDERED);
}

/** What the user sees, read in one go: the tab counts and every visible tile. */
function gridView(page: Page) {
  return page.evaluate(() => {
    const tiles = [...document.querySelectorAll<HTMLElement>('[data-testid="review-tile"]')].map((t) => {
      const c = t.querySelector('canvas')!;
      const px = c.getContext('2d')!.getImageData(0, 0, c.width, c.height).data;
      // A drawn character is not one flat colour: count distinct grey levels of the red channel.
      const levels = new Set<number>();
      for (let i = 0; i < px.length; i += 4 * 7) levels.add(px[i] >> 3);
      return { entry: Number(t.dataset.entry), label: t.dataset.label!, source: t.dataset.source!, badge: t.querySelector('[data-testid="review-badge"]')!.textContent, rendered: t.dataset.rendered, levels: levels.size };
    });
    const counts = Object.fromEntries([...document.querySelectorAll<HTMLElement>('[role="tab"]')].map((b) => [b.dataset.testid!.replace('review-tab-', ''), Number(b.dataset.count)]));
    return { tiles, counts, state: document.querySelector('[data-testid="review-grid"]')!.getAttribute('data-state'), help: document.querySelector('[data-testid="review-help"]')?.textContent ?? '' };
  });
}

test('relabel an entry of Pip’s database: undo, redo, save, and it is still there after a reload', async ({ page }) => {
  test.setTimeout(600_000);
  fs.rmSync(LABELS, { force: true });
  const { requests, consoleErrors } = watchPage(page);
  await openGrid(page);
  await expect(page.getByTestId('review-error')).toHaveCount(0);

  await showTab(page, 'joy');
  const joy = await gridView(page);
  expect(joy.tiles.length, 'the joy tab shows a page of tiles').toBeGreaterThan(0);
  expect({
    allJoy: joy.tiles.every((t) => t.label === 'joy'),
    allDrawn: joy.tiles.every((t) => t.rendered === 'yes' && t.levels > 4),
    badgesMatch: joy.tiles.every((t) => t.badge === t.source),
    construction: joy.tiles.some((t) => t.source === 'construction'),
    countsCoverClasses: Object.keys(joy.counts).sort().join(),
    helpNamesKeys: /1–7.*Ctrl\+Z.*Ctrl\+Shift\+Z/.test(joy.help),
  }).toEqual({ allJoy: true, allDrawn: true, badgesMatch: true, construction: true, countsCoverClasses: 'anger,disgust,fear,joy,neutral,sadness,surprise', helpNamesKeys: true });

  await showTab(page, 'joy', 'network');
  const network = await gridView(page);
  const target = network.tiles[0];
  expect(target?.source, 'a network-labelled joy entry to relabel').toBe('network');
  const before = network.counts;
  const tile = page.locator(`[data-testid="review-tile"][data-entry="${target.entry}"]`);
  await tile.click();
  await page.keyboard.press('6'); // sadness: the sixth class
  await expect(tile).toHaveCount(0);
  const shown = (v: Awaited<ReturnType<typeof gridView>>) => v.tiles.find((t) => t.entry === target.entry) ?? null;
  const moved = await gridView(page);
  await page.keyboard.press('Control+z');
  await expect(tile).toHaveCount(1);
  const undone = await gridView(page);
  await page.keyboard.press('Control+Shift+Z');
  await expect(tile).toHaveCount(0);
  const redone = await gridView(page);
  expect({
    moved: { gone: shown(moved) === null, joy: moved.counts.joy, sadness: moved.counts.sadness },
    undone: { tile: shown(undone)?.source, joy: undone.counts.joy, sadness: undone.counts.sadness },
    redone: { gone: shown(redone) === null, sadness: redone.counts.sadness },
  }).toEqual({
    moved: { gone: true, joy: before.joy - 1, sadness: before.sadness + 1 },
    undone: { tile: 'network', joy: before.joy, sadness: before.sadness },
    redone: { gone: true, sadness: before.sadness + 1 },
  });

  await page.getByTestId('review-save').click();
  await expect(page.getByTestId('review-saved')).toContainText('used by the next training: python -m training.characters.ship');
  const stored = JSON.parse(fs.readFileSync(LABELS, 'utf8'));
  expect({ format: stored.format, relabel: stored.relabels[String(target.entry)], seed: typeof stored.database.seed }).toEqual({ format: 'mimic.character-labels', relabel: 'sadness', seed: 'number' });

  await page.reload();
  await page.getByTestId('review-database').click();
  await showTab(page, 'sadness', 'user');
  const after = await gridView(page);
  const relabelled = shown(after);
  expect({ label: relabelled?.label, source: relabelled?.source, badge: relabelled?.badge, drawn: (relabelled?.levels ?? 0) > 4, sadness: after.counts.sadness, joy: after.counts.joy }).toEqual({
    label: 'sadness', source: 'user', badge: 'user', drawn: true, sadness: before.sadness + 1, joy: before.joy - 1,
  });

  // Closing frees the grid; the live page is back and nothing went wrong on the way.
  await page.getByTestId('review-close').click();
  await expect(page.getByTestId('review-grid')).toHaveCount(0);
  expect({ outside: outsideRequests(requests), errors: consoleErrors }).toEqual({ outside: [], errors: [] });
});

test('a missing pack, an unreachable server and a damaged labels file are said in words', async ({ page }) => {
  test.setTimeout(300_000);
  const error = page.getByTestId('review-error');

  await page.route('**/models/characters/pip.pack.json', (r) => r.fulfill({ status: 404, body: 'Not found' }));
  await openGrid(page);
  await expect(page.getByTestId('review-grid')).toHaveAttribute('data-state', 'error');
  await expect(error).toContainText('Pip has no retarget pack');
  await expect(error).toContainText('python -m training.characters.ship');
  await page.unroute('**/models/characters/pip.pack.json');

  // The pack still shows; relabelling waits until the stored relabels can be read.
  await page.route('**/api/characters/pip/labels', (r) => r.abort('connectionrefused'));
  await openGrid(page);
  await expect(error).toContainText('the Mimic server is not reachable');
  await expect(page.getByTestId('review-relabel-joy')).toBeDisabled();
  await page.unroute('**/api/characters/pip/labels');

  fs.mkdirSync(path.dirname(LABELS), { recursive: true });
  const damaged = '{"format": "mimic.character-labels", "relabels": ';
  fs.writeFileSync(LABELS, damaged);
  try {
    await openGrid(page);
    await expect(error).toContainText('cannot be read');
    await expect(error).toContainText('fix or delete it');
    await expect(page.getByTestId('review-save')).toBeDisabled();
    expect(fs.readFileSync(LABELS, 'utf8'), 'a read never replaces a damaged file').toBe(damaged);
  } finally {
    fs.rmSync(LABELS, { force: true });
  }
});
