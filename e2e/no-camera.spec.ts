import { expect, test } from '@playwright/test';

test('no camera on the machine: a clear message and a way forward', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'no-camera');
  await expect(page.getByTestId('status')).toContainText('drop a video file or image');
});
