/**
 * The take: a recorded performance as per-frame results (not a screen recording), so it can be
 * replayed on any character, re-recognised with a newer model and exported. The format (schema
 * version 1) has one description, the pydantic models in server/take_format/schema.py; the types
 * below come from it (./schema.d.ts, written by `npm run gen:api`, which `npm test` checks), and
 * docs/formats/take.v1.schema.json is its JSON Schema. validate.ts checks a file against it, and
 * tests/vectors/take_v1.json pins the two readers to each other.
 *
 * Conventions
 * - Times are milliseconds from the take's first frame (`tMs`, first frame 0, strictly increasing).
 * - Per-frame arrays are plain JSON number arrays, rounded (see TAKE_DECIMALS) to keep files small.
 * - `rig` is the RigFrame characters render from, minus its two bulky fields: characters get
 *   `landmarksScreen` back from `landmarks` (mirrored as the rig says) and `blendshapes` from the
 *   calibrated 52 in `rigBlendshapes`.
 * - The expression track is a list of non-overlapping segments that covers [0, durationMs]; the
 *   per-frame `label` is what the recogniser decided live, the track is what the user kept/edited.
 */

import type { RigFrame } from '../rig/rigFrame';
import type { components } from './schema';

export const TAKE_FORMAT = 'mimic-take';
export const TAKE_SCHEMA_VERSION = 1;
/** Decimal places kept for per-frame numbers in the JSON (landmarks are normalised image coordinates). */
export const TAKE_DECIMALS = 5;

type Schemas = components['schemas'];

export type Take = Schemas['Take'];
export type TakeSource = Schemas['TakeSource'];
export type TakeSourceKind = TakeSource['kind'];
/** The character the take was recorded with (replay may use any other). */
export type TakeCharacterRef = Schemas['TakeCharacterRef'];
/** The custom-expression set and model that produced the live labels, when one was active. */
export type TakeRecognizerRef = Schemas['TakeRecognizerRef'];
export type TakeHeadPose = Schemas['TakeHeadPose'];
/** RigFrame's scalar channels, without its time, landmarksScreen and blendshapes (checked below). */
export type TakeRig = Schemas['TakeRig'];
export type TakeFrame = Schemas['TakeFrame'];
/** Geometric feature blocks by name; HoG / LBP are not kept (re-decoding them needs the video). */
export type TakeFeatures = Schemas['TakeFeatures'];
export type TrackSegment = Schemas['TrackSegment'];
/** The expression track: segments covering [0, durationMs] without gaps or overlaps, in time order. */
export type ExpressionTrack = Schemas['ExpressionTrack'];
export type TakeVideoRef = Schemas['TakeVideoRef'];

// The schema's rig is the renderer's RigFrame minus three fields: a change to either side fails to compile.
type RigChannels = Omit<RigFrame, 'timestampMs' | 'landmarksScreen' | 'blendshapes'>;
type Same<A, B> = [A] extends [B] ? ([B] extends [A] ? true : false) : false;
export const RIG_MATCHES_SCHEMA: Same<{ -readonly [K in keyof TakeRig]: TakeRig[K] }, { -readonly [K in keyof RigChannels]: RigChannels[K] }> = true;
