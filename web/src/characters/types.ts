/**
 * The contract between tracking and characters. Tracking produces one RigFrame per tracked frame
 * (see characters/rig.ts: calibrated against the rest pose and smoothed); every character renders
 * from it and from nothing else, so any character can be driven live, from a take or from a test.
 *
 * Screen conventions: characters act as a mirror of the performer. "Screen-left/right" are as seen
 * on the page; the performer's own right eye appears on screen-right, as in a mirror.
 */
import type { BlendshapeName } from '../geometry/blendshapes';

export interface RigFrame {
  /** Source frame time, milliseconds, strictly increasing within a session. */
  readonly timestampMs: number;
  /** False when no face was tracked in this frame: characters hold their last pose and idle. */
  readonly faceFound: boolean;
  /** Head offset from the rest pose in rest-face widths; +x = screen-right, +y = screen-up. */
  readonly headOffsetX: number;
  readonly headOffsetY: number;
  /** Apparent head size relative to the rest pose (1 = as at rest, 1.2 = 20 % closer). */
  readonly headScale: number;
  /** Head rotation relative to rest, radians. roll: + = counter-clockwise on screen; yaw: + = face turns to screen-right; pitch: + = chin up. */
  readonly headRollRad: number;
  readonly headYawRad: number;
  readonly headPitchRad: number;
  /** Eye openness per screen side: 0 = closed, 1 = open as at rest, up to 1.5 = wide. */
  readonly eyeOpenScreenLeft: number;
  readonly eyeOpenScreenRight: number;
  /** True while eye openness comes from the auto-blink generator (eyes not trackable). */
  readonly autoBlink: boolean;
  /** Gaze direction in [-1, 1]; +x = looking towards screen-right, +y = looking up. */
  readonly gazeX: number;
  readonly gazeY: number;
  /** Jaw opening in [0, 1] (0 = closed as at rest). */
  readonly jawOpen: number;
  /** Mouth shape channels in [0, 1]. */
  readonly mouthSmile: number;
  readonly mouthFrown: number;
  readonly mouthPucker: number;
  readonly mouthFunnel: number;
  readonly mouthStretch: number;
  /** Mouth shifted sideways in [-1, 1]; + = towards screen-right. */
  readonly mouthShiftX: number;
  /** Brow height per screen side in [-1, 1]: -1 = fully lowered (frown), 0 = rest, +1 = fully raised. */
  readonly browRaiseScreenLeft: number;
  readonly browRaiseScreenRight: number;
  /** All 52 blendshape scores after rest-pose calibration, clamped to [0, 1], by name. */
  readonly blendshapes: Readonly<Record<BlendshapeName, number>>;
  /**
   * The 478 tracked landmarks (x, y, z interleaved) in normalised image coordinates
   * (x, y in [0, 1] of the source frame, z in the same scale as x), already mirrored to screen
   * orientation; null when no face was tracked.
   */
  readonly landmarksScreen: Float32Array | null;
  /** Aspect ratio (width / height) of the source frame, to un-normalise landmarks. */
  readonly sourceAspect: number;
  /**
   * True when characters mirror the performer (the default). Screen-side channels already account
   * for it; characters that read the performer-sided `blendshapes` directly must swap sides with it.
   */
  readonly mirrored: boolean;
}

/** The slots of a cutout whose artwork can be swapped. */
export type SwapSlot = 'pose' | 'mouth' | 'eyes' | 'brows';

export const SWAP_SLOTS: readonly SwapSlot[] = ['pose', 'mouth', 'eyes', 'brows'];

/** The seven canonical expressions (seed 000, DeepExpr): every cutout has a whole-face pose for each. */
export const CANONICAL_EXPRESSIONS = ['anger', 'disgust', 'fear', 'joy', 'neutral', 'sadness', 'surprise'] as const;
export type CanonicalExpression = (typeof CANONICAL_EXPRESSIONS)[number];

/** One piece of swappable artwork in a slot. */
export interface ArtworkInfo {
  readonly id: string;
  readonly label: string;
}

export interface SwapSlotInfo {
  readonly slot: SwapSlot;
  readonly artwork: readonly ArtworkInfo[];
}

/**
 * Which artwork each slot shows. `null` means "automatic": the character picks from the continuous
 * channels (e.g. mouth shape from jaw and smile). A later stage (recognised expressions) pins slots.
 */
export type SwapState = Readonly<Record<SwapSlot, string | null>>;

/** Semantic state a character reports for UI and tests (also written as data-* attributes on its root). */
export type CharacterDebugState = Readonly<Record<string, string | number>>;

/** How a character is mounted; the live app passes none. */
export interface MountOptions {
  /**
   * The caller awaits prepare() before the first render (the offscreen exporter): mount only sets
   * up the DOM and leaves the heavy work (building geometry, compiling shaders, the first draw) to
   * prepare(), so no single task blocks the page. Characters without prepare() ignore it.
   */
  readonly deferSetup?: boolean;
}

export interface Character {
  readonly id: string;
  readonly displayName: string;
  readonly kind: 'cutout' | 'mesh';
  /** Create the character's own DOM (an <svg> or a <canvas>) inside the container. */
  mount(container: HTMLElement, options?: MountOptions): void;
  /**
   * After a mount with `deferSetup`: do the set-up mount left out, spread over several tasks, and
   * resolve once render() draws the character. Characters without it are ready after mount.
   */
  prepare?(): Promise<void>;
  /** Draw one frame; called from the renderer's animation loop. Must not allocate per call on the hot path. */
  render(rig: RigFrame): void;
  /** The container changed size (CSS pixels). */
  resize(widthPx: number, heightPx: number): void;
  /** Semantic state after the last render. */
  debugState(): CharacterDebugState;
  /** Remove the DOM and free GPU resources. */
  dispose(): void;
}

export interface CutoutCharacter extends Character {
  readonly kind: 'cutout';
  /** Every slot with the artwork it offers (the seven canonical poses at least, and room for custom ones). */
  readonly slots: readonly SwapSlotInfo[];
  /** Show `artworkId` in `slot`, or hand the slot back to automatic choice with null. Unknown ids throw. */
  setSwap(slot: SwapSlot, artworkId: string | null): void;
  getSwaps(): SwapState;
}
