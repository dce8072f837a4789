/**
 * The canonical-expression network: onnxruntime-web (WASM, one thread) on the face crop the
 * network was trained on, in the canonical worker. Only same-origin files: the model under
 * /models, the runtime under /wasm/ort.
 */
import * as ort from 'onnxruntime-web/wasm';
import { rgbaToNhwc } from './faceBox';
import { reorderIndex } from './labels';

export interface CanonicalModelInfo {
  readonly url: string;
  /** The network's output order (its sidecar's `labels`). */
  readonly labels: readonly string[];
  readonly inputName: string;
  readonly outputName: string;
  /** Crop side in pixels (112 for face-api). */
  readonly size: number;
  /** Landmark box scale about its centre (1 = tight box). */
  readonly boxScale: number;
}

/** The network itself (in the canonical worker). */
export class CanonicalStage {
  private readonly input: Float32Array;
  private readonly reorder: number[];

  private constructor(
    private readonly session: ort.InferenceSession,
    private readonly info: CanonicalModelInfo,
  ) {
    this.input = new Float32Array(info.size * info.size * 3);
    this.reorder = reorderIndex(info.labels);
  }

  static async create(info: CanonicalModelInfo, wasmBaseUrl: string): Promise<CanonicalStage> {
    ort.env.wasm.wasmPaths = wasmBaseUrl;
    ort.env.wasm.numThreads = 1;
    const res = await fetch(info.url);
    if (!res.ok) throw new Error(`the canonical expression model ${info.url} is missing (HTTP ${res.status}); run npm run setup`);
    const session = await ort.InferenceSession.create(new Uint8Array(await res.arrayBuffer()), { executionProviders: ['wasm'] });
    return new CanonicalStage(session, info);
  }

  /** Probabilities in CANONICAL_LABELS order for one size × size RGBA crop. */
  async classifyCrop(rgba: ArrayLike<number>, size: number): Promise<Float32Array> {
    if (size !== this.info.size || rgba.length !== size * size * 4) throw new Error(`crop is ${size}px / ${rgba.length} bytes, the network takes ${this.info.size}px RGBA`);
    rgbaToNhwc(rgba, this.input);
    const out = await this.session.run({ [this.info.inputName]: new ort.Tensor('float32', this.input, [1, size, size, 3]) });
    const raw = out[this.info.outputName].data as Float32Array;
    return Float32Array.from(this.reorder, (i) => raw[i]);
  }

  async dispose() {
    await this.session.release();
  }
}
