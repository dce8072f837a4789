/**
 * The Expressions panel (seed 000's custom expressions): pick or create a set, add expressions,
 * record 1–2 s of each after a countdown (or upload clips/images), retake or delete with undo,
 * train on the server with live progress, then watch the live probability plot, tune thresholds
 * and stickiness, read the coaching, and bind each expression to cutout artwork.
 * Shortcuts: C record the selected expression, X retake its last take, ↑/↓ select, Esc cancel,
 * Ctrl+Z undo the last delete or retake.
 */
import { useCallback, useEffect, useMemo, useRef, useState } from 'react';
import type { ExpressionBindings } from '../characters/expressionBindings';
import type { SwapSlotInfo } from '../characters/types';
import type { SessionPort } from '../session/port';
import type { Settings } from '../state/settings';
import { confusionOf } from '../expressions/coaching';
import { MIN_TAKE_FRAMES } from '../expressions/takeRecorder';
import { loadPrefs, savePrefs, type ExpressionPrefs } from '../expressions/storage';
import { DEFAULT_TUNING, STICKINESS_RANGE, thresholdFor } from '../expressions/tuning';
import { BindingsEditor } from './BindingsEditor';
import { CalibrationWizard } from './CalibrationWizard';
import { CoachingView } from './CoachingView';
import { useExpressionSet } from './expressions/useExpressionSet';
import { useSetModel, useTrainingJob } from './expressions/useSetModel';
import { useTakeCapture } from './expressions/useTakeCapture';
import { ProbabilityPlot, type ProbabilityPlotHandle } from './ProbabilityPlot';
import { labelColour } from './probabilityHistory';
import { isTypingTarget } from './keyboard';

/** Feature choices offered for a new set; the first is the default. */
export const FEATURE_PRESETS = [
  { id: 'geometry', label: 'Geometry — eq. 5 + mesh + blendshapes (fast)', blocks: ['eq5', 'mesh', 'blendshapes'] },
  { id: 'eq5', label: 'Eq. 5 only (nine measurements)', blocks: ['eq5'] },
  { id: 'all', label: 'Geometry + appearance (HoG, LBP)', blocks: ['eq5', 'mesh', 'blendshapes', 'hog', 'lbp'] },
  // The CNN feature sets: face-api's 256-value embedding (the canonical network keeps running for them).
  { id: 'cnn', label: "CNN — face-api's embedding", blocks: ['cnn'] },
  { id: 'geometry+cnn', label: 'Handcrafted (geometry) + CNN', blocks: ['eq5', 'mesh', 'blendshapes', 'cnn'] },
] as const;

export interface ExpressionsPanelProps {
  readonly session: SessionPort;
  readonly settings: Settings;
  readonly cutoutSlots: readonly SwapSlotInfo[] | null;
}

/**
 * The panel composes four parts (ui/expressions/): the set on the server with undo
 * (useExpressionSet), the take state machine (useTakeCapture), the model in the live session
 * (useSetModel) and training jobs (useTrainingJob); it keeps the messages, the forms, the keyboard.
 */
export function ExpressionsPanel({ session, settings, cutoutSlots }: ExpressionsPanelProps) {
  const [prefs, setPrefs] = useState<ExpressionPrefs>(() => loadPrefs());
  const [message, setMessage] = useState<{ tone: 'info' | 'error'; text: string } | null>(null);
  const [progress, setProgress] = useState<{ what: string; fraction: number } | null>(null);
  const [newSetName, setNewSetName] = useState('');
  const [showNewSet, setShowNewSet] = useState(false);
  const [newSetPreset, setNewSetPreset] = useState<string>(FEATURE_PRESETS[0].id);
  const [newExpression, setNewExpression] = useState('');
  const [countdownS, setCountdownS] = useState(3);
  const [takeS, setTakeS] = useState(1.5);
  const plot = useRef<ProbabilityPlotHandle>(null);
  const uploadFor = useRef<number | null>(null);
  const uploadInput = useRef<HTMLInputElement>(null);
  const importInput = useRef<HTMLInputElement>(null);

  const fail = useCallback((err: unknown) => setMessage({ tone: 'error', text: err instanceof Error ? err.message : String(err) }), []);
  const info = useCallback((text: string) => setMessage({ tone: 'info', text }), []);
  const clearMessage = useCallback(() => setMessage(null), []);
  const updatePrefs = useCallback((f: (p: ExpressionPrefs) => ExpressionPrefs) => {
    setPrefs((p) => {
      const next = f(p);
      savePrefs(next);
      return next;
    });
  }, []);

  const store = useExpressionSet({ info, fail, clearMessage, setProgress, updatePrefs });
  const { sets, loaded, set, recordings, selectedId, setSelectedId, undo, thumbs, openSet, runUndo } = store;
  const expressions = set?.expressions ?? [];
  const selected = expressions.find((e) => e.id === selectedId) ?? null;
  const setKey = set ? String(set.id) : null;
  const bindings: ExpressionBindings = useMemo(() => (setKey && prefs.bindings[setKey]) || {}, [setKey, prefs.bindings]);

  const { capture, startCapture, cancel } = useTakeCapture({
    session, set, countdownS, takeS, mirror: settings.mirror, saveTake: store.saveTake, info, fail, clearMessage,
  });
  const { model, modelMessage, tuning, setTuning } = useSetModel({ session, set, capturing: capture !== null, prefs, updatePrefs, bindings, plot, fail });
  const { job, train, training } = useTrainingJob({ refreshSet: store.refreshSet, info, fail, clearMessage });

  const createSet = async () => {
    const name = newSetName.trim();
    if (!name) return fail(new Error('Give the new set a name.'));
    const preset = FEATURE_PRESETS.find((p) => p.id === newSetPreset) ?? FEATURE_PRESETS[0];
    if (await store.createSet(name, preset.blocks)) {
      setNewSetName('');
      setShowNewSet(false);
    }
  };

  const addExpression = async () => {
    if (await store.addExpression(newExpression.trim())) setNewExpression('');
  };

  const retakeLast = (expressionId: number) => {
    const recs = recordings[expressionId] ?? [];
    startCapture(expressionId, recs.length ? recs[recs.length - 1].id : null);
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
      if (k === 'Escape') cancel();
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
            <button onClick={() => void store.deleteSet()} title="Delete this set">Delete</button>
          </>
        )}
        <button onClick={() => importInput.current?.click()} data-testid="import-set" title="Add a set from an exported file">Import…</button>
        {sets.length > 0 && !showNewSet && <button onClick={() => setShowNewSet(true)} data-testid="new-set-toggle">New…</button>}
        <input ref={importInput} type="file" accept=".json,application/json" hidden data-testid="import-input" onChange={(e) => {
          const f = e.target.files?.[0];
          if (f) void store.importSet(f);
          e.target.value = '';
        }} />
      </div>
      <CalibrationWizard
        session={session}
        onError={fail}
        onDone={(setId, seconds) => {
          void (async () => {
            await store.adoptSet(setId);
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
                    {!e.isNeutral && <button onClick={(ev) => (ev.stopPropagation(), void store.deleteExpression(e))} title="Delete this expression" data-testid={`delete-${label}`}>✕</button>}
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
                          <button onClick={(ev) => (ev.stopPropagation(), void store.deleteRecording(r))} title="Delete this take" data-testid="delete-take">Delete</button>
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
            if (uploadFor.current !== null) void store.uploadFiles(uploadFor.current, files, settings);
          }} />
          <form className="expr-add" onSubmit={(e) => {
            e.preventDefault();
            void addExpression();
          }}>
            <input placeholder='New expression, e.g. "tongue out"' value={newExpression} onChange={(e) => setNewExpression(e.target.value)} data-testid="new-expression-name" maxLength={64} />
            <button type="submit" data-testid="add-expression">Add</button>
          </form>

          <div className="expr-train">
            <button onClick={() => void train(set)} disabled={training} data-testid="train">{training ? 'Training…' : 'Train'}</button>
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
