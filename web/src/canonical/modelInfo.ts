/**
 * What the app needs to know to feed a canonical-expression network: where its file is, its label
 * order, tensor names, and how its input is cut and scaled. The two converted networks are
 * described here (from their model cards); user-trained ones come from their sidecar, through
 * GET /api/canonical-models. Pure: runs in workers and in Node tests.
 */
import { reorderIndex } from '../classify/canonicalLabels';

/**
 * How the face crop is cut:
 * - 'padded-box': the landmark box (× boxScale about its centre), zero-padded to a centred square
 *   (face-api's padToSquare), RGB — training/convert/crop.py box_crop_square;
 * - 'fer-box': fer's Haar-style square box from the landmark box — crop.py fer_box / grey_crop;
 * - 'aligned': the recogniser's 100 × 100 eye-aligned grey crop (inference/crop.ts makeCrop), what
 *   `python -m training.cnn.train` trains on.
 */
export type CanonicalCrop = 'padded-box' | 'fer-box' | 'aligned';

/**
 * The input tensor: NHWC RGB 0..255 (face-api), NHWC grey 0..255 (fer), or NCHW grey / 255
 * (training.cnn.export).
 */
export type CanonicalInput = 'nhwc-rgb-255' | 'nhwc-grey-255' | 'nchw-grey-unit';

export interface CanonicalModelInfo {
  /** 'face-expression', 'fer', or a user model's id (its file name in the data folder). */
  readonly id: string;
  readonly url: string;
  /** The network's output order (its sidecar's `labels`). */
  readonly labels: readonly string[];
  readonly inputName: string;
  readonly outputName: string;
  /** The output holding the `cnn` feature block, or null when the network has none. */
  readonly featuresName: string | null;
  /** Crop side in pixels (112 for face-api, 64 for fer, 100 for aligned). */
  readonly size: number;
  /** Landmark box scale about its centre (1 = tight box; 'padded-box' only). */
  readonly boxScale: number;
  readonly crop: CanonicalCrop;
  readonly input: CanonicalInput;
}

/** Pixels of one crop as the tracking worker sends them: RGBA (box crops) or grey (aligned). */
export interface CropPixels {
  readonly data: Uint8Array | Uint8ClampedArray;
  readonly size: number;
  readonly channels: 1 | 4;
}

/** grey = OpenCV's RGB2GRAY fixed point (0.299 R + 0.587 G + 0.114 B, rounded), what fer was fed. */
function grey(r: number, g: number, b: number): number {
  return (r * 4899 + g * 9617 + b * 1868 + 8192) >> 14;
}

/** The network's input tensor data (and dims) for one crop; throws when the crop does not fit it. */
export function inputTensorData(info: CanonicalModelInfo, px: CropPixels, out?: Float32Array): { data: Float32Array; dims: number[] } {
  const { size } = info;
  const n = size * size;
  if (px.size !== size || px.data.length !== n * px.channels) {
    throw new Error(`crop is ${px.size}px × ${px.channels} channels (${px.data.length} bytes), the network takes ${size}px`);
  }
  const d = px.data;
  if (info.input === 'nhwc-rgb-255') {
    if (px.channels !== 4) throw new Error('this network takes an RGB crop');
    const o = out && out.length === n * 3 ? out : new Float32Array(n * 3);
    for (let i = 0; i < n; i++) {
      o[i * 3] = d[i * 4];
      o[i * 3 + 1] = d[i * 4 + 1];
      o[i * 3 + 2] = d[i * 4 + 2];
    }
    return { data: o, dims: [1, size, size, 3] };
  }
  const o = out && out.length === n ? out : new Float32Array(n);
  const k = info.input === 'nchw-grey-unit' ? 1 / 255 : 1;
  for (let i = 0; i < n; i++) o[i] = (px.channels === 4 ? grey(d[i * 4], d[i * 4 + 1], d[i * 4 + 2]) : d[i]) * k;
  return { data: o, dims: info.input === 'nchw-grey-unit' ? [1, 1, size, size] : [1, size, size, 1] };
}

/** face-api FaceExpressionNet (models/canonical/MODEL_CARD_face_expression.md). */
export function faceExpressionInfo(url: string): CanonicalModelInfo {
  return {
    id: 'face-expression',
    url,
    labels: ['neutral', 'happy', 'sad', 'angry', 'fearful', 'disgusted', 'surprised'],
    inputName: 'input',
    outputName: 'probabilities',
    featuresName: 'features',
    size: 112,
    // The tight landmark box scored within 1-3 points of face-api's own detector box; larger boxes lose.
    boxScale: 1,
    crop: 'padded-box',
    input: 'nhwc-rgb-255',
  };
}

/** fer's FER2013 mini-Xception (models/canonical/MODEL_CARD_fer_mini_xception.md): 64 × 64 grey 0..255, normalised in the graph. */
export function ferInfo(url: string): CanonicalModelInfo {
  return {
    id: 'fer',
    url,
    labels: ['angry', 'disgust', 'fear', 'happy', 'sad', 'surprise', 'neutral'],
    inputName: 'input',
    outputName: 'probabilities',
    featuresName: null,
    size: 64,
    boxScale: 1,
    crop: 'fer-box',
    input: 'nhwc-grey-255',
  };
}

/** Whether the network gives the `cnn` feature block (face-api's 256-value embedding). */
export function givesCnnFeatures(info: CanonicalModelInfo | null): boolean {
  return !!info && info.id === 'face-expression' && info.featuresName !== null;
}

/** A user model as GET /api/canonical-models lists it. */
export interface UserCanonicalModel {
  readonly id: string;
  readonly name: string;
  readonly labels: readonly string[];
  readonly url: string;
  readonly input: { readonly name: string; readonly shape: readonly (number | string)[]; readonly layout: string; readonly crop: string };
  readonly outputName: string;
}

/**
 * A listed user model → its info, or an error message saying what is wrong with its sidecar
 * (shown in the canonical panel; the app keeps running).
 */
export function userModelInfo(m: UserCanonicalModel): CanonicalModelInfo | { error: string } {
  const bad = (why: string) => ({ error: `The canonical model "${m.name}" cannot be used: ${why}. Re-export it with python -m training.cnn.export --install.` });
  try {
    reorderIndex(m.labels);
  } catch (err) {
    return bad(err instanceof Error ? err.message : String(err));
  }
  const shape = m.input.shape;
  if (m.input.layout !== 'NCHW' || shape.length !== 4 || shape[1] !== 1 || typeof shape[2] !== 'number' || shape[2] !== shape[3]) {
    return bad(`its input is ${m.input.layout} ${JSON.stringify(shape)}, the app feeds [batch, 1, S, S] grey (NCHW)`);
  }
  if (m.input.crop !== 'aligned') return bad(`its crop "${m.input.crop}" is not the 100 × 100 aligned crop the app cuts`);
  if (shape[2] !== 100) return bad(`its input side is ${shape[2]} px, the aligned crop is 100 px`);
  return { id: m.id, url: m.url, labels: m.labels, inputName: m.input.name, outputName: m.outputName, featuresName: null, size: 100, boxScale: 1, crop: 'aligned', input: 'nchw-grey-unit' };
}
