/**
 * The live session as the features built on it see it (recording takes, custom-expression takes,
 * replaying a take, the panels): a narrow port that app/liveSession.ts implements. Everything but
 * app/ depends on this, never on app/.
 */
import type { FrameSource } from '../capture/frameSource';
import type { ExpressionBindings } from '../characters/expressionBindings';
import type { RigFrame } from '../rig/rigFrame';
import type { FeatureMode, FrameResult } from '../inference/frameResult';
import type { StageSummary } from '../inference/stageStats';
import type { TrackerStatus } from '../inference/trackerClient';
import type { RetargetStatus } from '../inference/protocol';

/** Where the characters' pose comes from while a take plays (web/src/takes/player.ts). */
export interface PlaybackDriver {
  /** The frame to show at this animation time, or null to hold the last one. */
  frame(nowMs: number): { readonly rig: RigFrame; readonly label: string; readonly canonical: boolean } | null;
}

/** The custom-expression model the session runs, as takes record it. */
export interface ActiveModel {
  readonly doc: unknown;
  readonly setId: number | null;
  readonly modelId: number | null;
  readonly setName: string | null;
}

export interface SessionPort {
  /** The source frames come from now (camera, file, image), or null. */
  readonly currentSource: FrameSource | null;
  /** The custom-expression model running now, or null. */
  readonly activeModel: ActiveModel | null;
  /** Hear every result the worker produces, rendered or not (recording takes); returns the unsubscribe. */
  addResultListener(listener: (r: FrameResult) => void): () => void;
  /** Hear every rendered frame; returns the unsubscribe. */
  addFrameListener(listener: (r: FrameResult) => void): () => void;
  /** Drive the characters from a take instead of the live face (null: back to live). */
  setPlayback(driver: PlaybackDriver | null): void;
  /** Recogniser features the worker computes on every frame (an open expression set needs them to record). */
  setFeatureMode(mode: FeatureMode): void;
  /**
   * Run a trained expression model (its JSON document) on every frame, or none; `blendCanonical`:
   * a calibration set, whose decisions blend with the canonical network's.
   */
  setModel(
    doc: unknown | null,
    options?: { blendCanonical?: boolean; setId?: number; modelId?: number; setName?: string },
  ): Promise<{ ok: boolean; message: string; labels: readonly string[] }>;
  /** Which artwork each recognised expression shows on the cutout. */
  readonly expressionBindings: ExpressionBindings;
  setExpressionBindings(bindings: ExpressionBindings): void;
}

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
  /** Why a network other than the chosen one runs (the active set reads CNN features), or null. */
  readonly canonicalNote: string | null;
  /** The id of the canonical network wired now ('face-expression', 'fer', a user model's), or null. */
  readonly canonicalModel: string | null;
  /** Perceptual retargeting (seed 001) as the worker last reported it, or null before the first answer. */
  readonly retarget: RetargetStatus | null;
  /** Whether the shared expression network loaded (null: not yet told, or no face-api network). */
  readonly sharedExpression: { readonly ok: boolean; readonly message: string } | null;
}

