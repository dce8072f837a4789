/**
 * Messages between the main thread and the tracking worker, as discriminated unions so both sides
 * are checked by the compiler (no `any` in the protocol).
 */
import type { RigSettings } from '../rig/rig';
import type { CanonicalModelInfo } from '../canonical/modelInfo';
import type { RetargetMode } from '../rig/retarget';
import type { FeatureMode, FrameResult, PipelineMode } from './frameResult';

/** Landmarker delegate: CPU by default; GPU is opt-in because headless/GPU-less browsers emulate it slowly. */
export type Delegate = 'CPU' | 'GPU';

/** Which face drives the characters when several are in view. */
export type FaceSelection = 'largest' | 'central' | 'screenLeft' | 'screenRight';

export interface TrackerConfig {
  /** URL of the FaceLandmarker .task bundle (same origin). */
  readonly modelUrl: string;
  /** Folder holding MediaPipe's WASM files (same origin). */
  readonly wasmBaseUrl: string;
  readonly delegate: Delegate;
  /** Upper bound on faces the landmarker looks for (≥ 2 to be able to report a crowd). */
  readonly maxFaces: number;
  readonly faceSelection: FaceSelection;
  readonly rig: RigSettings;
  /** Recogniser features computed per frame ('off' until something uses them). */
  readonly features: FeatureMode;
  /** The canonical-expression network, or null for none. */
  readonly canonical: CanonicalModelInfo | null;
  /**
   * Batch mode and clip analysis: the canonical network sees every frame and each result waits for
   * its own frame's answer (probabilities and `cnn` block), so the output is deterministic.
   * Live (false): every few frames, answers attached as they arrive.
   */
  readonly canonicalEveryFrame?: boolean;
  /** Folder of onnxruntime-web's WASM files (same origin). */
  readonly ortWasmBaseUrl: string;
  /** The shared expression network (seed 001), run after face-api on its embedding; null or absent: none. */
  readonly sharedExpressionUrl?: string | null;
}

/** Where perceptual retargeting stands, as the worker reports it after setRetarget. */
export interface RetargetStatus {
  readonly characterId: string | null;
  readonly mode: RetargetMode;
  /** 'ready': retrieving per frame; 'loading' the pack; 'failed' (message says why; the character stays geometric); 'off'. */
  readonly state: 'off' | 'loading' | 'ready' | 'failed';
  readonly message: string;
  /** Entries in the pack, α and β (ready only). */
  readonly entries?: number;
  readonly alpha?: number;
  readonly beta?: number;
}

export type ToWorker =
  | { readonly type: 'init'; readonly config: TrackerConfig }
  /** Wire (port: this worker's end of the channel to the canonical worker) or unwire the canonical network. */
  | {
      readonly type: 'setCanonical';
      readonly port: MessagePort | null;
      /** How to cut its crop (null with no port). */
      readonly crop: Pick<CanonicalModelInfo, 'size' | 'boxScale' | 'crop'> | null;
      /** The network gives the `cnn` feature block. */
      readonly cnn: boolean;
    }
  /** Stop or resume sending crops to the canonical network (it stays loaded). */
  | { readonly type: 'pauseCanonical'; readonly paused: boolean }
  | { readonly type: 'configure'; readonly faceSelection: FaceSelection; readonly rig: RigSettings; readonly features: FeatureMode }
  | {
      readonly type: 'frame';
      readonly frameId: number;
      /** The frame, transferred (not copied): a VideoFrame from a <video>, or an ImageBitmap. */
      readonly image: ImageBitmap | VideoFrame;
      readonly sourceTimestampMs: number;
      /** performance.timeOrigin + performance.now() on the main thread when posted (absolute, comparable across threads). */
      readonly postedAtMs: number;
      readonly captureMs: number;
      readonly mode: PipelineMode;
    }
  /** A new source starts: keep timestamps increasing but forget filters. */
  | { readonly type: 'newSource' }
  /** Activate a trained model (its JSON document), or none with null. */
  | { readonly type: 'setModel'; readonly model: unknown | null; readonly blendCanonical: boolean }
  | { readonly type: 'setRest' }
  | { readonly type: 'resetRest' }
  /** Retarget onto this character in this mode (its pack under packBaseUrl), or none with null. */
  | {
      readonly type: 'setRetarget';
      readonly characterId: string | null;
      readonly mode: RetargetMode;
      readonly packBaseUrl: string;
      /** The character's rig controls: a pack made for others (the rig changed since) is refused. */
      readonly controlNames: readonly string[] | null;
    };

export type FromWorker =
  | { readonly type: 'ready'; readonly loadMs: number; readonly delegate: Delegate }
  | { readonly type: 'loadError'; readonly message: string }
  | { readonly type: 'result'; readonly result: FrameResult }
  | { readonly type: 'frameError'; readonly frameId: number; readonly message: string }
  | { readonly type: 'rest'; readonly ok: boolean; readonly message: string }
  | { readonly type: 'model'; readonly ok: boolean; readonly message: string; readonly labels: readonly string[] }
  | { readonly type: 'retarget'; readonly status: RetargetStatus };
