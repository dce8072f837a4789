import { describe, expect, it } from 'vitest';
import { blockSize, FEATURE_SCHEMA_VERSION } from '../features';
import { describeTake, featureModeFor, RecordingBuilder } from './recording';
import { frame } from './testFrames';

describe('RecordingBuilder', () => {
  it('keeps frames with a face and the set blocks only, in the server upload form', () => {
    const b = new RecordingBuilder(['eq5', 'blendshapes']);
    expect(b.add(frame(0))).toBe(true);
    expect(b.add(frame(33))).toBe(true);
    const data = b.toRecordingData();
    expect(data.featureSchemaVersion).toBe(FEATURE_SCHEMA_VERSION);
    expect(data.frames).toHaveLength(2);
    expect(Object.keys(data.frames[0].features)).toEqual(['eq5', 'blendshapes']);
    expect(data.frames[0].features.eq5).toHaveLength(blockSize('eq5'));
    expect(data.frames[0].landmarks).toHaveLength(478);
    // Seven significant digits keep the upload small without changing what the model sees.
    expect(data.frames[0].features.eq5[0]).toBe(0.1234568);
    expect(b.durationMs).toBe(33);
  });

  it('counts frames without a face and frames whose features failed, and leaves them out', () => {
    const b = new RecordingBuilder(['eq5']);
    b.add(frame(0, { face: false }));
    b.add(frame(10, { featuresOk: false }));
    b.add(frame(20));
    expect(b.counts).toEqual({ kept: 1, noFace: 1, featureFailures: 1, noCnn: 0 });
  });

  it('treats a frame missing one of the set blocks as unreadable (a geometry worker for an appearance set)', () => {
    const b = new RecordingBuilder(['eq5', 'hog']);
    expect(b.add(frame(0))).toBe(false);
    expect(b.counts.featureFailures).toBe(1);
  });

  it('refuses an empty block list', () => {
    expect(() => new RecordingBuilder([])).toThrow(/at least one feature block/);
  });

  it('uploads the cnn block, and counts frames that have none yet apart (the network warming up, or not running)', () => {
    const b = new RecordingBuilder(['eq5', 'cnn']);
    expect(b.add(frame(0))).toBe(false);
    expect(b.add(frame(10, { blocks: ['eq5', 'mesh', 'cnn'] }))).toBe(true);
    expect(b.counts).toEqual({ kept: 1, noFace: 0, featureFailures: 0, noCnn: 1 });
    expect(b.toRecordingData().frames[0].features.cnn).toHaveLength(256);
  });
});

describe('describeTake', () => {
  it("says when frames lacked CNN features, and what to do when that left too few", () => {
    expect(describeTake({ kept: 40, noFace: 0, featureFailures: 0, noCnn: 2 }, 10)).toBe('40 frames captured (2 without CNN features left out)');
    expect(describeTake({ kept: 0, noFace: 0, featureFailures: 0, noCnn: 45 }, 10)).toMatch(/45 without CNN features — choose face-api's network in Settings/);
  });
  it('says what was captured and what was left out', () => {
    expect(describeTake({ kept: 40, noFace: 3, featureFailures: 0 }, 10)).toBe('40 frames captured (3 without a face left out)');
  });
  it('tells the performer when a take is too short to train on', () => {
    expect(describeTake({ kept: 4, noFace: 30, featureFailures: 0 }, 10)).toMatch(/too few; an expression needs at least 10/);
  });
});

it('featureModeFor asks for appearance only when the set uses HoG or LBP', () => {
  expect(featureModeFor(['eq5', 'mesh'])).toBe('geometry');
  expect(featureModeFor(['eq5', 'lbp'])).toBe('all');
});
