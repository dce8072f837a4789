/** Video files and still images through the same pipeline, and their error states. */
import { expect, test } from '@playwright/test';
import path from 'node:path';
import { NEUTRAL_PNG, STILLS, takeVideo } from './helpers';

test('a still image of a face is tracked', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('file-input').setInputFiles(NEUTRAL_PNG);
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(page.getByTestId('face-count')).toHaveAttribute('data-count', '1');
});

test('a video file plays through the pipeline', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('file-input').setInputFiles(takeVideo('train'));
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'tracking');
  await expect(page.getByTestId('cutout-character')).toHaveAttribute('data-face-found', 'true');
});

test('a video with no face says so', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('file-input').setInputFiles(path.join(STILLS, 'no_face.mp4'));
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'no-face');
  await expect(page.getByTestId('status')).toContainText('No face in view');
});

test('two faces: the largest is tracked and the crowd is reported', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('file-input').setInputFiles(path.join(STILLS, 'two_faces.png'));
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'multiple-faces');
  await expect(page.getByTestId('face-count')).toHaveAttribute('data-count', '2');
});

test('a file that is not media gets a clear message', async ({ page }) => {
  await page.goto('/');
  await page.getByTestId('file-input').setInputFiles({ name: 'notes.txt', mimeType: 'text/plain', buffer: Buffer.from('hello') });
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'capture-error');
  await expect(page.getByTestId('status')).toContainText('neither a video nor an image');
});

test('the model failing to load is reported, not a blank page', async ({ page }) => {
  await page.route('**/models/face_landmarker.task', (route) => route.fulfill({ status: 404, body: 'gone' }));
  await page.goto('/');
  await expect(page.getByTestId('status')).toHaveAttribute('data-state', 'model-failed');
  await expect(page.getByTestId('status')).toContainText('could not start');
});
