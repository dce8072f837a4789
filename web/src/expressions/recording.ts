/**
 * Turning tracked frames into a recording the server stores (RecordingData): the set's feature
 * blocks and the landmarks of every frame that had a face. Frames without a face or whose features
 * failed are counted, not stored, so the performer hears why a take came out short.
 */
import type { RecordingData, RecordingFrame } from '../api/client';
import { blockSize, FEATURE_SCHEMA_VERSION, type BlockName } from '../features';
import type { FrameResult } from '../inference/frameResult';

/** Why frames were left out of a take. */
export interface TakeCounts {
  readonly kept: number;
  readonly noFace: number;
  readonly featureFailures: number;
  /** Frames without the `cnn` block (the canonical network not running face-api's model); absent: 0. */
  readonly noCnn?: number;
}

/** Seven significant digits: float32 precision, half the JSON of a full double. */
const round = (v: number) => Number(v.toPrecision(7));

export class RecordingBuilder {
  private frames: RecordingFrame[] = [];
  private noFace = 0;
  private failures = 0;
  private noCnn = 0;
  private lastTimestamp = -Infinity;

  constructor(readonly blocks: readonly BlockName[]) {
    if (blocks.length === 0) throw new Error('a recording needs at least one feature block');
  }

  /** Add one tracked frame; returns whether it was kept. */
  add(result: FrameResult): boolean {
    if (!result.landmarks || result.faceCount === 0) {
      this.noFace++;
      return false;
    }
    const f = result.features;
    if (!f || !f.ok) {
      this.failures++;
      return false;
    }
    const features: Record<string, number[]> = {};
    for (const name of this.blocks) {
      const block = f.blocks[name];
      if (!block && name === 'cnn') {
        this.noCnn++;
        return false;
      }
      if (!block || block.length !== blockSize(name)) {
        this.failures++;
        return false;
      }
      features[name] = Array.from(block, round);
    }
    // The server requires non-decreasing times; the tracker's timestamps are strictly increasing.
    const timestampMs = Math.max(result.timestampMs, this.lastTimestamp);
    this.lastTimestamp = timestampMs;
    const lm = result.landmarks;
    const landmarks: number[][] = [];
    for (let i = 0; i + 2 < lm.length; i += 3) landmarks.push([round(lm[i]), round(lm[i + 1]), round(lm[i + 2])]);
    this.frames.push({ timestampMs, features, landmarks });
    return true;
  }

  get counts(): TakeCounts {
    return { kept: this.frames.length, noFace: this.noFace, featureFailures: this.failures, noCnn: this.noCnn };
  }

  get durationMs(): number {
    const n = this.frames.length;
    return n < 2 ? 0 : this.frames[n - 1].timestampMs - this.frames[0].timestampMs;
  }

  toRecordingData(): RecordingData {
    return { featureSchemaVersion: FEATURE_SCHEMA_VERSION, frames: this.frames };
  }
}

/** One line for the performer: what was kept and why the rest was not. */
export function describeTake(c: TakeCounts, minFrames: number): string {
  const dropped: string[] = [];
  if (c.noFace) dropped.push(`${c.noFace} without a face`);
  if (c.featureFailures) dropped.push(`${c.featureFailures} unreadable`);
  // A few while the network warms up are normal; all of them means it is not running face-api's model.
  if (c.noCnn) dropped.push(`${c.noCnn} without CNN features${c.kept < minFrames ? " — choose face-api's network in Settings → Tracking" : ''}`);
  const base = `${c.kept} frame${c.kept === 1 ? '' : 's'} captured${dropped.length ? ` (${dropped.join(', ')} left out)` : ''}`;
  if (c.kept < minFrames) return `${base} — too few; an expression needs at least ${minFrames}. Face the camera and try again.`;
  return base;
}

/** A set's feature blocks → the worker's feature mode. */
export function featureModeFor(blocks: readonly string[]): 'geometry' | 'all' {
  return blocks.includes('hog') || blocks.includes('lbp') ? 'all' : 'geometry';
}
