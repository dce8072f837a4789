/** A FrameResult as the worker sends it, for the recording tests: a face (or none) with feature blocks whose values encode the time. */
import { blockSize, type BlockName } from '../features';
import type { FrameResult } from '../inference/frameResult';
import { expressionOf } from '../testing/expression';

export function frame(t: number, opts: { face?: boolean; featuresOk?: boolean; blocks?: BlockName[] } = {}): FrameResult {
  const face = opts.face ?? true;
  const blocks: Record<string, Float64Array> = {};
  for (const b of opts.blocks ?? ['eq5', 'mesh', 'blendshapes']) blocks[b] = new Float64Array(blockSize(b)).fill(t / 1000 + 0.123456789);
  return {
    frameId: t,
    timestampMs: t,
    sourceTimestampMs: t,
    sourceWidthPx: 640,
    sourceHeightPx: 480,
    mode: 'full',
    faceCount: face ? 1 : 0,
    faceIndex: face ? 0 : -1,
    landmarks: face ? new Float32Array(478 * 3).fill(0.5) : null,
    blendshapes: null,
    transformMatrix: null,
    headPose: null,
    faceBoxes: [],
    features: !face ? null : opts.featuresOk === false ? { ok: false, reason: 'zero_interocular' } : ({ ok: true, blocks } as never),
    recognition: null,
    canonical: null,
    expression: expressionOf(face, null),
    rig: null,
    timings: {},
  } as FrameResult;
}
