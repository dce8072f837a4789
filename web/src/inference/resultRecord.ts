/** FrameResult → one JSON record for batch output (one line of results.jsonl). */
import { BLENDSHAPE_NAMES } from '../geometry/blendshapes';
import type { FrameResult } from './frameResult';

const round = (v: number, digits = 6) => Number(v.toFixed(digits));

/** A FrameResult as one JSON record: plain arrays, named blendshapes, no wall-clock timings (reproducible). */
export function toRecord(frameIndex: number, r: FrameResult) {
  const lm = r.landmarks;
  const landmarks: number[][] | null = lm ? [] : null;
  if (lm && landmarks) for (let i = 0; i < lm.length; i += 3) landmarks.push([round(lm[i]), round(lm[i + 1]), round(lm[i + 2])]);
  const blendshapes = r.blendshapes ? Object.fromEntries(BLENDSHAPE_NAMES.map((n, i) => [n, round(r.blendshapes![i])])) : null;
  const rig = r.rig
    ? Object.fromEntries(
        Object.entries(r.rig)
          .filter(([k]) => k !== 'landmarksScreen' && k !== 'blendshapes')
          .map(([k, v]) => [k, typeof v === 'number' ? round(v) : v]),
      )
    : null;
  return {
    frame: frameIndex,
    timestampMs: round(r.sourceTimestampMs, 3),
    width: r.sourceWidthPx,
    height: r.sourceHeightPx,
    faceCount: r.faceCount,
    faceIndex: r.faceIndex,
    landmarks,
    blendshapes,
    headPose: r.headPose
      ? {
          yawRad: round(r.headPose.yawRad),
          pitchRad: round(r.headPose.pitchRad),
          rollRad: round(r.headPose.rollRad),
          translationCm: r.headPose.translationCm.map((v) => round(v, 4)),
        }
      : null,
    transformMatrix: r.transformMatrix ? Array.from(r.transformMatrix, (v) => round(v)) : null,
    // The recogniser's decision, when a model is active.
    ...(r.recognition
      ? {
          recognition: {
            label: r.recognition.label,
            labels: r.recognition.labels,
            posterior: Array.from(r.recognition.posterior, (x) => round(x)),
            scores: Array.from(r.recognition.scores, (x) => round(x)),
          },
        }
      : {}),
    // The frame's one expression (classify/decision.ts), as a live session would show it.
    expression: { label: r.expression.label, source: r.expression.source },
    // Feature blocks by name, or the reason extraction failed; absent when features were off.
    ...(r.features
      ? {
          features: r.features.ok
            ? Object.fromEntries(Object.entries(r.features.blocks).map(([k, v]) => [k, Array.from(v as Float64Array, (x) => round(x))]))
            : { error: r.features.reason },
        }
      : {}),
    rig,
  };
}

