/**
 * The live session: wires a frame source to the tracking worker (frameFeed.ts) and the worker's
 * results to the characters, overlay and panels. It owns the animation loop; React only hears a
 * low-rate snapshot (4 Hz) through `onSnapshot`, so per-frame work never goes through React.
 * Which recognisers run is recognizerWiring.ts; the cutout's artwork, cutoutArtwork.ts.
 */
import type { Character } from '../characters/types';
import type { ExpressionBindings } from '../characters/expressionBindings';
import { showsCanonicalArtwork } from '../classify/decision';
import type { FrameSource } from '../capture/frameSource';
import type { FeatureMode, FrameResult, PipelineMode } from '../inference/frameResult';
import type { Settings } from '../state/settings';
import { rigSettingsFrom, trackerConfigFrom } from '../state/trackerConfig';
import type { ActiveModel, PlaybackDriver, SessionPort, SessionSnapshot } from '../session/port';
import { CutoutArtwork } from './cutoutArtwork';
import { FrameFeed } from './frameFeed';
import { OverlayPainter } from './overlayPainter';
import { RecognizerWiring, type ModelAnswer, type ModelOptions } from './recognizerWiring';
import { sessionSnapshot } from './sessionSnapshot';
import { CHARACTER_PACKS_BASE } from '../models/manifest';
import type { RetargetMode } from '../rig/retarget';
import { stylisedRig } from '../characters/mesh/stylised/rigs';

/** The stats name of each character kind's render time (made once, not a string per frame). */
const RENDER_STAT = { cutout: 'render:cutout', mesh: 'render:mesh' } as const;

/** How often React hears a snapshot without a change forcing one (4 Hz). */
const SNAPSHOT_MS = 250;

export class LiveSession implements SessionPort {
  private readonly feed = new FrameFeed(() => this.mode, () => this.snapshot(true));
  readonly tracker = this.feed.tracker;
  readonly stats = this.feed.stats;
  private readonly recognizers = new RecognizerWiring(this.tracker, () => this.lastSettings, () => this.snapshot(true));
  private readonly artwork = new CutoutArtwork();
  private readonly overlay = new OverlayPainter();
  private characters: Character[] = [];
  private rendered: FrameResult | null = null;
  private raf = 0;
  private lastSnapshotMs = 0;
  private mode: PipelineMode = 'full';
  private featureMode: FeatureMode = 'off';
  private lastSettings: Settings | null = null;
  private frameListeners = new Set<(r: FrameResult) => void>();
  private playback: PlaybackDriver | null = null;
  /** Called with each processed result after rendering (blendshape panel, tests). */
  onFrame: (r: FrameResult) => void = () => {};
  onSnapshot: (s: SessionSnapshot) => void = () => {};

  constructor() {
    this.loop = this.loop.bind(this);
    this.raf = requestAnimationFrame(this.loop);
  }

  async init(settings: Settings): Promise<number> {
    this.tracker.canonicalStatus = null;
    this.lastSettings = settings;
    this.mode = settings.trackingOnly ? 'landmarksOnly' : 'full';
    // The canonical network is wired by applyCanonical (a user model is listed by the server first).
    const ready = this.tracker.init({ ...trackerConfigFrom(settings, this.featureMode), canonical: null });
    void this.recognizers.applyCanonical(settings);
    return ready;
  }

  applySettings(settings: Settings) {
    this.lastSettings = settings;
    this.mode = settings.trackingOnly ? 'landmarksOnly' : 'full';
    this.overlay.setOptions(settings);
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

  /**
   * Retarget the mesh character perceptually (seed 001), or stop with null: the worker loads the
   * character's retarget pack and puts the chosen pose on every RigFrame (takes record it).
   */
  setRetarget(characterId: string | null, mode: RetargetMode) {
    this.tracker.setRetarget(characterId, mode, CHARACTER_PACKS_BASE, characterId ? (stylisedRig(characterId)?.controlNames ?? null) : null);
  }

  /** Switch the canonical network (its own worker; the landmarker keeps running). */
  setCanonical(settings: Settings) {
    void this.recognizers.applyCanonical(settings);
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
  async setModel(doc: unknown | null, options: ModelOptions = {}): Promise<ModelAnswer> {
    this.artwork.reset();
    return this.recognizers.setModel(doc, options);
  }

  /** The custom-expression model running now (takes record it; re-decoding uses it), or null. */
  get activeModel(): ActiveModel | null {
    return this.recognizers.activeModel;
  }

  /** Hear every result the worker produces, rendered or not (recording takes); returns the unsubscribe. */
  addResultListener(listener: (r: FrameResult) => void): () => void {
    return this.feed.addResultListener(listener);
  }

  /**
   * Drive the characters from a take instead of the live face (null: back to live). Tracking and
   * the overlay keep running live, so the performer can watch a take and rehearse over it.
   */
  setPlayback(driver: PlaybackDriver | null) {
    this.playback = driver;
    this.artwork.reset();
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
    this.overlay.setCanvas(canvas);
  }

  setCharacters(characters: Character[]) {
    this.characters = characters;
    this.rendered = null;
    this.artwork.reset();
  }

  get expressionBindings(): ExpressionBindings {
    return this.artwork.bindings;
  }

  /** Which artwork each recognised expression shows on the cutout (applied when the label changes). */
  setExpressionBindings(bindings: ExpressionBindings) {
    this.artwork.setBindings(bindings);
  }

  /** Switch input. The previous source is stopped; timestamps keep increasing across sources. */
  setSource(source: FrameSource | null) {
    this.feed.setSource(source);
    this.snapshot(true);
  }

  get currentSource() {
    return this.feed.source;
  }

  get latestResult() {
    return this.feed.latest;
  }

  private loop(nowMs: number) {
    this.raf = requestAnimationFrame(this.loop);
    if (this.playback) this.renderPlayback(nowMs);
    const r = this.feed.latest;
    if (r && r !== this.rendered) {
      this.rendered = r;
      const live = this.playback === null;
      // The worker decided the expression (a custom set's label, the canonical network's seven
      // poses, or neutral: the automatic rig has the artwork). A playing take owns the characters.
      if (live) this.artwork.show(this.characters, r.expression.label, showsCanonicalArtwork(r.expression));
      if (live && r.rig && this.mode === 'full') {
        for (const c of this.characters) {
          const t0 = performance.now();
          c.render(r.rig);
          this.stats.record(RENDER_STAT[c.kind], performance.now() - t0);
        }
      }
      // Landmarks-only is the benchmark's baseline: nothing drawn beyond the video itself.
      if (this.mode === 'full') this.overlay.draw(r, this.stats);
      this.onFrame(r);
      for (const l of this.frameListeners) l(r);
    }
    if (nowMs - this.lastSnapshotMs > SNAPSHOT_MS) this.snapshot(false);
  }

  private renderPlayback(nowMs: number) {
    const f = this.playback!.frame(nowMs);
    if (!f) return;
    this.artwork.show(this.characters, f.label, f.canonical);
    for (const c of this.characters) c.render(f.rig);
  }

  private snapshot(force: boolean) {
    const now = performance.now();
    if (!force && now - this.lastSnapshotMs < SNAPSHOT_MS) return;
    this.lastSnapshotMs = now;
    this.onSnapshot(sessionSnapshot(this.feed, this.recognizers, now));
  }

  dispose() {
    cancelAnimationFrame(this.raf);
    this.feed.dispose();
  }
}
