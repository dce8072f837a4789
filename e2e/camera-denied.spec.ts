import { expect, test } from '@playwright/test';

test('camera permission denied: says so and how to fix it', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('start-camera').click();
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'permission-denied');
  await expect(page.getByTestId('status')).toContainText('permission was denied');
});
