/**
 * Messages of the face-model worker (faceModel.worker.ts). Every request but `init` and
 * `setIdentity` carries an id that its reply repeats; typed arrays are transferred.
 */

/** What the main thread learns once the model loaded. */
export interface FaceModelInfo {
  readonly preset: string;
  readonly nId: number;
  readonly nExp: number;
  readonly nVertices: number;
  readonly blendshapeNames: readonly string[];
  /** nVertices × 3 cm. */
  readonly reference: Float32Array;
  readonly triangles: Uint16Array | null;
  readonly hasLandmarkModel: boolean;
  /** Linear baseline deltas, 52 × nVertices·3 cm (null: linear.bin missing, see linearError). */
  readonly linearDeltas: Float32Array | null;
  readonly linearError: string | null;
}

/** Per-request cost inside the worker, ms. */
export interface FaceModelTimings {
  /** Landmarks → the 936-vector (normalize.ts). */
  readonly normalizeMs?: number;
  /** Landmark model or expression encoder. */
  readonly expressionMs: number;
  readonly decodeMs: number;
  /** Everything the worker did for this request. */
  readonly totalMs: number;
}

/** Where the expression code comes from. */
export type ExpressionSource =
  /** 468+ MediaPipe landmarks (x, y, z), normalised image coordinates, as the rig has them. */
  | { readonly kind: 'landmarks'; readonly landmarks: Float32Array; readonly aspect: number; readonly mirrored: boolean }
  /** 52 blendweights → the expression encoder. */
  | { readonly kind: 'weights'; readonly weights: Float32Array }
  /** An expression code as is (nExp). */
  | { readonly kind: 'code'; readonly zExp: Float32Array };

export type ToFaceModelWorker =
  | { readonly type: 'init'; readonly vaeUrl: string; readonly vaeSha256: string | null; readonly wasmBaseUrl: string }
  /** The identity code every later `decode` without its own zId uses (null: zeros, the mean face). */
  | { readonly type: 'setIdentity'; readonly zId: Float32Array | null }
  | { readonly type: 'decode'; readonly id: number; readonly expression: ExpressionSource; readonly zId?: Float32Array }
  | { readonly type: 'encodeIdentity'; readonly id: number; readonly neutral: Float32Array };

export type FromFaceModelWorker =
  | { readonly type: 'ready'; readonly info: FaceModelInfo }
  | { readonly type: 'unavailable'; readonly message: string }
  | { readonly type: 'vertices'; readonly id: number; readonly vertices: Float32Array; readonly zExp: Float32Array; readonly timings: FaceModelTimings }
  | { readonly type: 'identityCode'; readonly id: number; readonly zId: Float32Array }
  | { readonly type: 'error'; readonly id: number; readonly message: string };
