/**
 * Messages of the canonical-expression worker. The tracking worker sends it face crops over a
 * MessagePort (the main thread wires the two at init) and hears results back on the same port;
 * the main thread hears only whether the network loaded.
 */
import type { CanonicalResult } from './result';
import type { CanonicalModelInfo } from './modelInfo';

/** Main thread → canonical worker. */
export type ToCanonicalWorker = {
  readonly type: 'init';
  readonly info: CanonicalModelInfo;
  readonly wasmBaseUrl: string;
  /** The tracking worker's end is the other port of the channel. */
  readonly port: MessagePort;
  /** The shared expression network (seed 001) to run on the network's embedding, or null (none, or a network without one). */
  readonly sharedExpressionUrl: string | null;
};

/** Canonical worker → main thread. */
export type CanonicalStatusMessage =
  | { readonly type: 'canonical'; readonly ok: boolean; readonly message: string }
  /** Whether the shared expression network loaded (perceptual retargeting works without it, on geometry alone). */
  | { readonly type: 'sharedExpression'; readonly ok: boolean; readonly message: string };

/** Tracking worker → canonical worker (over the port). */
export type CropMessage =
  | {
      readonly type: 'crop';
      /** size × size × channels bytes (RGBA for box crops, grey for the aligned crop), transferred. */
      readonly pixels: Uint8Array | Uint8ClampedArray;
      readonly size: number;
      readonly channels: 1 | 4;
      /** Run the shared expression network on this crop too: only a retarget pack that compares FC6 reads it. */
      readonly expression: boolean;
    }
  /** A new source: forget the smoothing. */
  | { readonly type: 'reset' };

/** Canonical worker → tracking worker (over the port): one per crop. */
export type CanonicalReply =
  | {
      readonly type: 'result';
      readonly result: CanonicalResult;
      /** The `cnn` feature block of this crop (face-api's embedding), or null for networks without one. */
      readonly features: Float32Array | null;
      /** The shared expression network's FC6 of this crop (seed 001's expression feature), or null. */
      readonly expression: Float32Array | null;
      readonly inferMs: number;
      /** Time of the shared expression network alone (included in inferMs), when it ran. */
      readonly expressionMs?: number;
    }
  | { readonly type: 'error'; readonly message: string };
