import { describe, expect, it } from 'vitest';
import { describeCameraError } from './camera';

describe('describeCameraError', () => {
  it.each([
    ['NotAllowedError', 'permission-denied', /denied/],
    ['NotFoundError', 'no-camera', /No camera/],
    ['OverconstrainedError', 'no-camera', /No camera/],
    ['NotReadableError', 'camera-busy', /in use/],
    ['TypeError', 'other', /could not be started/],
  ])('%s → %s', (name, kind, text) => {
    const e = new Error('x');
    e.name = name;
    const got = describeCameraError(e);
    expect(got.kind).toBe(kind);
    expect(got.message).toMatch(text);
  });
});
