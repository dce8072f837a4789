/**
 * The mesh character's retarget mode (seed 001): geometric (blendshapes drive the rig), perceptual
 * (the database pose whose expression and geometry match the performer's), blend (that pose with
 * the live jaw, lids and gaze on top) or regressed (seed 002's rig regressor), with what the worker
 * says about it. Shortcut: G cycles.
 */
import { RETARGET_MODES, type RetargetMode } from '../rig/retarget';
import type { RetargetStatus } from '../inference/protocol';

export const RETARGET_MODE_LABELS: Readonly<Record<RetargetMode, string>> = {
  geometric: 'Geometric',
  perceptual: 'Perceptual',
  blend: 'Blend',
  regressed: 'Regressed',
};

const HINTS: Readonly<Record<RetargetMode, string>> = {
  geometric: 'Blendshapes drive the character’s controls directly.',
  perceptual: 'The character takes the pose from its expression database that best matches your expression and geometry.',
  blend: 'The matched pose, with your live jaw, eyelids and gaze on top.',
  regressed: 'A network trained on the matched poses sets every control, continuously; your jaw, lids, brows and mouth corners where they move more.',
};

/** The mode after `mode` (the G shortcut). */
export function nextRetargetMode(mode: RetargetMode): RetargetMode {
  return RETARGET_MODES[(RETARGET_MODES.indexOf(mode) + 1) % RETARGET_MODES.length];
}

interface Props {
  readonly mode: RetargetMode;
  readonly onMode: (m: RetargetMode) => void;
  /** The worker's answer for this character (null: not yet). */
  readonly status: RetargetStatus | null;
}

export function RetargetPicker({ mode, onMode, status }: Props) {
  // An answer for the mode before this one is stale: until the worker answers, it is loading.
  const current = status !== null && status.mode === mode ? status : null;
  const state = current?.state ?? 'loading';
  return (
    <div className="retarget-picker" data-testid="retarget" data-mode={mode} data-state={state}>
      <label>
        Retarget{' '}
        <select value={mode} onChange={(e) => onMode(e.target.value as RetargetMode)} aria-label="Retarget mode" title={`${HINTS[mode]} (G cycles)`}>
          {RETARGET_MODES.map((m) => (
            <option key={m} value={m}>{RETARGET_MODE_LABELS[m]}</option>
          ))}
        </select>{' '}
        <kbd>G</kbd>
      </label>
      {current && current.state !== 'off' && (
        <small className={`retarget-status retarget-${state}`} data-testid="retarget-status">{current.message}</small>
      )}
    </div>
  );
}
