/**
 * The live session: wires a frame source to the tracking worker and the worker's results to the
 * characters, overlay and panels. It owns the animation loop; React only hears a low-rate snapshot
 * (4 Hz) through `onSnapshot`, so per-frame work never goes through React.
 */
import { SWAP_SLOTS, type Character, type CutoutCharacter } from '../characters/types';
import { canonicalSwaps, swapsForLabel, type ExpressionBindings, type SwapTracker } from '../characters/expressionBindings';
import { showsCanonicalArtwork } from '../classify/decision';
import type { FrameSource } from '../capture/frameSource';
import type { FeatureMode, FrameResult, PipelineMode } from '../inference/frameResult';
import { StageStats } from '../inference/stageStats';
import { TrackerClient } from '../inference/trackerClient';
import { CANONICAL_MODEL, CANONICAL_MODELS, MODELS, ORT_WASM_BASE } from '../models/manifest';
import { api } from '../api/client';
import { resolveCanonical } from '../canonical/choice';
import { givesCnnFeatures } from '../canonical/modelInfo';
import { drawOverlay, uniqueEdges, type OverlayOptions } from '../ui/overlay';
import type { Settings } from '../state/settings';
import { modelReadsCnn, rigSettingsFrom, trackerConfigFrom } from '../state/trackerConfig';
import type { ActiveModel, PlaybackDriver, SessionPort, SessionSnapshot } from '../session/port';

export class LiveSession implements SessionPort {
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
  /** The active model reads the `cnn` block: face-api's network runs, unpaused, whatever the setting. */
  private readsCnn = false;
  private canonicalNote: string | null = null;
  private canonicalError: string | null = null;
  private canonicalSeq = 0;
  private resultListeners = new Set<(r: FrameResult) => void>();
  private playback: PlaybackDriver | null = null;
  private model: ActiveModel | null = null;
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
      for (const l of this.resultListeners) l(r);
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
    this.lastSettings = settings;
    this.mode = settings.trackingOnly ? 'landmarksOnly' : 'full';
    // The canonical network is wired by applyCanonical (a user model is listed by the server first).
    const ready = this.tracker.init({ ...trackerConfigFrom(settings, this.featureMode), canonical: null });
    void this.applyCanonical(settings);
    return ready;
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

  /** The settings last applied (null before the first). */
  get settings(): Settings | null {
    return this.lastSettings;
  }

  /** Switch the canonical network (its own worker; the landmarker keeps running). */
  setCanonical(settings: Settings) {
    void this.applyCanonical(settings);
  }

  /**
   * Wire the network the settings choose, or face-api's while the active set reads its embedding
   * (the `cnn` block). A user model the server cannot offer leaves none running, with the reason.
   */
  private async applyCanonical(settings: Settings) {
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
    if ((info?.id ?? null) !== this.tracker.canonicalModelId) this.tracker.setCanonical(info, ORT_WASM_BASE);
    this.snapshot(true);
  }

  /**
   * Take the performer's last frames as the rest pose: for the rig, and for the canonical
   * expressions, whose label at rest (a face that smiles at rest reads as joy) then counts as
   * neutral (the worker's decision keeps it: classify/decision.ts).
   */
  setRest(): Promise<{ ok: boolean; message: string }> {
    return this.tracker.setRest();
  }

  resetRest(): Promise<{ ok: boolean; message: string }> {
    return this.tracker.resetRest();
  }

  /** Run a trained expression model (its JSON document) on every frame, or none. */
  async setModel(
    doc: unknown | null,
    options: { blendCanonical?: boolean; setId?: number; modelId?: number; setName?: string } = {},
  ): Promise<{ ok: boolean; message: string; labels: readonly string[] }> {
    this.swapTracker = { label: null };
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
      if (this.lastSettings) await this.applyCanonical(this.lastSettings);
    }
    this.snapshot(true);
    return r;
  }

  /** The custom-expression model running now (takes record it; re-decoding uses it), or null. */
  get activeModel(): ActiveModel | null {
    return this.model;
  }

  /** Hear every result the worker produces, rendered or not (recording takes); returns the unsubscribe. */
  addResultListener(listener: (r: FrameResult) => void): () => void {
    this.resultListeners.add(listener);
    return () => this.resultListeners.delete(listener);
  }

  /**
   * Drive the characters from a take instead of the live face (null: back to live). Tracking and
   * the overlay keep running live, so the performer can watch a take and rehearse over it.
   */
  setPlayback(driver: PlaybackDriver | null) {
    this.playback = driver;
    this.swapTracker = { label: null };
    this.rendered = null;
  }

  get playbackActive(): boolean {
    return this.playback !== null;
  }

  /** Hear every rendered frame (the probability plot); returns the unsubscribe. */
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

  get expressionBindings(): ExpressionBindings {
    return this.bindings;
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
    if (this.playback) this.renderPlayback(nowMs);
    const r = this.latest;
    if (r && r !== this.rendered) {
      this.rendered = r;
      const live = this.playback === null;
      // The worker decided the expression (a custom set's label, the canonical network's seven
      // poses, or neutral: the automatic rig has the artwork). A playing take owns the characters.
      if (live) this.applyExpression(r.expression.label, showsCanonicalArtwork(r.expression));
      if (live && r.rig && this.mode === 'full') {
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

  private renderPlayback(nowMs: number) {
    const f = this.playback!.frame(nowMs);
    if (!f) return;
    this.applyExpression(f.label, f.canonical);
    for (const c of this.characters) c.render(f.rig);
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
      canonical: this.canonicalError ? { ok: false, message: this.canonicalError } : this.tracker.canonicalStatus,
      canonicalPaused: this.tracker.canonicalPaused,
      canonicalNote: this.canonicalNote,
      canonicalModel: this.tracker.canonicalModelId,
      frameError: this.lastFrameError && now - this.lastFrameError.atMs < 2000 ? this.lastFrameError.message : null,
    });
  }

  dispose() {
    cancelAnimationFrame(this.raf);
    this.source?.stop();
    this.tracker.dispose();
  }
}
