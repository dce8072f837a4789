/**
 * The canonical-expression network: onnxruntime-web (WASM, one thread) on the face crop the
 * network was trained on, in the canonical worker. Only same-origin files: the model under
 * /models (or the server's /api/canonical-models for user models), the runtime under /wasm/ort.
 */
import * as ort from 'onnxruntime-web/wasm';
import { CNN_FEATURE_SIZE } from '../features/schema';
import { reorderIndex } from '../classify/canonicalLabels';
import { inputTensorData, type CanonicalModelInfo, type CropPixels } from './modelInfo';

export type { CanonicalModelInfo } from './modelInfo';

/** One crop's answer: probabilities in CANONICAL_LABELS order, and the `cnn` block when the network gives it. */
export interface CanonicalOutput {
  readonly probabilities: Float32Array;
  readonly features: Float32Array | null;
}

/** The network itself (in the canonical worker). */
export class CanonicalStage {
  private input: Float32Array | undefined;
  private readonly reorder: number[];
  private readonly outputs: string[];

  private constructor(
    private readonly session: ort.InferenceSession,
    private readonly info: CanonicalModelInfo,
  ) {
    this.reorder = reorderIndex(info.labels);
    for (const name of [info.inputName]) {
      if (!session.inputNames.includes(name)) throw new Error(`the model has no input "${name}" (it has ${session.inputNames.join(', ')})`);
    }
    this.outputs = [info.outputName, ...(info.featuresName ? [info.featuresName] : [])];
    for (const name of this.outputs) {
      if (!session.outputNames.includes(name)) throw new Error(`the model has no output "${name}" (it has ${session.outputNames.join(', ')}); re-run its converter`);
    }
  }

  static async create(info: CanonicalModelInfo, wasmBaseUrl: string): Promise<CanonicalStage> {
    ort.env.wasm.wasmPaths = wasmBaseUrl;
    ort.env.wasm.numThreads = 1;
    const res = await fetch(info.url);
    if (!res.ok) throw new Error(`the canonical expression model ${info.url} is missing (HTTP ${res.status}); run npm run setup`);
    let session: ort.InferenceSession;
    try {
      session = await ort.InferenceSession.create(new Uint8Array(await res.arrayBuffer()), { executionProviders: ['wasm'], graphOptimizationLevel: 'all' });
    } catch (err) {
      throw new Error(`${info.url} is not a model onnxruntime can load (${err instanceof Error ? err.message : String(err)})`);
    }
    return new CanonicalStage(session, info);
  }

  /** Probabilities (CANONICAL_LABELS order) and the embedding for one crop. */
  async classifyCrop(px: CropPixels): Promise<CanonicalOutput> {
    const { data, dims } = inputTensorData(this.info, px, this.input);
    this.input = data;
    const out = await this.session.run({ [this.info.inputName]: new ort.Tensor('float32', data, dims) }, this.outputs);
    const raw = out[this.info.outputName].data as Float32Array;
    if (raw.length !== this.reorder.length) throw new Error(`the network gave ${raw.length} probabilities for ${this.reorder.length} labels`);
    const probabilities = Float32Array.from(this.reorder, (i) => raw[i]);
    let features: Float32Array | null = null;
    if (this.info.featuresName) {
      const f = out[this.info.featuresName].data as Float32Array;
      if (f.length !== CNN_FEATURE_SIZE) throw new Error(`the network's ${this.info.featuresName} has ${f.length} values, the cnn block ${CNN_FEATURE_SIZE}`);
      features = Float32Array.from(f);
    }
    return { probabilities, features };
  }

  async dispose() {
    await this.session.release();
  }
}
