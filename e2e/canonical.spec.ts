/**
 * Canonical expressions out of the box: with no custom set, the face-api network (ONNX, in
 * onnxruntime-web, in its own worker) recognises the performer's smile — the generated
 * performance's astronaut smiles at rest — the seven bars and the plot update, and the cutout's
 * whole-face pose follows the recognised expression. Turning it off in the settings stops it.
 */
import { expect, test } from '@playwright/test';
import { outsideRequests, watchPage } from './helpers';

test('the canonical network recognises joy and drives the cutout pose, fully offline', async ({ page }) => {
  const { requests, consoleErrors } = watchPage(page);
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  const panel = page.getByTestId('canonical-panel');
  await expect(panel).toHaveAttribute('data-label', 'joy', { timeout: 30_000 });
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-pose', 'joy');
  // The bar of the recognised expression is the longest.
  const widths = await panel.locator('.canonical-bar').evaluateAll((bars) => bars.map((b) => parseFloat((b as HTMLElement).style.width)));
  expect(widths.indexOf(Math.max(...widths))).toBe(4); // neutral, anger, disgust, fear, joy, …
  await expect(panel.getByTestId('probability-plot')).toBeVisible();
  const stages = await page.evaluate(() => window.mimic!.stats().stages as { stage: string; medianMs: number }[]);
  expect(stages.map((s) => s.stage)).toContain('canonical');

  // Off in the settings: no canonical results, the panel says so, the pose goes back to automatic,
  // and tracking goes on without a landmarker reload.
  await page.getByTestId('canonical-model').selectOption('off');
  await expect(page.getByTestId('canonical-status')).toContainText('Off');
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-pose', 'auto');

  expect(outsideRequests(requests)).toEqual([]);
  expect(consoleErrors).toEqual([]);
});

test('with the rest pose set, the face at rest counts as neutral for the canonical poses', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  const panel = page.getByTestId('canonical-panel');
  await expect(panel).toHaveAttribute('data-label', 'joy', { timeout: 30_000 });
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-pose', 'joy');
  await page.keyboard.press('r');
  await expect(page.getByTestId('notice')).toContainText('Rest pose set');
  // The network still reads joy; the cutout goes back to the automatic rig.
  await expect(panel).toHaveAttribute('data-label', 'joy');
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-pose', 'auto');
});
