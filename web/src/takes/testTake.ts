/**
 * A synthetic, deterministic take for tests and the export benchmark: N frames at F fps with the
 * jaw opening and closing every 2 s, the head turning (yaw ±0.35 rad over 4 s, some pitch and
 * roll), a blink every 3 s, and a track with two labels (neutral, then joy, which smiles).
 * Landmarks come from a face-shaped point layout, or from MediaPipe's canonical mesh when the
 * caller passes its positions (the benchmark does, so the face-mesh character looks like a face).
 */
import { BLENDSHAPE_COUNT, blendshapeIndex, type BlendshapeName } from '../geometry/blendshapes';
import { FACE_MESH_VERTEX_COUNT, LANDMARK_COUNT, LandmarkIndex } from '../geometry/landmarkGroups';
import { TAKE_FORMAT, TAKE_SCHEMA_VERSION, type Take, type TakeFrame, type TakeRig } from './format';

export interface TestTakeOptions {
  readonly frames?: number;
  readonly fps?: number;
  readonly character?: Take['character'];
  /** 468 × (x, y, z) in cm, y up, the subject's right eye at −x (CanonicalFaceMesh.positionsCm). */
  readonly faceCm?: ArrayLike<number>;
  /** Frame indices where no face was tracked. */
  readonly noFaceFrames?: readonly number[];
  readonly mirrored?: boolean;
  readonly name?: string;
}

const SOURCE = { kind: 'file' as const, label: 'synthetic.webm', widthPx: 640, heightPx: 480 };
const ASPECT = SOURCE.widthPx / SOURCE.heightPx;

// "+ 0" turns -0 into 0, as a JSON round trip would.
const round = (v: number) => Math.round(v * 1e5) / 1e5 + 0;

/** A face-shaped layout (cm, y up): points on a golden-angle spiral over an ellipsoid, named points placed. */
function proceduralFaceCm(): Float32Array {
  const p = new Float32Array(FACE_MESH_VERTEX_COUNT * 3);
  for (let k = 0; k < FACE_MESH_VERTEX_COUNT; k++) {
    const r = Math.sqrt((k + 0.5) / FACE_MESH_VERTEX_COUNT);
    const a = k * 2.399963;
    p[3 * k] = 7 * r * Math.cos(a);
    p[3 * k + 1] = 9 * r * Math.sin(a);
    p[3 * k + 2] = 4 * Math.sqrt(Math.max(0, 1 - r * r));
  }
  const put = (i: number, x: number, y: number, z: number) => p.set([x, y, z], 3 * i);
  const L = LandmarkIndex;
  put(L.foreheadTop, 0, 9, 1.5);
  put(L.chin, 0, -9, 1.5);
  put(L.cheekRight, -7, 0, 0);
  put(L.cheekLeft, 7, 0, 0);
  put(L.noseTip, 0, -1, 5);
  put(L.noseBridge, 0, 2, 4);
  put(L.upperLipInner, 0, -4.4, 3);
  put(L.lowerLipInner, 0, -4.6, 3);
  put(L.mouthCornerRight, -2.2, -4.5, 2.5);
  put(L.mouthCornerLeft, 2.2, -4.5, 2.5);
  put(L.rightEyeOuter, -4.2, 2.5, 2.5);
  put(L.rightEyeInner, -1.4, 2.5, 3);
  put(L.rightEyeUpper, -2.8, 3.2, 3);
  put(L.rightEyeLower, -2.8, 1.9, 3);
  put(L.leftEyeOuter, 4.2, 2.5, 2.5);
  put(L.leftEyeInner, 1.4, 2.5, 3);
  put(L.leftEyeUpper, 2.8, 3.2, 3);
  put(L.leftEyeLower, 2.8, 1.9, 3);
  return p;
}

/** Deterministic per-frame motion (all functions of t in seconds). */
function motion(tS: number, joy: boolean) {
  const jaw = 0.5 - 0.5 * Math.cos((2 * Math.PI * tS) / 2);
  const blinkPhase = (tS % 3) / 0.16; // a 160 ms blink every 3 s
  const blink = blinkPhase < 1 ? 1 - Math.abs(1 - 2 * blinkPhase) : 0;
  return {
    jaw,
    blink,
    smile: joy ? 0.7 : 0,
    yawRad: 0.35 * Math.sin((2 * Math.PI * tS) / 4),
    pitchRad: 0.1 * Math.sin((2 * Math.PI * tS) / 3),
    rollRad: 0.08 * Math.sin((2 * Math.PI * tS) / 5),
    gazeRight: 0.4 * Math.sin((2 * Math.PI * tS) / 2.5),
    offsetX: 0.15 * Math.sin((2 * Math.PI * tS) / 6),
  };
}

/** Rotate (x, y, z) by roll about z, then pitch about x, then yaw about y (Euler YXZ). */
function rotate(x: number, y: number, z: number, yaw: number, pitch: number, roll: number): [number, number, number] {
  const cr = Math.cos(roll), sr = Math.sin(roll);
  const x1 = cr * x - sr * y;
  const y1 = sr * x + cr * y;
  const cp = Math.cos(pitch), sp = Math.sin(pitch);
  const y2 = cp * y1 - sp * z;
  const z2 = sp * y1 + cp * z;
  const cy = Math.cos(yaw), sy = Math.sin(yaw);
  return [cy * x1 + sy * z2, y2, -sy * x1 + cy * z2];
}

function landmarksFor(faceCm: ArrayLike<number>, m: ReturnType<typeof motion>): number[] {
  const out = new Array<number>(LANDMARK_COUNT * 3);
  const lipY = faceCm[LandmarkIndex.lowerLipInner * 3 + 1];
  const chinY = faceCm[LandmarkIndex.chin * 3 + 1];
  // 0.45 of the frame height per 18 cm face; the performer sits left/right by offsetX.
  const pxPerCm = (SOURCE.heightPx * 0.45) / 18;
  const cx = 0.5 - m.offsetX * 0.25;
  for (let i = 0; i < FACE_MESH_VERTEX_COUNT; i++) {
    const x = faceCm[3 * i];
    let y = faceCm[3 * i + 1];
    const z = faceCm[3 * i + 2];
    if (y <= lipY && lipY > chinY) y -= 2.2 * m.jaw * Math.min(1, (lipY - y) / (lipY - chinY) + 0.3);
    // Camera yaw + turns the nose to image-right; pitch + nose down; roll + counter-clockwise.
    const [rx, ry, rz] = rotate(x, y, z, m.yawRad, -m.pitchRad, m.rollRad);
    // The subject's right eye (−x) appears on the image's left in an unmirrored camera frame.
    out[3 * i] = round(cx + (rx * pxPerCm) / SOURCE.widthPx);
    out[3 * i + 1] = round(0.5 - (ry * pxPerCm) / SOURCE.heightPx);
    out[3 * i + 2] = round((-rz * pxPerCm) / SOURCE.widthPx);
  }
  // Iris centres and rims: the eye-corner midpoints, nudged by gaze.
  const irisAt = (first: number, outer: number, inner: number) => {
    for (let k = 0; k < 5; k++) {
      const j = first + k;
      const gx = (out[3 * outer] + out[3 * inner]) / 2 - m.gazeRight * 0.004 + (k === 1 ? 0.004 : k === 3 ? -0.004 : 0);
      const gy = (out[3 * outer + 1] + out[3 * inner + 1]) / 2 + (k === 2 ? -0.004 : k === 4 ? 0.004 : 0);
      out[3 * j] = round(gx);
      out[3 * j + 1] = round(gy);
      out[3 * j + 2] = out[3 * inner + 2];
    }
  };
  irisAt(LandmarkIndex.rightIris, LandmarkIndex.rightEyeOuter, LandmarkIndex.rightEyeInner);
  irisAt(LandmarkIndex.leftIris, LandmarkIndex.leftEyeOuter, LandmarkIndex.leftEyeInner);
  return out;
}

function blendshapesFor(m: ReturnType<typeof motion>): number[] {
  const b = new Array<number>(BLENDSHAPE_COUNT).fill(0);
  const set = (n: BlendshapeName, v: number) => (b[blendshapeIndex(n)] = round(Math.min(1, Math.max(0, v))));
  set('jawOpen', m.jaw);
  set('eyeBlinkLeft', m.blink);
  set('eyeBlinkRight', m.blink);
  set('mouthSmileLeft', m.smile);
  set('mouthSmileRight', m.smile);
  set('cheekSquintLeft', m.smile * 0.5);
  set('cheekSquintRight', m.smile * 0.5);
  // Looking to the performer's right: the left eye looks in, the right eye looks out.
  set('eyeLookInLeft', Math.max(0, m.gazeRight));
  set('eyeLookOutRight', Math.max(0, m.gazeRight));
  set('eyeLookOutLeft', Math.max(0, -m.gazeRight));
  set('eyeLookInRight', Math.max(0, -m.gazeRight));
  return b;
}

/** Column-major 4×4 transform of the pose (rotation YXZ, translation in cm). */
function matrixFor(m: ReturnType<typeof motion>): number[] {
  const c = (x: number, y: number, z: number) => rotate(x, y, z, m.yawRad, -m.pitchRad, m.rollRad);
  const [ax, ay, az] = [c(1, 0, 0), c(0, 1, 0), c(0, 0, 1)];
  return [...ax, 0, ...ay, 0, ...az, 0, m.offsetX * 15, 0, -50, 1].map(round);
}

/** The synthetic take (see the file comment). 1800 frames at 30 fps = the benchmark's 60 s. */
export function makeTestTake(options: TestTakeOptions = {}): Take {
  const n = options.frames ?? 90;
  const fps = options.fps ?? 30;
  const mirrored = options.mirrored ?? true;
  const faceCm = options.faceCm ?? proceduralFaceCm();
  const noFace = new Set(options.noFaceFrames ?? []);
  // The last frame lasts one frame period: the take ends after it (validate.ts requires it).
  const durationMs = Math.round((n * 1000) / fps);
  const halfMs = Math.round(durationMs / 2);
  const sign = mirrored ? -1 : 1;
  const frames: TakeFrame[] = [];
  for (let i = 0; i < n; i++) {
    const tMs = Math.round((i * 1000) / fps);
    const joy = tMs >= halfMs;
    const label = joy ? 'joy' : 'neutral';
    if (noFace.has(i)) {
      frames.push({ tMs, face: false, landmarks: null, blendshapes: null, rigBlendshapes: null, matrix: null, headPose: null, rig: null, features: null, posterior: null, label, canonical: null });
      continue;
    }
    const m = motion(tMs / 1000, joy);
    const bs = blendshapesFor(m);
    const eyeOpen = round(1 - m.blink);
    const rig: TakeRig = {
      faceFound: true,
      headOffsetX: round(sign * m.offsetX),
      headOffsetY: 0,
      headScale: 1,
      headRollRad: round(sign * m.rollRad),
      headYawRad: round(sign * m.yawRad),
      headPitchRad: round(m.pitchRad),
      eyeOpenScreenLeft: eyeOpen,
      eyeOpenScreenRight: eyeOpen,
      autoBlink: false,
      gazeX: round(-sign * m.gazeRight),
      gazeY: 0,
      jawOpen: round(m.jaw),
      mouthSmile: round(m.smile),
      mouthFrown: 0,
      mouthPucker: 0,
      mouthFunnel: 0,
      mouthStretch: 0,
      mouthShiftX: 0,
      browRaiseScreenLeft: 0,
      browRaiseScreenRight: 0,
      sourceAspect: ASPECT,
      mirrored,
    };
    frames.push({
      tMs,
      face: true,
      landmarks: landmarksFor(faceCm, m),
      blendshapes: bs,
      rigBlendshapes: bs,
      matrix: matrixFor(m),
      // Camera pitch + = nose down; the motion's pitch is chin up.
      headPose: { yawRad: round(m.yawRad), pitchRad: round(-m.pitchRad), rollRad: round(m.rollRad), translationCm: [round(m.offsetX * 15), 0, -50] },
      rig,
      features: null,
      posterior: null,
      label,
      canonical: null,
    });
  }
  return {
    format: TAKE_FORMAT,
    schemaVersion: TAKE_SCHEMA_VERSION,
    id: null,
    name: options.name ?? 'Synthetic take',
    createdAt: '2026-01-02T03:04:05.000Z',
    source: SOURCE,
    fps,
    durationMs,
    character: options.character ?? { kind: 'cutout', id: 'fox' },
    recognizer: null,
    frames,
    track: {
      labels: ['neutral', 'joy'],
      segments:
        n > 0
          ? [
              { startMs: 0, endMs: halfMs, label: 'neutral' },
              { startMs: halfMs, endMs: durationMs, label: 'joy' },
            ]
          : [],
      origin: 'live',
      modelId: null,
    },
    video: null,
  };
}
