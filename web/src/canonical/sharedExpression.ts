/**
 * The shared expression network of seed 001 (models/characters/shared_expression.onnx, written by
 * `python -m training.characters.ship`): the fully connected layers trained on the characters'
 * renders, on top of face-api's convolutional layers. It maps face-api's 256-value embedding of a
 * face to FC6, the feature space performer and character faces share; the canonical worker runs it
 * right after face-api, on the same runtime.
 */
import * as ort from 'onnxruntime-web/wasm';
import { CNN_FEATURE_SIZE } from '../features/schema';

export const SHARED_EXPRESSION_INPUT = 'features';
export const SHARED_EXPRESSION_OUTPUT = 'fc6';

export class SharedExpressionStage {
  private constructor(private readonly session: ort.InferenceSession) {}

  /** Load it (ort.env is set up by the canonical stage). Throws with what to do when the file is missing or not a model. */
  static async create(url: string): Promise<SharedExpressionStage> {
    const res = await fetch(url);
    if (!res.ok) throw new Error(`the shared expression network ${url} is missing (HTTP ${res.status}); run npm run setup`);
    let session: ort.InferenceSession;
    try {
      session = await ort.InferenceSession.create(new Uint8Array(await res.arrayBuffer()), { executionProviders: ['wasm'], graphOptimizationLevel: 'all' });
    } catch (err) {
      throw new Error(`${url} is not a model onnxruntime can load (${err instanceof Error ? err.message : String(err)})`);
    }
    if (!session.inputNames.includes(SHARED_EXPRESSION_INPUT) || !session.outputNames.includes(SHARED_EXPRESSION_OUTPUT)) {
      throw new Error(`${url} has inputs ${session.inputNames.join(', ')} and outputs ${session.outputNames.join(', ')}, not ${SHARED_EXPRESSION_INPUT} → ${SHARED_EXPRESSION_OUTPUT}: rebuild it with python -m training.characters.ship`);
    }
    return new SharedExpressionStage(session);
  }

  /** FC6 of one face from face-api's embedding. */
  async fc6(features: Float32Array): Promise<Float32Array> {
    if (features.length !== CNN_FEATURE_SIZE) throw new Error(`the shared expression network takes ${CNN_FEATURE_SIZE} features, got ${features.length}`);
    const out = await this.session.run({ [SHARED_EXPRESSION_INPUT]: new ort.Tensor('float32', features, [1, CNN_FEATURE_SIZE]) }, [SHARED_EXPRESSION_OUTPUT]);
    return Float32Array.from(out[SHARED_EXPRESSION_OUTPUT].data as Float32Array);
  }

  async dispose() {
    await this.session.release();
  }
}
