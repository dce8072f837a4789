/**
 * The Expressions panel (seed 000's custom expressions): pick or create a set, add expressions,
 * record 1–2 s of each after a countdown (or upload clips/images), retake or delete with undo,
 * train on the server with live progress, then watch the live probability plot, tune thresholds
 * and stickiness, read the coaching, and bind each expression to cutout artwork.
 * Shortcuts: C record the selected expression, X retake its last take, ↑/↓ select, Esc cancel,
 * Ctrl+Z undo the last delete or retake.
 */
import { useCallback, useEffect, useMemo, useRef, useState } from 'react';
import { api, followJob, type Expression, type ExpressionSet, type ExpressionSetSummary, type ModelDocument, type Recording, type RecordingData, type TrainingJob } from '../api/client';
import type { ExpressionBindings } from '../characters/expressionBindings';
import type { SwapSlotInfo } from '../characters/types';
import type { SessionPort } from '../session/port';
import type { Settings } from '../state/settings';
import { analyzeFiles } from '../expressions/clipAnalyzer';
import { confusionOf } from '../expressions/coaching';
import { describeTake, featureModeFor, RecordingBuilder } from '../expressions/recording';
import { MIN_TAKE_FRAMES, recordTake } from '../expressions/takeRecorder';
import { loadPrefs, savePrefs, type ExpressionPrefs } from '../expressions/storage';
import { applyTuning, DEFAULT_TUNING, STICKINESS_RANGE, thresholdFor, type ModelTuning } from '../expressions/tuning';
import { canonicalName } from '../classify/canonicalLabels';
import { BindingsEditor } from './BindingsEditor';
import { CalibrationWizard } from './CalibrationWizard';
import { CoachingView } from './CoachingView';
import { ProbabilityPlot, type ProbabilityPlotHandle } from './ProbabilityPlot';
import { labelColour } from './probabilityHistory';
import { isTypingTarget } from './keyboard';

const THUMBS_PER_TAKE = 6;

/** Feature choices offered for a new set; the first is the default. */
export const FEATURE_PRESETS = [
  { id: 'geometry', label: 'Geometry — eq. 5 + mesh + blendshapes (fast)', blocks: ['eq5', 'mesh', 'blendshapes'] },
  { id: 'eq5', label: 'Eq. 5 only (nine measurements)', blocks: ['eq5'] },
  { id: 'all', label: 'Geometry + appearance (HoG, LBP)', blocks: ['eq5', 'mesh', 'blendshapes', 'hog', 'lbp'] },
  // The CNN feature sets: face-api's 256-value embedding (the canonical network keeps running for them).
  { id: 'cnn', label: "CNN — face-api's embedding", blocks: ['cnn'] },
  { id: 'geometry+cnn', label: 'Handcrafted (geometry) + CNN', blocks: ['eq5', 'mesh', 'blendshapes', 'cnn'] },
] as const;

type Capture =
  | { readonly phase: 'countdown'; readonly expressionId: number; readonly replaceId: number | null; readonly secondsLeft: number }
  | { readonly phase: 'recording'; readonly expressionId: number; readonly replaceId: number | null; readonly frames: number };

interface Undo {
  readonly what: string;
  readonly run: () => Promise<void>;
}

interface LoadedModel {
  readonly id: number;
  readonly doc: ModelDocument;
}

export interface ExpressionsPanelProps {
  readonly session: SessionPort;
  readonly settings: Settings;
  readonly cutoutSlots: readonly SwapSlotInfo[] | null;
}

function grabThumbnail(el: HTMLVideoElement | HTMLImageElement | undefined, mirror: boolean): string | null {
  if (!el) return null;
  const w0 = el instanceof HTMLVideoElement ? el.videoWidth : el.naturalWidth;
  const h0 = el instanceof HTMLVideoElement ? el.videoHeight : el.naturalHeight;
  if (!w0 || !h0) return null;
  const c = document.createElement('canvas');
  c.height = 48;
  c.width = Math.round((48 * w0) / h0);
  const ctx = c.getContext('2d');
  if (!ctx) return null;
  if (mirror) {
    ctx.translate(c.width, 0);
    ctx.scale(-1, 1);
  }
  ctx.drawImage(el, 0, 0, c.width, c.height);
  return c.toDataURL('image/jpeg', 0.7);
}

export function ExpressionsPanel({ session, settings, cutoutSlots }: ExpressionsPanelProps) {
  const [sets, setSets] = useState<ExpressionSetSummary[]>([]);
  const [loaded, setLoaded] = useState(false);
  const [set, setSet] = useState<ExpressionSet | null>(null);
  const [recordings, setRecordings] = useState<Record<number, Recording[]>>({});
  const [selectedId, setSelectedId] = useState<number | null>(null);
  const [capture, setCapture] = useState<Capture | null>(null);
  const [job, setJob] = useState<TrainingJob | null>(null);
  const [model, setModel] = useState<LoadedModel | null>(null);
  const [modelMessage, setModelMessage] = useState<string | null>(null);
  const [prefs, setPrefs] = useState<ExpressionPrefs>(() => loadPrefs());
  const [message, setMessage] = useState<{ tone: 'info' | 'error'; text: string } | null>(null);
  const [undo, setUndo] = useState<Undo | null>(null);
  const [progress, setProgress] = useState<{ what: string; fraction: number } | null>(null);
  const [newSetName, setNewSetName] = useState('');
  const [showNewSet, setShowNewSet] = useState(false);
  const [newSetPreset, setNewSetPreset] = useState<string>(FEATURE_PRESETS[0].id);
  const [newExpression, setNewExpression] = useState('');
  const [countdownS, setCountdownS] = useState(3);
  const [takeS, setTakeS] = useState(1.5);
  const thumbs = useRef(new Map<number, string[]>());
  const plot = useRef<ProbabilityPlotHandle>(null);
  const uploadFor = useRef<number | null>(null);
  const uploadInput = useRef<HTMLInputElement>(null);
  const importInput = useRef<HTMLInputElement>(null);
  const cancelCapture = useRef<(() => void) | null>(null);

  const fail = useCallback((err: unknown) => setMessage({ tone: 'error', text: err instanceof Error ? err.message : String(err) }), []);
  const info = useCallback((text: string) => setMessage({ tone: 'info', text }), []);
  const updatePrefs = useCallback((f: (p: ExpressionPrefs) => ExpressionPrefs) => {
    setPrefs((p) => {
      const next = f(p);
      savePrefs(next);
      return next;
    });
  }, []);

  const expressions: Expression[] = set?.expressions ?? [];
  const selected = expressions.find((e) => e.id === selectedId) ?? null;
  const tuning: ModelTuning = (model && prefs.tuning[String(model.id)]) || DEFAULT_TUNING;
  const setKey = set ? String(set.id) : null;
  const bindings: ExpressionBindings = useMemo(() => (setKey && prefs.bindings[setKey]) || {}, [setKey, prefs.bindings]);

  // --- loading -------------------------------------------------------------------------------

  const refreshSet = useCallback(async (setId: number) => {
    const s = await api.getSet(setId);
    const recs = await Promise.all(s.expressions.map((e) => api.listRecordings(e.id)));
    setSet(s);
    setRecordings(Object.fromEntries(s.expressions.map((e, i) => [e.id, recs[i]])));
    setSelectedId((cur) => (s.expressions.some((e) => e.id === cur) ? cur : (s.expressions[0]?.id ?? null)));
    return s;
  }, []);

  const openSet = useCallback(
    async (setId: number | null) => {
      setMessage(null);
      setUndo(null);
      if (setId === null) {
        setSet(null);
        setModel(null);
        updatePrefs((p) => ({ ...p, lastSetId: null }));
        return;
      }
      try {
        await refreshSet(setId);
        updatePrefs((p) => ({ ...p, lastSetId: setId }));
      } catch (err) {
        setSet(null);
        updatePrefs((p) => ({ ...p, lastSetId: null }));
        fail(err);
      }
    },
    [refreshSet, updatePrefs, fail],
  );

  // Reopening the page restores the last set (and, below, its trained model).
  useEffect(() => {
    void (async () => {
      try {
        const list = await api.listSets();
        setSets(list);
        const last = loadPrefs().lastSetId;
        if (last !== null && list.some((s) => s.id === last)) await openSet(last);
        else if (last !== null) {
          updatePrefs((p) => ({ ...p, lastSetId: null }));
          info('The set used last time no longer exists on this server.');
        }
      } catch (err) {
        fail(err);
      } finally {
        setLoaded(true);
      }
    })();
    // eslint-disable-next-line react-hooks/exhaustive-deps
  }, []);

  // The live worker computes the set's full feature blocks only while a take is being prepared or
  // recorded (from the countdown on); otherwise only what the active model reads (the pipeline adds that).
  const capturing = capture !== null;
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

  // Run the model, with the performer's tuning, in the live worker.
  const tunedDoc = useMemo(() => (model ? applyTuning(model.doc, tuning) : null), [model, tuning]);
  // A set of canonical expressions only (what "Teach Mimic your face" makes) runs blended with the network.
  const blendCanonical = !!model && model.doc.labels.every((l) => canonicalName(l) !== null);
  useEffect(() => {
    plot.current?.clear();
    session.setModel(tunedDoc, { blendCanonical, setId: set?.id, modelId: model?.id, setName: set?.name }).then(
      (r) => setModelMessage(r.ok ? (tunedDoc ? r.message : null) : r.message),
      (err) => setModelMessage(String(err)),
    );
  }, [session, tunedDoc, blendCanonical]);

  useEffect(() => session.setExpressionBindings(bindings), [session, bindings]);

  // The probability plot hears every frame that was recognised.
  useEffect(
    () =>
      session.addFrameListener((r) => {
        // The frame's one expression: the set's (or the blend's) posterior and label, as the cutout shows it.
        const e = r.expression;
        if ((e.source === 'custom' || e.source === 'blend') && e.posterior) plot.current?.push(r.timestampMs, e.labels, e.posterior, e.label);
      }),
    [session],
  );

  // --- sets ----------------------------------------------------------------------------------

  const createSet = async () => {
    const name = newSetName.trim();
    if (!name) return fail(new Error('Give the new set a name.'));
    const preset = FEATURE_PRESETS.find((p) => p.id === newSetPreset) ?? FEATURE_PRESETS[0];
    try {
      const s = await api.createSet({ name, featureBlocks: [...preset.blocks] });
      setSets(await api.listSets());
      setNewSetName('');
      setShowNewSet(false);
      await openSet(s.id);
      info(`Set "${s.name}" created. Record neutral first, then add expressions.`);
    } catch (err) {
      fail(err);
    }
  };

  const deleteSet = async () => {
    if (!set) return;
    if (!window.confirm(`Delete the set "${set.name}" with all its recordings and models? Export it first to keep a copy.`)) return;
    try {
      await api.deleteSet(set.id);
      setSets(await api.listSets());
      await openSet(null);
      info(`Set "${set.name}" deleted.`);
    } catch (err) {
      fail(err);
    }
  };

  const importSet = async (file: File) => {
    try {
      setProgress({ what: `Importing ${file.name}`, fraction: 0.5 });
      const s = await api.importSet(await file.text());
      setSets(await api.listSets());
      await openSet(s.id);
      info(`Imported "${s.name}" (${s.expressions.length} expressions).`);
    } catch (err) {
      fail(err);
    } finally {
      setProgress(null);
    }
  };

  // --- expressions ---------------------------------------------------------------------------

  const addExpression = async () => {
    const name = newExpression.trim();
    if (!set || !name) return;
    try {
      const e = await api.addExpression(set.id, name);
      setNewExpression('');
      await refreshSet(set.id);
      setSelectedId(e.id);
      info(`Added "${e.name}". Press C (or Record) and hold the expression.`);
    } catch (err) {
      fail(err);
    }
  };

  const deleteExpression = async (e: Expression) => {
    if (!set) return;
    try {
      const kept = await Promise.all((recordings[e.id] ?? []).map((r) => api.getRecordingFrames(r.id)));
      await api.deleteExpression(e.id);
      await refreshSet(set.id);
      const setId = set.id;
      setUndo({
        what: `deleting "${e.name}"`,
        run: async () => {
          const restored = await api.addExpression(setId, e.name);
          for (const data of kept) await api.addRecording(restored.id, data);
          await refreshSet(setId);
        },
      });
      info(`Deleted "${e.name}".`);
    } catch (err) {
      fail(err);
    }
  };

  const deleteRecording = async (r: Recording) => {
    if (!set) return;
    try {
      const data = await api.getRecordingFrames(r.id);
      await api.deleteRecording(r.id);
      await refreshSet(set.id);
      const setId = set.id;
      const pics = thumbs.current.get(r.id);
      setUndo({
        what: 'deleting the take',
        run: async () => {
          const back = await api.addRecording(r.expressionId, data);
          if (pics) thumbs.current.set(back.id, pics);
          await refreshSet(setId);
        },
      });
    } catch (err) {
      fail(err);
    }
  };

  const runUndo = async () => {
    if (!undo) return;
    setUndo(null);
    try {
      await undo.run();
      info(`Undid ${undo.what}.`);
    } catch (err) {
      fail(err);
    }
  };

  // --- recording -----------------------------------------------------------------------------

  const saveTake = async (expressionId: number, replaceId: number | null, data: RecordingData, pics: string[]) => {
    if (!set) return;
    const setId = set.id;
    const previous = replaceId !== null ? await api.getRecordingFrames(replaceId) : null;
    const saved = replaceId !== null ? await api.replaceRecording(replaceId, data) : await api.addRecording(expressionId, data);
    thumbs.current.set(saved.id, pics);
    await refreshSet(setId);
    if (previous && replaceId !== null) {
      setUndo({ what: 'the retake', run: async () => void (await api.replaceRecording(replaceId, previous), await refreshSet(setId)) });
    }
  };

  const startCapture = (expressionId: number, replaceId: number | null) => {
    if (!set || capture) return;
    const source = session.currentSource;
    if (!source) return fail(new Error('Start the camera (or open a video) first — or upload clips for this expression.'));
    setMessage(null);
    const blocks = set.featureBlocks as RecordingBuilder['blocks'];
    session.setFeatureMode(featureModeFor(blocks)); // now, so not even a countdown of 0 loses frames
    let cancelled = false;
    let timers: ReturnType<typeof setTimeout>[] = [];
    const take = new AbortController();
    cancelCapture.current = () => {
      cancelled = true;
      timers.forEach(clearTimeout);
      take.abort();
      setCapture(null);
      cancelCapture.current = null;
      info('Recording cancelled.');
    };
    const record = async () => {
      if (cancelled) return;
      const pics: string[] = [];
      setCapture({ phase: 'recording', expressionId, replaceId, frames: 0 });
      const takeMs = takeS * 1000;
      for (let k = 0; k < THUMBS_PER_TAKE; k++) {
        timers.push(setTimeout(() => {
          const p = grabThumbnail(session.currentSource?.element, settings.mirror);
          if (p) pics.push(p);
        }, ((k + 0.5) * takeMs) / THUMBS_PER_TAKE));
      }
      // A slow machine (few frames per second) records on until the take has enough frames.
      const builder = await recordTake(session, blocks, takeMs, {
        signal: take.signal,
        onFrames: (kept) => setCapture((c) => (c && c.phase === 'recording' ? { ...c, frames: kept } : c)),
      });
      if (cancelled) return;
      cancelCapture.current = null;
      setCapture(null);
      const counts = builder.counts;
      const text = describeTake(counts, MIN_TAKE_FRAMES);
      if (counts.kept < MIN_TAKE_FRAMES) return fail(new Error(text));
      saveTake(expressionId, replaceId, builder.toRecordingData(), pics).then(() => info(text), fail);
    };
    const tick = (left: number) => {
      if (cancelled) return;
      if (left <= 0) return void record();
      setCapture({ phase: 'countdown', expressionId, replaceId, secondsLeft: left });
      timers.push(setTimeout(() => tick(left - 1), 1000));
    };
    timers = [];
    tick(countdownS);
  };

  const retakeLast = (expressionId: number) => {
    const recs = recordings[expressionId] ?? [];
    startCapture(expressionId, recs.length ? recs[recs.length - 1].id : null);
  };

  const uploadFiles = async (expressionId: number, files: File[]) => {
    if (!set || !files.length) return;
    try {
      const results = await analyzeFiles(files, set.featureBlocks as RecordingBuilder['blocks'], (p) =>
        setProgress({ what: `Analysing ${p.file}`, fraction: p.fraction }),
        settings,
      );
      const lines: string[] = [];
      for (const { file, builder } of results) {
        const counts = builder.counts;
        if (counts.kept === 0) {
          lines.push(`${file}: no usable face found`);
          continue;
        }
        const saved = await api.addRecording(expressionId, builder.toRecordingData());
        thumbs.current.delete(saved.id);
        lines.push(`${file}: ${describeTake(counts, 1)}`);
      }
      await refreshSet(set.id);
      const anyKept = results.some((r) => r.builder.counts.kept > 0);
      (anyKept ? info : (t: string) => fail(new Error(t)))(lines.join('; '));
    } catch (err) {
      fail(err);
    } finally {
      setProgress(null);
    }
  };

  // --- training ------------------------------------------------------------------------------

  const train = async () => {
    if (!set) return;
    setMessage(null);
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
  };
  const training = job !== null && (job.status === 'queued' || job.status === 'running');

  const setTuning = (t: ModelTuning) => {
    if (!model) return;
    updatePrefs((p) => ({ ...p, tuning: { ...p.tuning, [String(model.id)]: t } }));
  };

  // --- keyboard ------------------------------------------------------------------------------

  useEffect(() => {
    const onKey = (e: KeyboardEvent) => {
      if (isTypingTarget(e.target)) return;
      if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === 'z' && undo) {
        e.preventDefault();
        void runUndo();
        return;
      }
      if (e.ctrlKey || e.metaKey || e.altKey || !set) return;
      const k = e.key;
      if (k === 'Escape' && cancelCapture.current) cancelCapture.current();
      else if ((k === 'c' || k === 'C') && selected && !e.shiftKey) startCapture(selected.id, null);
      else if ((k === 'x' || k === 'X') && selected) retakeLast(selected.id);
      else if (k === 'ArrowDown' || k === 'ArrowUp') {
        const i = expressions.findIndex((x) => x.id === selectedId);
        const j = Math.min(expressions.length - 1, Math.max(0, i + (k === 'ArrowDown' ? 1 : -1)));
        if (expressions[j]) setSelectedId(expressions[j].id);
      } else return;
      e.preventDefault();
    };
    window.addEventListener('keydown', onKey);
    return () => window.removeEventListener('keydown', onKey);
  });

  // --- view ----------------------------------------------------------------------------------

  const confusion = model ? confusionOf(model.doc) : null;
  const captureFor = (id: number) => (capture && capture.expressionId === id ? capture : null);

  return (
    <section className="expressions" data-testid="expressions-panel" data-set-id={set?.id ?? ''} data-model-id={model?.id ?? ''} data-loaded={loaded}>
      <div className="expr-sets">
        <select
          aria-label="Expression set"
          data-testid="set-select"
          value={set?.id ?? ''}
          onChange={(e) => void openSet(e.target.value ? Number(e.target.value) : null)}
        >
          <option value="">No set (canonical poses only)</option>
          {sets.map((s) => <option key={s.id} value={s.id}>{s.name}</option>)}
        </select>
        {set && (
          <>
            <a className="button" href={`/api/sets/${set.id}/export`} download data-testid="export-set" title="Download the set, its recordings and model as one file">Export</a>
            <button onClick={() => void deleteSet()} title="Delete this set">Delete</button>
          </>
        )}
        <button onClick={() => importInput.current?.click()} data-testid="import-set" title="Add a set from an exported file">Import…</button>
        {sets.length > 0 && !showNewSet && <button onClick={() => setShowNewSet(true)} data-testid="new-set-toggle">New…</button>}
        <input ref={importInput} type="file" accept=".json,application/json" hidden data-testid="import-input" onChange={(e) => {
          const f = e.target.files?.[0];
          if (f) void importSet(f);
          e.target.value = '';
        }} />
      </div>
      <CalibrationWizard
        session={session}
        onError={fail}
        onDone={(setId, seconds) => {
          void (async () => {
            setSets(await api.listSets());
            await openSet(setId);
            info(`Mimic learnt your face in ${seconds.toFixed(1)} s: your seven expressions now run blended with the canonical network.`);
          })().catch(fail);
        }}
      />
      {(showNewSet || sets.length === 0) && <form className="expr-new-set" onSubmit={(e) => {
        e.preventDefault();
        void createSet();
      }}>
        <input placeholder="New set name" value={newSetName} onChange={(e) => setNewSetName(e.target.value)} data-testid="new-set-name" maxLength={64} />
        <select aria-label="Features of the new set" value={newSetPreset} onChange={(e) => setNewSetPreset(e.target.value)} data-testid="new-set-features">
          {FEATURE_PRESETS.map((p) => <option key={p.id} value={p.id}>{p.label}</option>)}
        </select>
        <button type="submit" data-testid="create-set">Create set</button>
        {sets.length > 0 && <button type="button" onClick={() => setShowNewSet(false)}>Cancel</button>}
      </form>}

      {message && (
        <div className={`expr-message ${message.tone}`} data-testid="expressions-message" data-tone={message.tone} role={message.tone === 'error' ? 'alert' : 'status'}>
          {message.text}
        </div>
      )}
      {undo && (
        <div className="expr-undo" data-testid="undo-bar">
          <button onClick={() => void runUndo()} data-testid="undo">Undo {undo.what} <kbd>Ctrl+Z</kbd></button>
        </div>
      )}
      {progress && (
        <div className="expr-progress" data-testid="analysis-progress">
          {progress.what} <progress value={progress.fraction} max={1} />
        </div>
      )}

      {set && (
        <>
          {model && (
            <>
              <ProbabilityPlot ref={plot} thresholds={Object.fromEntries(model.doc.labels.map((l) => [l, thresholdFor(model.doc, tuning, l)]))} />
              <label className="expr-stickiness">
                Stickiness
                <input
                  type="range" min={Math.log2(STICKINESS_RANGE[0])} max={Math.log2(STICKINESS_RANGE[1])} step={0.25}
                  value={Math.log2(tuning.stickiness)}
                  data-testid="stickiness"
                  onChange={(ev) => setTuning({ ...tuning, stickiness: 2 ** Number(ev.target.value) })}
                  title="Higher: labels hold longer (no flicker, a little more delay). Lower: faster, twitchier."
                />
                <span>×{tuning.stickiness.toFixed(2)}</span>
                <button onClick={() => setTuning(DEFAULT_TUNING)} title="Back to the trained thresholds and stickiness">Reset</button>
              </label>
            </>
          )}
          <div className="expr-take-settings">
            <label>Countdown <input type="number" min={0} max={10} value={countdownS} onChange={(e) => setCountdownS(Math.max(0, Math.min(10, Number(e.target.value) || 0)))} data-testid="countdown-seconds" /> s</label>
            <label>Take <input type="number" min={0.5} max={5} step={0.5} value={takeS} onChange={(e) => setTakeS(Math.max(0.5, Math.min(5, Number(e.target.value) || 1.5)))} data-testid="take-seconds" /> s</label>
          </div>
          <div className="muted keys"><kbd>C</kbd> record selected · <kbd>X</kbd> retake its last take · <kbd>↑</kbd><kbd>↓</kbd> select · <kbd>Esc</kbd> cancel · <kbd>Ctrl+Z</kbd> undo</div>
          <ul className="expr-list" data-testid="expression-list">
            {expressions.map((e, i) => {
              const recs = recordings[e.id] ?? [];
              const c = captureFor(e.id);
              const label = e.name;
              return (
                <li
                  key={e.id}
                  className={`expr-item ${e.id === selectedId ? 'selected' : ''}`}
                  data-testid={`expression-${label}`}
                  data-frames={e.frameCount}
                  onClick={() => setSelectedId(e.id)}
                >
                  <div className="expr-row">
                    <span className="swatch" style={{ background: labelColour(model ? model.doc.labels.indexOf(label) : i) }} />
                    <strong>{label}</strong>
                    <span className="muted">{e.recordingCount} take{e.recordingCount === 1 ? '' : 's'} · {e.frameCount} frames</span>
                    <span className="grow" />
                    <button onClick={(ev) => (ev.stopPropagation(), startCapture(e.id, null))} disabled={!!capture} data-testid={`record-${label}`} title="Record (C)">Record</button>
                    <button onClick={(ev) => (ev.stopPropagation(), (uploadFor.current = e.id), uploadInput.current?.click())} data-testid={`upload-${label}`} title="Use video clips or images">Upload…</button>
                    {!e.isNeutral && <button onClick={(ev) => (ev.stopPropagation(), void deleteExpression(e))} title="Delete this expression" data-testid={`delete-${label}`}>✕</button>}
                  </div>
                  {c && (
                    <div className={`expr-capture ${c.phase}`} data-testid="capture-status" data-phase={c.phase}>
                      {c.phase === 'countdown' ? `Get ready: ${c.secondsLeft}…` : `● Recording — ${c.frames} frames${c.frames < MIN_TAKE_FRAMES ? ` (need ${MIN_TAKE_FRAMES} — hold it)` : ''}`} <small>(Esc cancels)</small>
                    </div>
                  )}
                  {e.id === selectedId && recs.length > 0 && (
                    <div className="expr-takes">
                      {recs.map((r) => (
                        <div className="expr-take" key={r.id} data-testid="take">
                          <div className="thumbs">
                            {(thumbs.current.get(r.id) ?? []).map((src, k) => <img key={k} src={src} alt="" />)}
                            {!thumbs.current.has(r.id) && <span className="muted">{r.frameCount} frames · {(r.durationMs / 1000).toFixed(1)} s</span>}
                          </div>
                          <button onClick={(ev) => (ev.stopPropagation(), startCapture(e.id, r.id))} disabled={!!capture} title="Record this take again (X for the last one)">Retake</button>
                          <button onClick={(ev) => (ev.stopPropagation(), void deleteRecording(r))} title="Delete this take" data-testid="delete-take">Delete</button>
                        </div>
                      ))}
                    </div>
                  )}
                  {e.id === selectedId && model && !e.isNeutral && model.doc.labels.includes(label) && (
                    <label className="expr-threshold" onClick={(ev) => ev.stopPropagation()}>
                      Threshold
                      <input
                        type="range" min={0.05} max={0.99} step={0.01}
                        value={thresholdFor(model.doc, tuning, label)}
                        data-testid={`threshold-${label}`}
                        onChange={(ev) => setTuning({ ...tuning, thresholds: { ...tuning.thresholds, [label]: Number(ev.target.value) } })}
                      />
                      <span>{thresholdFor(model.doc, tuning, label).toFixed(2)}</span>
                    </label>
                  )}
                </li>
              );
            })}
          </ul>
          <input ref={uploadInput} type="file" accept="video/*,image/*" multiple hidden data-testid="upload-input" onChange={(e) => {
            const files = Array.from(e.target.files ?? []);
            e.target.value = '';
            if (uploadFor.current !== null) void uploadFiles(uploadFor.current, files);
          }} />
          <form className="expr-add" onSubmit={(e) => {
            e.preventDefault();
            void addExpression();
          }}>
            <input placeholder='New expression, e.g. "tongue out"' value={newExpression} onChange={(e) => setNewExpression(e.target.value)} data-testid="new-expression-name" maxLength={64} />
            <button type="submit" data-testid="add-expression">Add</button>
          </form>

          <div className="expr-train">
            <button onClick={() => void train()} disabled={training} data-testid="train">{training ? 'Training…' : 'Train'}</button>
            {job && (
              <span className="job" data-testid="training-status" data-status={job.status}>
                <progress value={job.progress} max={1} /> {job.status === 'failed' ? 'failed' : job.stage}
              </span>
            )}
            {set.modelUpToDate === false && !training && <span className="warn" data-testid="model-stale">Recordings changed since the last training — train again.</span>}
          </div>
          {modelMessage && <div className="muted" data-testid="model-message">{modelMessage}</div>}

          {model && (
            <>
              {confusion && (
                <details open>
                  <summary>How well they separate (cross-validated)</summary>
                  <CoachingView confusion={confusion} onRetake={(label) => {
                    const e = expressions.find((x) => x.name === label);
                    if (e) {
                      setSelectedId(e.id);
                      retakeLast(e.id);
                    }
                  }} />
                </details>
              )}
            </>
          )}
          <details>
            <summary>Artwork for each expression</summary>
            <BindingsEditor
              labels={expressions.map((e) => e.name)}
              slots={cutoutSlots}
              bindings={bindings}
              onChange={(b) => updatePrefs((p) => ({ ...p, bindings: { ...p.bindings, [String(set.id)]: b } }))}
            />
          </details>
        </>
      )}
    </section>
  );
}
