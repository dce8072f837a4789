/**
 * Which recognisers run: the canonical network the settings choose, and the custom-expression
 * model. The two interlock — a custom set pauses the network (its core goes back to the
 * landmarker), and a set that reads the network's embedding (the `cnn` block) forces face-api's
 * network on, whatever the setting.
 */
import { CANONICAL_MODEL, CANONICAL_MODELS, MODELS, ORT_WASM_BASE } from '../models/manifest';
import { api } from '../api/client';
import { resolveCanonical } from '../canonical/choice';
import { givesCnnFeatures } from '../canonical/modelInfo';
import type { TrackerClient } from '../inference/trackerClient';
import type { Settings } from '../state/settings';
import { modelReadsCnn } from '../state/trackerConfig';
import type { ActiveModel, SessionPort } from '../session/port';

/** Named from the port, so the session and this module cannot drift from what features call. */
export type ModelOptions = NonNullable<Parameters<SessionPort['setModel']>[1]>;
export type ModelAnswer = Awaited<ReturnType<SessionPort['setModel']>>;

export class RecognizerWiring {
  private model: ActiveModel | null = null;
  /** The active model reads the `cnn` block: face-api's network runs, unpaused, whatever the setting. */
  private readsCnn = false;
  private canonicalNote: string | null = null;
  private canonicalError: string | null = null;
  private canonicalSeq = 0;

  /**
   * `settings` gives the settings last applied (a model that changes `readsCnn` re-wires the
   * network with them); `changed` hears every re-wiring, for the snapshot.
   */
  constructor(
    private readonly tracker: TrackerClient,
    private readonly settings: () => Settings | null,
    private readonly changed: () => void,
  ) {}

  /** The custom-expression model running now, or null. */
  get activeModel(): ActiveModel | null {
    return this.model;
  }

  /** Why a network other than the chosen one runs, or null. */
  get note(): string | null {
    return this.canonicalNote;
  }

  /** The network's state for the panel: why none runs (the server could not offer it), else the worker's word. */
  get canonicalStatus(): { ok: boolean; message: string } | null {
    return this.canonicalError ? { ok: false, message: this.canonicalError } : this.tracker.canonicalStatus;
  }

  /**
   * Wire the network the settings choose, or face-api's while the active set reads its embedding
   * (the `cnn` block). A user model the server cannot offer leaves none running, with the reason.
   */
  async applyCanonical(settings: Settings) {
    const seq = ++this.canonicalSeq;
    const resolved = await resolveCanonical(settings.canonicalModel, CANONICAL_MODELS, api.listCanonicalModels);
    if (seq !== this.canonicalSeq) return; // a newer choice won
    let info = resolved.info;
    this.canonicalNote = null;
    if (this.readsCnn && !givesCnnFeatures(info)) {
      info = CANONICAL_MODEL;
      this.canonicalNote = "The active set reads CNN features, so face-api's network runs while it is active.";
    }
    this.canonicalError = info === resolved.info ? resolved.error : null;
    if ((info?.id ?? null) !== this.tracker.canonicalModelId) this.tracker.setCanonical(info, ORT_WASM_BASE, MODELS.sharedExpression.url);
    this.changed();
  }

  /** Run a trained expression model (its JSON document) on every frame, or none. */
  async setModel(doc: unknown | null, options: ModelOptions): Promise<ModelAnswer> {
    const blend = options.blendCanonical === true;
    const r = await this.tracker.setModel(doc, blend);
    this.model = doc !== null && r.ok
      ? { doc, setId: options.setId ?? null, modelId: options.modelId ?? null, setName: options.setName ?? null }
      : null;
    // While a custom set drives the cutout, the canonical network pauses: its core goes back to
    // the landmarker (the custom recogniser's throughput bar), and the panel says so — except for
    // a calibration set ("Teach Mimic your face"), whose decisions blend with the network's.
    // A set that reads the cnn block needs the network on every few frames: never paused.
    const readsCnn = doc !== null && r.ok && modelReadsCnn(doc);
    this.tracker.pauseCanonical(doc !== null && r.ok && !blend && !readsCnn);
    if (readsCnn !== this.readsCnn) {
      this.readsCnn = readsCnn;
      const settings = this.settings();
      if (settings) await this.applyCanonical(settings);
    }
    this.changed();
    return r;
  }
}
