import { describe, expect, it } from 'vitest';
import { pageStatus, type StatusInputs } from './status';

const base: StatusInputs = {
  tracker: { kind: 'ready', loadMs: 500 },
  captureError: null,
  hasSource: true,
  faceCount: 1,
  msSinceFace: 0,
  framesProcessed: 10,
};

describe('pageStatus', () => {
  it.each<[string, Partial<StatusInputs>, string]>([
    ['tracking a face', {}, 'tracking'],
    ['model failed', { tracker: { kind: 'failed', message: 'HTTP 404' } }, 'model-failed'],
    ['loading', { tracker: { kind: 'loading' } }, 'loading-model'],
    ['camera denied', { captureError: { kind: 'permission-denied', message: 'denied' } }, 'permission-denied'],
    ['no camera', { captureError: { kind: 'no-camera', message: 'none' } }, 'no-camera'],
    ['unreadable file', { captureError: { kind: 'unreadable-file', message: 'bad' } }, 'capture-error'],
    ['no source yet', { hasSource: false }, 'idle'],
    ['two faces', { faceCount: 2 }, 'multiple-faces'],
    ['face lost for a while', { faceCount: 0, msSinceFace: 2000 }, 'no-face'],
    // A face dropped for one or two frames is not worth a warning.
    ['face lost briefly', { faceCount: 0, msSinceFace: 100 }, 'tracking'],
    ['never any face', { faceCount: 0, msSinceFace: Infinity }, 'no-face'],
  ])('%s', (_name, over, state) => {
    expect(pageStatus({ ...base, ...over }).state).toBe(state);
  });

  it('puts a model failure above a camera problem: neither works without the model', () => {
    expect(pageStatus({ ...base, tracker: { kind: 'failed', message: 'x' }, captureError: { kind: 'no-camera', message: 'y' } }).state).toBe('model-failed');
  });
});
