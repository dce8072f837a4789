/**
 * The open set's trained model in the live session: fetched when the set's current model changes,
 * run with the performer's tuning (thresholds, stickiness), blended with the canonical network for
 * a set of canonical expressions only ("Teach Mimic your face"); the probability plot follows the
 * frames' decided expression; training jobs are started and followed here.
 */
import { useCallback, useEffect, useMemo, useState, type RefObject } from 'react';
import { api, followJob, type ExpressionSet, type ModelDocument, type TrainingJob } from '../../api/client';
import type { ExpressionBindings } from '../../characters/expressionBindings';
import { blendsWithCanonical } from '../../classify/decision';
import { featureModeFor } from '../../expressions/recording';
import type { ExpressionPrefs } from '../../expressions/storage';
import { applyTuning, DEFAULT_TUNING, type ModelTuning } from '../../expressions/tuning';
import type { SessionPort } from '../../session/port';
import type { ProbabilityPlotHandle } from '../ProbabilityPlot';

export interface LoadedModel {
  readonly id: number;
  readonly doc: ModelDocument;
}

export interface SetModelDeps {
  readonly session: SessionPort;
  readonly set: ExpressionSet | null;
  /** A take is being prepared or recorded: the worker computes the set's full feature blocks. */
  readonly capturing: boolean;
  readonly prefs: ExpressionPrefs;
  readonly updatePrefs: (f: (p: ExpressionPrefs) => ExpressionPrefs) => void;
  readonly bindings: ExpressionBindings;
  readonly plot: RefObject<ProbabilityPlotHandle | null>;
  readonly fail: (err: unknown) => void;
}

export function useSetModel({ session, set, capturing, prefs, updatePrefs, bindings, plot, fail }: SetModelDeps) {
  const [model, setModel] = useState<LoadedModel | null>(null);
  const [modelMessage, setModelMessage] = useState<string | null>(null);

  // The live worker computes the set's full feature blocks only while a take is being prepared or
  // recorded (from the countdown on); otherwise only what the active model reads (the pipeline adds that).
  useEffect(() => {
    session.setFeatureMode(set && capturing ? featureModeFor(set.featureBlocks) : 'off');
  }, [session, set, capturing]);

  // The set's current model, fetched when it changes.
  const currentModelId = set?.currentModelId ?? null;
  useEffect(() => {
    if (currentModelId === null) {
      setModel(null);
      return;
    }
    if (model?.id === currentModelId) return;
    let cancelled = false;
    api
      .getModelDocument(currentModelId)
      .then((doc) => !cancelled && setModel({ id: currentModelId, doc }))
      .catch((err) => !cancelled && fail(err));
    return () => {
      cancelled = true;
    };
  }, [currentModelId, model?.id, fail]);

  const tuning: ModelTuning = (model && prefs.tuning[String(model.id)]) || DEFAULT_TUNING;
  const setTuning = (t: ModelTuning) => {
    if (!model) return;
    updatePrefs((p) => ({ ...p, tuning: { ...p.tuning, [String(model.id)]: t } }));
  };

  // Run the model, with the performer's tuning, in the live worker.
  const tunedDoc = useMemo(() => (model ? applyTuning(model.doc, tuning) : null), [model, tuning]);
  const blendCanonical = !!model && blendsWithCanonical(model.doc.labels);
  useEffect(() => {
    plot.current?.clear();
    session.setModel(tunedDoc, { blendCanonical, setId: set?.id, modelId: model?.id, setName: set?.name }).then(
      (r) => setModelMessage(r.ok ? (tunedDoc ? r.message : null) : r.message),
      (err) => setModelMessage(String(err)),
    );
  }, [session, tunedDoc, blendCanonical]);

  useEffect(() => session.setExpressionBindings(bindings), [session, bindings]);

  // The probability plot hears every drawn frame: its one expression, the set's (or the blend's)
  // posterior and label, as the cutout shows it.
  useEffect(
    () =>
      session.addFrameListener((r) => {
        const e = r.expression;
        if ((e.source === 'custom' || e.source === 'blend') && e.posterior) plot.current?.push(r.timestampMs, e.labels, e.posterior, e.label);
      }),
    [session, plot],
  );

  return { model, modelMessage, tuning, setTuning };
}

/** A training job on the server for the open set, followed (Server-Sent Events) until it ends. */
export function useTrainingJob({ refreshSet, info, fail, clearMessage }: {
  readonly refreshSet: (setId: number) => Promise<unknown>;
  readonly info: (text: string) => void;
  readonly fail: (err: unknown) => void;
  readonly clearMessage: () => void;
}) {
  const [job, setJob] = useState<TrainingJob | null>(null);
  const train = useCallback(
    async (set: ExpressionSet | null) => {
      if (!set) return;
      clearMessage();
      try {
        const started = await api.startTraining(set.id);
        setJob(started);
        const done = await followJob(started, setJob);
        setJob(done);
        if (done.status === 'failed') throw new Error(`Training failed: ${done.error ?? 'no reason given'}`);
        await refreshSet(set.id);
        info('Trained. Perform your expressions: the plot shows what Mimic sees.');
      } catch (err) {
        fail(err);
      }
    },
    [refreshSet, info, fail, clearMessage],
  );
  const training = job !== null && (job.status === 'queued' || job.status === 'running');
  return { job, train, training };
}
