/**
 * Data model of a cutout character's artwork. Artwork is SVG markup (strings) so it can be authored
 * in code, loaded from a user's file later, and parsed once at mount; the renderer never rebuilds it.
 *
 * Coordinate conventions (all in the character's viewBox units, "px" below):
 * - Eye, brow and mouth artwork is drawn in part-local coordinates centred on the part's anchor.
 *   Eye and brow artwork is drawn for the SCREEN-LEFT part; the screen-right copy is mirrored.
 * - Pose overlays and the fixed layers (body, back, skull, nose, front) use absolute viewBox coords.
 *
 * Live sub-elements are marked with data-role so custom artwork can join the continuous motion:
 * - eyes:  data-role="pupil" (data-travel-x / data-travel-y px: moved by gaze),
 *          data-role="lid"   (data-top, data-height px: scaled down from its top edge as the eye closes),
 *          data-role="lash"  (data-height px: slides down with the lid edge).
 * - mouth: data-role="mouth-open" (data-min-scale: scaled vertically about y = 0 from min-scale at
 *          jawOpen 0 to 1 at jawOpen 1, widened by mouthStretch),
 *          data-role="jaw" (data-travel px: slides down by jawOpen × travel).
 * The token `__ID__` in markup is replaced by a document-unique prefix per instance, for clipPath ids.
 *
 * Characters with a continuous rig (../continuous/) also mark groups in their fixed layers with
 * data-rig-part="<slot>" (a RigPart name: EarScreenLeft, Nose, …). Only the renderer's control mode
 * writes their transforms; the swap-driven mode leaves them untouched.
 */
import type { CanonicalExpression, SwapSlot } from '../../types';

/** One piece of swappable artwork. `id` must match /^[A-Za-z0-9_-]+$/. */
export interface ArtworkDef {
  readonly id: string;
  readonly label: string;
  /** SVG markup (children of a <g>), in the slot's coordinate frame (see module doc). */
  readonly svg: string;
}

/** Eye artwork; `blinks` says whether it has lids that follow eye openness (so poses using it keep blinking). */
export interface EyeArtworkDef extends ArtworkDef {
  readonly blinks?: boolean;
}

/**
 * A whole-face pose: an overlay drawn over the face plus the part artwork it pins.
 * Omitted parts stay automatic. `replacesFace` hides the eyes, brows, mouth and nose layers, for a
 * custom pose whose overlay is a complete face drawing.
 */
export interface PoseArtworkDef extends ArtworkDef {
  readonly mouth?: string;
  readonly eyes?: string;
  readonly brows?: string;
  readonly replacesFace?: boolean;
}

/** Anchors and motion ranges, in viewBox px. */
export interface CutoutLayout {
  readonly viewBoxWidth: number;
  readonly viewBoxHeight: number;
  /** Point the head rotates and scales about (the neck). */
  readonly headPivotX: number;
  readonly headPivotY: number;
  /** How far the head travels per rest-face-width of performer head offset. */
  readonly headTravelPxPerFaceWidth: number;
  /** Fraction of the head's travel the body follows (x, y). */
  readonly bodyFollowX: number;
  readonly bodyFollowY: number;
  /** Features slide by this much at 90° yaw/pitch (sine-scaled), the back layer slides against them. */
  readonly parallaxPx: number;
  readonly eyeLeftX: number;
  readonly eyeRightX: number;
  readonly eyeY: number;
  readonly browLeftX: number;
  readonly browRightX: number;
  readonly browY: number;
  /** Brow travel at browRaise ±1. */
  readonly browTravelPx: number;
  readonly mouthX: number;
  readonly mouthY: number;
  /** Mouth travel at mouthShiftX ±1. */
  readonly mouthShiftPx: number;
}

/** Everything that defines one cutout character. */
export interface CutoutArt {
  readonly id: string;
  readonly displayName: string;
  readonly layout: CutoutLayout;
  /** Fixed layers, absolute coordinates. `back` is behind the skull (ears, hair), `front` above the features. */
  readonly body: string;
  readonly back: string;
  readonly skull: string;
  readonly nose: string;
  readonly front?: string;
  readonly mouth: readonly ArtworkDef[];
  readonly eyes: readonly EyeArtworkDef[];
  readonly brows: readonly ArtworkDef[];
  /** Must include one pose per canonical expression, with the expression's name as id. */
  readonly poses: readonly PoseArtworkDef[];
}

/** Artwork ids the automatic choice relies on: every character must provide them. */
export const REQUIRED_ARTWORK: Readonly<Record<Exclude<SwapSlot, 'pose'>, readonly string[]>> = {
  mouth: ['closed', 'smile', 'grin', 'open', 'wide', 'o', 'pucker', 'frown'],
  eyes: ['open', 'closed', 'wide'],
  brows: ['neutral', 'raised', 'lowered', 'worried'],
};

/** Ids of the canonical poses (one per expression). */
export type CanonicalPoseId = CanonicalExpression;
