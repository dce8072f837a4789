/**
 * "Teach Mimic your face" (issue: canonical expressions, guided calibration): on-screen prompts for
 * the seven canonical expressions, 1.5 s each, then neutral; a personalised canonical set is
 * recorded and trained with the custom-expression machinery, and then runs blended with the
 * canonical network. About 20 s from start to a working recogniser, with progress throughout.
 */
import { useState } from 'react';
import { api, followJob } from '../api/client';
import type { SessionPort } from '../session/port';
import type { BlockName } from '../features';
import { CALIBRATION_PROMPT_MS, CALIBRATION_STEPS, CALIBRATION_TAKE_MS } from '../expressions/calibration';
import { describeTake } from '../expressions/recording';
import { MIN_TAKE_FRAMES, recordTake } from '../expressions/takeRecorder';

const BLOCKS: BlockName[] = ['eq5', 'mesh', 'blendshapes'];
const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));

type Phase =
  | { readonly kind: 'prompt' | 'recording'; readonly step: number; readonly frames: number }
  | { readonly kind: 'training'; readonly progress: number; readonly stage: string };

export function CalibrationWizard(props: { session: SessionPort; onDone: (setId: number, seconds: number) => void; onError: (err: unknown) => void }) {
  const { session, onDone, onError } = props;
  const [phase, setPhase] = useState<Phase | null>(null);
  const [startedAt, setStartedAt] = useState(0);

  const run = async () => {
    if (!session.currentSource) return onError(new Error('Start the camera first: the calibration records your face.'));
    const t0 = performance.now();
    setStartedAt(t0);
    try {
      const set = await api.createSet({ name: `My face ${new Date().toISOString().slice(0, 16).replace('T', ' ')}`, featureBlocks: BLOCKS });
      const ids: Record<string, number> = { neutral: set.expressions.find((e) => e.isNeutral)!.id };
      const added = await Promise.all(CALIBRATION_STEPS.filter((s) => s.label !== 'neutral').map((s) => api.addExpression(set.id, s.label)));
      for (const e of added) ids[e.name] = e.id;
      session.setFeatureMode('geometry');
      const uploads: Promise<unknown>[] = [];
      for (let i = 0; i < CALIBRATION_STEPS.length; i++) {
        setPhase({ kind: 'prompt', step: i, frames: 0 });
        await sleep(CALIBRATION_PROMPT_MS);
        setPhase({ kind: 'recording', step: i, frames: 0 });
        // On a slow machine the take runs on until it has the frames training needs.
        const take = await recordTake(session, BLOCKS, CALIBRATION_TAKE_MS, { onFrames: (n) => setPhase({ kind: 'recording', step: i, frames: n }) });
        if (take.counts.kept < MIN_TAKE_FRAMES) throw new Error(`${CALIBRATION_STEPS[i].label}: ${describeTake(take.counts, MIN_TAKE_FRAMES)}`);
        // Upload while the next prompt shows.
        uploads.push(api.addRecording(ids[CALIBRATION_STEPS[i].label], take.toRecordingData()));
      }
      session.setFeatureMode('off');
      await Promise.all(uploads);
      setPhase({ kind: 'training', progress: 0, stage: 'starting' });
      const done = await followJob(await api.startTraining(set.id), (j) => setPhase({ kind: 'training', progress: j.progress, stage: j.stage }));
      if (done.status === 'failed') throw new Error(`Training failed: ${done.error ?? 'no reason given'}`);
      setPhase(null);
      onDone(set.id, (performance.now() - t0) / 1000);
    } catch (err) {
      session.setFeatureMode('off');
      setPhase(null);
      onError(err);
    }
  };

  const total = CALIBRATION_STEPS.length + 1;
  const fraction =
    phase === null ? 0 : phase.kind === 'training' ? (CALIBRATION_STEPS.length + phase.progress) / total : (phase.step + (phase.kind === 'recording' ? 0.5 : 0)) / total;
  const step = phase && phase.kind !== 'training' ? CALIBRATION_STEPS[phase.step] : null;
  return (
    <div className="calibration">
      <button onClick={() => void run()} disabled={phase !== null} data-testid="calibrate" title="Seven expressions, 1.5 s each, then a personal canonical recogniser">
        Teach Mimic your face (20 s)
      </button>
      {phase && (
        <div className="calibration-overlay" data-testid="calibration" data-phase={phase.kind} data-step={step?.label ?? ''}>
          <div className="calibration-prompt">
            {step ? (phase.kind === 'prompt' ? `Next: ${step.prompt}` : `● ${step.prompt}`) : `Training your recogniser… ${phase.kind === 'training' ? phase.stage : ''}`}
          </div>
          <progress value={fraction} max={1} />
          <small>
            {step ? `${phase.kind === 'recording' ? `${(phase as { frames: number }).frames} frames · ` : ''}step ${(phase as { step: number }).step + 1} of ${CALIBRATION_STEPS.length}` : ''} · {((performance.now() - startedAt) / 1000).toFixed(0)} s
          </small>
        </div>
      )}
    </div>
  );
}
