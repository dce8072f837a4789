/** The retarget stage's per-frame answer, as RigFrame carries it (rig/retarget.ts makes it). */
import type { CanonicalLabel } from '../classify/canonicalLabels';
import type { LabelSource } from './retargetPack';

export type RetargetMode = 'geometric' | 'perceptual' | 'blend' | 'regressed';

/** What a character shows in a retrieval mode; recorded in takes with the rig (TakeRetarget). */
export interface RetargetPose {
  /** The character the entry belongs to: another character ignores it (replay on someone else). */
  readonly characterId: string;
  readonly mode: Exclude<RetargetMode, 'geometric'>;
  /** Database entry (line of entries.jsonl): the retrieved one (in regressed mode, the nearest entry; the controls are the network's). */
  readonly entry: number;
  /** The entry's expression and where that label came from (regressed: the decided expression). */
  readonly label: CanonicalLabel;
  readonly labelSource: LabelSource;
  /** The controls the character takes, rig order, [0, 1], smoothed over time. */
  readonly controls: readonly number[];
  /** False when the expression term was left out (no expression feature: the face-api network is off). */
  readonly expressionUsed: boolean;
}

