/** The astronaut's recorded face (tests/vectors/astronaut_landmarks.json) as a landmarker would report it, for pipeline tests. */
import fs from 'node:fs';
import path from 'node:path';
import { DEFAULT_RIG_SETTINGS } from '../rig/rig';
import { composeFaceMatrix } from '../geometry/pose';
import type { FrameInput, LandmarkSource } from '../inference/pipeline';

export const RECORDED_FACE = JSON.parse(fs.readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/astronaut_landmarks.json'), 'utf8')) as {
  image_width_px: number;
  image_height_px: number;
  landmarks_normalized: number[][];
  blendshapes: number[];
};
const landmarks = Float32Array.from(RECORDED_FACE.landmarks_normalized.flat());
const blendshapes = Float32Array.from(RECORDED_FACE.blendshapes);
const matrix = composeFaceMatrix({ yawRad: 0, pitchRad: 0, rollRad: 0, translationCm: [0, 0, -50] });

/** A landmarker that finds the recorded face on every frame, and one that finds none. */
export const withFace: LandmarkSource = { detect: () => ({ landmarks: [landmarks], blendshapes: [blendshapes], matrices: [matrix] }) };
export const noFace: LandmarkSource = { detect: () => ({ landmarks: [], blendshapes: [], matrices: [] }) };

const image = { width: RECORDED_FACE.image_width_px, height: RECORDED_FACE.image_height_px } as ImageData;

/** Frame `i` of a 30 fps source of the recorded face's size. */
export const recordedFrame = (i: number): FrameInput => ({ frameId: i, image, sourceTimestampMs: i * 33, mode: 'full', faceSelection: 'largest', rigSettings: DEFAULT_RIG_SETTINGS });
