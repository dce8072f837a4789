/**
 * The live session: wires a frame source to the tracking worker and the worker's results to the
 * characters, overlay and panels. It owns the animation loop; React only hears a low-rate snapshot
 * (4 Hz) through `onSnapshot`, so per-frame work never goes through React.
 */
import { SWAP_SLOTS, type Character, type CutoutCharacter } from '../characters/types';
import { blendWithCanonical } from '../expressions/calibration';
import { canonicalSwaps, swapsForLabel, type ExpressionBindings, type SwapTracker } from '../characters/expressionBindings';
import { DEFAULT_RIG_SETTINGS, type RigSettings } from '../characters/rig';
import type { FrameSource } from '../capture/frameSource';
import type { FeatureMode, FrameResult, PipelineMode } from '../inference/frameResult';
import type { FaceSelection, TrackerConfig } from '../inference/protocol';
import { StageStats, type StageSummary } from '../inference/stageStats';
import { TrackerClient, type TrackerStatus } from '../inference/trackerClient';
import { CANONICAL_MODEL, MEDIAPIPE_WASM_BASE, MODELS, ORT_WASM_BASE } from '../models/manifest';
import { drawOverlay, uniqueEdges, type OverlayOptions } from '../ui/overlay';
import type { Settings } from '../state/settings';

export interface SessionSnapshot {
  readonly tracker: TrackerStatus;
  readonly sourceLabel: string | null;
  readonly faceCount: number;
  /** Milliseconds since a face was last seen (Infinity: never). */
  readonly msSinceFace: number;
  readonly framesProcessed: number;
  readonly droppedFrames: number;
  readonly fps: number;
  readonly stages: readonly StageSummary[];
  /** performance.now() (ms since navigation) when the first face was tracked. */
  readonly firstFrameMs: number | null;
  /** The worker's last per-frame failure if it happened in the last two seconds (e.g. a model that does not fit the features). */
  readonly frameError: string | null;
  /** Whether the canonical network loaded (null: not yet told, or off). */
  readonly canonical: { readonly ok: boolean; readonly message: string } | null;
  /** The canonical network is paused because a custom set is active. */
  readonly canonicalPaused: boolean;
}

export function rigSettingsFrom(s: Settings): RigSettings {
  return {
    ...DEFAULT_RIG_SETTINGS,
    mirror: s.mirror,
    smoothingEnabled: s.smoothingEnabled,
    smoothing: { ...DEFAULT_RIG_SETTINGS.smoothing, minCutoffHz: s.minCutoffHz, beta: s.beta },
  };
}

export function trackerConfigFrom(s: Settings, features: FeatureMode = 'off'): TrackerConfig {
  return {
    modelUrl: MODELS.faceLandmarker.url,
    wasmBaseUrl: MEDIAPIPE_WASM_BASE,
    delegate: s.delegate,
    maxFaces: s.maxFaces,
    faceSelection: s.faceSelection as FaceSelection,
    rig: rigSettingsFrom(s),
    features,
    canonical: s.canonicalModel === 'off' ? null : { ...CANONICAL_MODEL, labels: [...CANONICAL_MODEL.labels] },
    ortWasmBaseUrl: ORT_WASM_BASE,
  };
}

export class LiveSession {
  readonly tracker = new TrackerClient();
  readonly stats = new StageStats(900);
  private source: FrameSource | null = null;
  private characters: Character[] = [];
  private overlay: CanvasRenderingContext2D | null = null;
  private overlayOptions: OverlayOptions = { points: false, mesh: true, axes: true };
  private meshEdges: Uint16Array | null = null;
  private latest: FrameResult | null = null;
  private rendered: FrameResult | null = null;
  private raf = 0;
  private lastSnapshotMs = 0;
  private lastFaceMs = -Infinity;
  private framesProcessed = 0;
  private firstFrameMs: number | null = null;
  private mode: PipelineMode = 'full';
  private bindings: ExpressionBindings = {};
  private swapTracker: SwapTracker = { label: null };
  private featureMode: FeatureMode = 'off';
  private lastSettings: Settings | null = null;
  private frameListeners = new Set<(r: FrameResult) => void>();
  private lastFrameError: { message: string; atMs: number } | null = null;
  private canonicalRestLabel: string | null = null;
  private blendCanonical = false;
  /** Called with each processed result after rendering (blendshape panel, tests). */
  onFrame: (r: FrameResult) => void = () => {};
  onSnapshot: (s: SessionSnapshot) => void = () => {};

  constructor() {
    this.tracker.onResult = (r) => {
      this.latest = r;
      this.framesProcessed++;
      this.stats.frameDone(performance.now());
      for (const k of ['captureMs', 'queueMs', 'landmarksMs', 'poseMs', 'rigMs', 'featuresMs', 'classifyMs', 'canonicalCropMs', 'canonicalMs', 'workerMs'] as const) {
        this.stats.record(k.replace(/Ms$/, ''), r.timings[k]);
      }
      if (r.faceCount > 0) {
        this.lastFaceMs = performance.now();
        if (this.firstFrameMs === null) this.firstFrameMs = performance.now();
      }
    };
    this.tracker.onStatus = () => this.snapshot(true);
    this.tracker.onCanonicalStatus = () => this.snapshot(true);
    this.tracker.onFrameError = (message) => {
      this.lastFrameError = { message, atMs: performance.now() };
    };
    this.loop = this.loop.bind(this);
    this.raf = requestAnimationFrame(this.loop);
    void fetch(MODELS.canonicalFaceMesh.url)
      .then((r) => (r.ok ? r.json() : null))
      .then((j) => {
        if (j && Array.isArray(j.triangles)) this.meshEdges = uniqueEdges(j.triangles);
      })
      .catch(() => {
        // The overlay then shows points and axes only.
      });
  }

  async init(settings: Settings): Promise<number> {
    this.tracker.canonicalStatus = null;
    this.mode = settings.trackingOnly ? 'landmarksOnly' : 'full';
    return this.tracker.init(trackerConfigFrom(settings, this.featureMode));
  }

  applySettings(settings: Settings) {
    this.lastSettings = settings;
    this.mode = settings.trackingOnly ? 'landmarksOnly' : 'full';
    this.overlayOptions = { points: settings.showPoints, mesh: settings.showMesh, axes: settings.showAxes };
    this.tracker.configure(settings.faceSelection, rigSettingsFrom(settings), this.featureMode);
  }

  /** Recogniser features the worker computes on every frame (an open expression set needs them to record). */
  setFeatureMode(mode: FeatureMode) {
    if (mode === this.featureMode) return;
    this.featureMode = mode;
    if (this.lastSettings) this.applySettings(this.lastSettings);
  }

  /** Switch the canonical network on or off (its own worker; the landmarker keeps running). */
  setCanonical(settings: Settings) {
    const c = trackerConfigFrom(settings);
    this.canonicalRestLabel = null;
    this.tracker.setCanonical(c.canonical, c.ortWasmBaseUrl);
    this.snapshot(true);
  }

  /**
   * Take the performer's last frames as the rest pose: for the rig, and for the canonical
   * expressions, whose label at rest (a face that smiles at rest reads as joy) then counts as neutral.
   */
  async setRest(): Promise<{ ok: boolean; message: string }> {
    const r = await this.tracker.setRest();
    if (r.ok) this.canonicalRestLabel = this.latest?.canonical?.label ?? null;
    return r;
  }

  async resetRest(): Promise<{ ok: boolean; message: string }> {
    this.canonicalRestLabel = null;
    return this.tracker.resetRest();
  }

  /** Run a trained expression model (its JSON document) on every frame, or none. */
  async setModel(doc: unknown | null, options: { blendCanonical?: boolean } = {}): Promise<{ ok: boolean; message: string; labels: readonly string[] }> {
    this.swapTracker = { label: null };
    const r = await this.tracker.setModel(doc);
    // While a custom set drives the cutout, the canonical network pauses: its core goes back to
    // the landmarker (the custom recogniser's throughput bar), and the panel says so — except for
    // a calibration set ("Teach Mimic your face"), whose decisions blend with the network's.
    this.blendCanonical = doc !== null && r.ok && options.blendCanonical === true;
    this.tracker.pauseCanonical(doc !== null && r.ok && !this.blendCanonical);
    this.snapshot(true);
    return r;
  }

  /** Hear every rendered frame (recording takes, the probability plot); returns the unsubscribe. */
  addFrameListener(listener: (r: FrameResult) => void): () => void {
    this.frameListeners.add(listener);
    return () => this.frameListeners.delete(listener);
  }

  setPipelineMode(mode: PipelineMode) {
    this.mode = mode;
  }

  setOverlayCanvas(canvas: HTMLCanvasElement | null) {
    this.overlay = canvas?.getContext('2d') ?? null;
  }

  setCharacters(characters: Character[]) {
    this.characters = characters;
    this.rendered = null;
    this.swapTracker = { label: null };
  }

  /** Which artwork each recognised expression shows on the cutout (applied when the label changes). */
  setExpressionBindings(bindings: ExpressionBindings) {
    this.bindings = bindings;
    this.swapTracker = { label: null };
  }

  /** Switch input. The previous source is stopped; timestamps keep increasing across sources. */
  setSource(source: FrameSource | null) {
    this.source?.stop();
    this.tracker.clearPending();
    this.source = source;
    this.latest = null;
    this.lastFaceMs = -Infinity;
    this.tracker.newSource();
    source?.start((image, ts) => {
      this.tracker.offer(image, ts, this.mode);
    });
    this.snapshot(true);
  }

  get currentSource() {
    return this.source;
  }

  get latestResult() {
    return this.latest;
  }

  private loop(nowMs: number) {
    this.raf = requestAnimationFrame(this.loop);
    const r = this.latest;
    if (r && r !== this.rendered) {
      this.rendered = r;
      // A trained custom set decides the artwork; without one, the canonical network's seven poses do.
      if (r.recognition && this.blendCanonical && r.canonical) {
        const rc = r.recognition;
        this.applyExpression(blendWithCanonical(rc.labels, rc.posterior, r.canonical.labels, r.canonical.posterior).label);
      } else if (r.recognition) this.applyExpression(r.recognition.label);
      else if (r.canonical) this.applyExpression(r.canonical.label === this.canonicalRestLabel ? 'neutral' : r.canonical.label, true);
      // Canonical off (or no face): the automatic rig has the artwork back.
      else this.applyExpression('neutral', true);
      if (r.rig && this.mode === 'full') {
        for (const c of this.characters) {
          const t0 = performance.now();
          c.render(r.rig);
          this.stats.record(`render:${c.kind}`, performance.now() - t0);
        }
      }
      // Landmarks-only is the benchmark's baseline: nothing drawn beyond the video itself.
      if (this.overlay && this.mode === 'full') {
        const t0 = performance.now();
        const cv = this.overlay.canvas;
        if (cv.width !== r.sourceWidthPx || cv.height !== r.sourceHeightPx) {
          cv.width = r.sourceWidthPx;
          cv.height = r.sourceHeightPx;
        }
        drawOverlay(this.overlay, r, this.meshEdges, this.overlayOptions);
        this.stats.record('overlay', performance.now() - t0);
      }
      this.onFrame(r);
      for (const l of this.frameListeners) l(r);
    }
    if (nowMs - this.lastSnapshotMs > 250) this.snapshot(false);
  }

  /** Swap the cutout's artwork when the smoothed expression label changes (seed 000 [0094]). */
  private applyExpression(label: string, canonical = false) {
    const cutout = this.characters.find((c): c is CutoutCharacter => c.kind === 'cutout');
    if (!cutout) return;
    // The tracker key keeps the two sources apart, so switching between them re-applies.
    const key = canonical ? `canonical:${label}` : label;
    if (this.swapTracker.label === key) return;
    this.swapTracker = { label: key };
    const swaps = canonical ? canonicalSwaps(label, cutout.slots) : swapsForLabel(label, this.bindings, cutout.slots);
    if (swaps) for (const slot of SWAP_SLOTS) cutout.setSwap(slot, swaps[slot]);
  }

  private snapshot(force: boolean) {
    const now = performance.now();
    if (!force && now - this.lastSnapshotMs < 250) return;
    this.lastSnapshotMs = now;
    this.onSnapshot({
      tracker: this.tracker.status,
      sourceLabel: this.source?.label ?? null,
      faceCount: this.latest?.faceCount ?? 0,
      msSinceFace: now - this.lastFaceMs,
      framesProcessed: this.framesProcessed,
      droppedFrames: this.tracker.droppedFrames,
      fps: this.stats.fps(),
      stages: this.stats.summary(),
      firstFrameMs: this.firstFrameMs,
      canonical: this.tracker.canonicalStatus,
      canonicalPaused: this.tracker.canonicalPaused,
      frameError: this.lastFrameError && now - this.lastFrameError.atMs < 2000 ? this.lastFrameError.message : null,
    });
  }

  dispose() {
    cancelAnimationFrame(this.raf);
    this.source?.stop();
    this.tracker.dispose();
  }
}
