/**
 * One open take: transport (play, pause, step, loop), the timeline, hand edits of the expression
 * track with undo/redo (saved to the server after each edit), re-decoding with the current model
 * (the old track stays until Accept), and exports with progress. While it is open the characters
 * replay the take (SessionPort.setPlayback); Esc or "Back to live" hands them back.
 */
import { useCallback, useEffect, useMemo, useRef, useState } from 'react';
import type { SessionPort } from '../../session/port';
import type { ExpressionTrack, Take } from '../../takes/format';
import { TakePlayer, type LoopRange } from '../../takes/player';
import { deleteSegment, moveBoundary, relabelSegment } from '../../takes/track';
import { UndoHistory } from '../../takes/history';
import { redecodeTake } from '../../takes/redecode';
import { takesApi } from '../../takes/api';
import { characterExists } from '../../takes/characters';
import { Timeline, type TimelineHandle } from './Timeline';
import { formatTime } from './timelineGeometry';
import { ExportBar } from './ExportBar';
import { labelColour } from '../probabilityHistory';
import { CANONICAL_LABELS } from '../../classify/canonicalLabels';
import { blendsWithCanonical } from '../../classify/decision';
import { isTypingTarget } from '../keyboard';

interface Props {
  take: Take;
  session: SessionPort;
  /** The characters on screen now (export defaults, the missing-character notice). */
  cutoutId: string;
  meshId: string;
  onClose(): void;
  onSaved(take: Take): void;
}

interface Candidate {
  readonly track: ExpressionTrack;
  readonly posteriors: readonly (readonly number[] | null)[];
  readonly labels: readonly string[];
}

export function TakeEditor({ take, session, cutoutId, meshId, onClose, onSaved }: Props) {
  const player = useMemo(() => new TakePlayer(take), [take]);
  const timeline = useRef<TimelineHandle>(null);
  const positionEl = useRef<HTMLSpanElement>(null);
  const root = useRef<HTMLDivElement>(null);
  const [track, setTrack] = useState<ExpressionTrack>(take.track);
  const history = useRef(new UndoHistory<ExpressionTrack>(take.track, 200));
  const [, setHistoryVersion] = useState(0);
  const [selected, setSelected] = useState<number | null>(null);
  const [playing, setPlaying] = useState(false);
  const [loop, setLoop] = useState<LoopRange | null>(null);
  const [candidate, setCandidate] = useState<Candidate | null>(null);
  const [redecoding, setRedecoding] = useState<number | null>(null);
  const [message, setMessage] = useState<{ text: string; error: boolean } | null>(null);
  const [saveState, setSaveState] = useState<'saved' | 'saving' | 'unsaved' | 'failed'>('saved');
  const active = useRef(false);
  const redecodeAbort = useRef<AbortController | null>(null);

  // The characters replay this take while it is open.
  useEffect(() => {
    player.onPosition = (ms, isPlaying) => {
      timeline.current?.setPosition(ms);
      if (positionEl.current) {
        const text = `${formatTime(ms)} / ${formatTime(take.durationMs)}`;
        if (positionEl.current.textContent !== text) positionEl.current.textContent = text;
        positionEl.current.dataset.positionMs = String(Math.round(ms));
      }
      if (isPlaying !== playingRef.current) {
        playingRef.current = isPlaying;
        setPlaying(isPlaying);
      }
    };
    session.setPlayback(player);
    return () => session.setPlayback(null);
  }, [player, session, take.durationMs]);
  const playingRef = useRef(false);

  useEffect(() => {
    player.track = candidate?.track ?? track;
  }, [player, track, candidate]);

  // Edits are saved shortly after the last one (a crash or a closed tab keeps them).
  const saveTimer = useRef<ReturnType<typeof setTimeout> | null>(null);
  const save = useCallback(
    (t: ExpressionTrack) => {
      if (take.id === null) return;
      setSaveState('unsaved');
      if (saveTimer.current) clearTimeout(saveTimer.current);
      saveTimer.current = setTimeout(() => {
        setSaveState('saving');
        takesApi
          .update(take.id!, { track: t })
          .then(() => {
            setSaveState('saved');
            onSaved({ ...take, track: t });
          })
          .catch((err: unknown) => {
            setSaveState('failed');
            setMessage({ text: `The edit is kept here but was not saved: ${err instanceof Error ? err.message : String(err)}`, error: true });
          });
      }, 400);
    },
    [take, onSaved],
  );

  const commit = useCallback(
    (next: ExpressionTrack) => {
      history.current.push(next);
      setHistoryVersion((v) => v + 1);
      setTrack(next);
      save(next);
    },
    [save],
  );

  const undo = useCallback(() => {
    if (!history.current.canUndo) return;
    const prev = history.current.undo();
    setHistoryVersion((v) => v + 1);
    setTrack(prev);
    setSelected(null);
    save(prev);
  }, [save]);
  const redo = useCallback(() => {
    if (!history.current.canRedo) return;
    const next = history.current.redo();
    setHistoryVersion((v) => v + 1);
    setTrack(next);
    setSelected(null);
    save(next);
  }, [save]);

  // A boundary drag previews live and becomes one undo step when released.
  const dragBase = useRef<ExpressionTrack | null>(null);
  const onMoveBoundary = (index: number, ms: number, done: boolean) => {
    const base = dragBase.current ?? track;
    if (!dragBase.current) dragBase.current = track;
    const next = moveBoundary(base, index, ms);
    if (!done) {
      setTrack(next);
      return;
    }
    dragBase.current = null;
    commit(next);
  };

  // The edit functions throw RangeError with a readable message on impossible edits.
  const tryEdit = (edit: () => ExpressionTrack) => {
    try {
      commit(edit());
      return true;
    } catch (err) {
      setMessage({ text: err instanceof Error ? err.message : String(err), error: true });
      return false;
    }
  };
  const relabel = (label: string) => {
    if (selected === null) return;
    tryEdit(() => relabelSegment(track, selected, label));
    setSelected(null);
  };
  const removeSelected = () => {
    if (selected === null || track.segments.length < 2) return;
    if (tryEdit(() => deleteSegment(track, selected))) setSelected(null);
  };

  const loopSelected = () => {
    if (loop) {
      setLoop(null);
      player.setLoop(null);
      return;
    }
    const seg = selected !== null ? track.segments[selected] : null;
    const range = seg ? { startMs: seg.startMs, endMs: seg.endMs } : { startMs: 0, endMs: take.durationMs };
    setLoop(range);
    player.setLoop(range);
    player.seek(range.startMs);
  };

  const model = session.activeModel;
  const redecode = async () => {
    if (!model) return;
    setMessage(null);
    setRedecoding(0);
    const ac = new AbortController();
    redecodeAbort.current = ac;
    try {
      const r = await redecodeTake(take, model.doc, { modelId: model.modelId, onProgress: (done: number, total: number) => setRedecoding(total ? done / total : 0), signal: ac.signal });
      setCandidate({ track: r.track, posteriors: r.posteriors, labels: r.track.labels });
      if (blendsWithCanonical(r.track.labels) && r.blendedFrames === 0) {
        setMessage({
          text: 'This take does not keep the canonical network’s answers (it was recorded with the network off, or by an older Mimic): your calibration set re-decoded it alone, without the blend with the network you saw live.',
          error: false,
        });
      }
    } catch (err) {
      if (!ac.signal.aborted) setMessage({ text: err instanceof Error ? err.message : String(err), error: true });
    } finally {
      setRedecoding(null);
      redecodeAbort.current = null;
    }
  };
  const acceptCandidate = () => {
    if (!candidate) return;
    commit(candidate.track);
    setCandidate(null);
    setMessage({ text: `Kept the re-decoded track (${candidate.track.segments.length} segments); Ctrl+Z brings the old one back.`, error: false });
  };

  // Keyboard: only while the performer works in this editor (the expression panel has its own Ctrl+Z).
  useEffect(() => {
    const el = root.current;
    const activate = (e: Event) => {
      active.current = !!el && el.contains(e.target as Node);
    };
    window.addEventListener('pointerdown', activate, true);
    window.addEventListener('focusin', activate, true);
    const onKey = (e: KeyboardEvent) => {
      if (isTypingTarget(e.target)) return;
      const k = e.key;
      const mod = e.ctrlKey || e.metaKey;
      let handled = true;
      if (mod && (k === 'z' || k === 'Z') && active.current) {
        if (e.shiftKey) redo();
        else undo();
      } else if (mod && (k === 'y' || k === 'Y') && active.current) redo();
      else if (mod || e.altKey) handled = false;
      else if (k === ' ' && active.current) player.toggle();
      else if (k === 'ArrowLeft' && active.current) player.step(-1);
      else if (k === 'ArrowRight' && active.current) player.step(1);
      else if (k === 'Home' && active.current) player.seek(0);
      else if (k === 'End' && active.current) player.seek(take.durationMs);
      else if ((k === 'l' || k === 'L') && active.current) loopSelected();
      else if ((k === 'Delete' || k === 'Backspace') && active.current) removeSelected();
      else if (k === 'Escape') onClose();
      else handled = false;
      if (handled) {
        e.preventDefault();
        e.stopImmediatePropagation();
      }
    };
    window.addEventListener('keydown', onKey, true);
    return () => {
      window.removeEventListener('pointerdown', activate, true);
      window.removeEventListener('focusin', activate, true);
      window.removeEventListener('keydown', onKey, true);
    };
  });

  const missing = !characterExists(take.character);
  const exportable = useMemo(() => ({ ...take, track }), [take, track]);
  const shownTrack = track;
  const seg = selected !== null ? shownTrack.segments[selected] : null;
  // The plot shows what made the labels: the custom set's posterior, or the canonical network's.
  const livePlot = useMemo(
    () =>
      take.recognizer
        ? { labels: take.recognizer.labels, posteriors: take.frames.map((f) => f.posterior) }
        : { labels: CANONICAL_LABELS, posteriors: take.frames.map((f) => f.canonical?.probabilities ?? null) },
    [take],
  );
  const posteriors = candidate?.posteriors ?? livePlot.posteriors;
  const plotLabels = candidate?.labels ?? livePlot.labels;

  return (
    <div className="take-editor" ref={root} data-testid="take-editor" data-take-id={take.id ?? ''} data-segments={track.segments.length} data-save-state={saveState} tabIndex={-1}>
      <div className="take-editor-head">
        <strong>{take.name}</strong>
        <span className="muted">
          {take.frames.length} frames · {take.fps.toFixed(1)} fps · {take.recognizer ? `labels from “${take.recognizer.setName ?? 'a custom set'}”` : 'canonical labels'}
        </span>
        <span className={`save-state ${saveState}`} data-testid="take-save-state">{saveState === 'saved' ? 'saved' : saveState === 'saving' ? 'saving…' : saveState === 'failed' ? 'not saved' : 'unsaved'}</span>
        <span className="grow" />
        <button onClick={onClose} data-testid="take-close" title="Esc">Back to live <kbd>Esc</kbd></button>
      </div>
      {missing && (
        <div className="expr-message" data-testid="take-character-missing">
          This take was recorded with the {take.character.kind} “{take.character.id}”, which no longer exists; it replays on the characters shown.
        </div>
      )}
      <div className="take-transport">
        <button onClick={() => player.seek(0)} title="Home">|◀</button>
        <button onClick={() => player.step(-1)} title="←">◀︎|</button>
        <button onClick={() => player.toggle()} data-testid="take-play" data-playing={playing} title="Space">{playing ? '❚❚ Pause' : '▶ Play'} <kbd>Space</kbd></button>
        <button onClick={() => player.step(1)} title="→">|▶︎</button>
        <button onClick={loopSelected} data-testid="take-loop" aria-pressed={loop !== null} title="L: loop the selected segment (or the whole take)">
          {loop ? `Loop ${formatTime(loop.startMs)}–${formatTime(loop.endMs)} ✕` : 'Loop'} <kbd>L</kbd>
        </button>
        <span ref={positionEl} className="take-position" data-testid="take-position">0:00.0</span>
      </div>
      <Timeline
        ref={timeline}
        take={take}
        track={shownTrack}
        candidate={candidate?.track ?? null}
        posteriors={posteriors}
        plotLabels={plotLabels}
        loop={loop}
        selected={selected}
        onSeek={(ms) => player.seek(ms)}
        onSelect={setSelected}
        onMoveBoundary={onMoveBoundary}
        onLoop={(r) => {
          setLoop(r);
          player.setLoop(r);
        }}
      />
      <ol className="take-segments" data-testid="take-segments" aria-label="Expression segments">
        {shownTrack.segments.map((s, i) => (
          <li key={`${i}-${s.startMs}`}>
            <button
              className={i === selected ? 'selected' : ''}
              onClick={() => {
                setSelected(i);
                player.seek(s.startMs);
              }}
              data-testid={`take-segment-${i}`}
              data-label={s.label}
              data-start-ms={s.startMs}
              data-end-ms={s.endMs}
            >
              <span className="swatch" style={{ background: labelColour(shownTrack.labels.indexOf(s.label)) }} /> {s.label} {formatTime(s.startMs)}–{formatTime(s.endMs)}
            </button>
          </li>
        ))}
      </ol>
      <div className="take-edit-bar">
        <label>
          Segment{' '}
          <select value={seg?.label ?? ''} disabled={!seg} onChange={(e) => relabel(e.target.value)} data-testid="take-relabel" aria-label="Label of the selected segment">
            {!seg && <option value="">select a segment</option>}
            {shownTrack.labels.map((l) => (
              <option key={l} value={l}>{l}</option>
            ))}
          </select>
        </label>
        <button onClick={removeSelected} disabled={!seg || shownTrack.segments.length < 2} data-testid="take-delete-segment" title="Delete: its time goes to the neighbour">Delete segment <kbd>Del</kbd></button>
        <button onClick={undo} disabled={!history.current.canUndo} data-testid="take-undo" title="Ctrl+Z">Undo</button>
        <button onClick={redo} disabled={!history.current.canRedo} data-testid="take-redo" title="Ctrl+Shift+Z">Redo</button>
        <span className="grow" />
        {redecoding !== null ? (
          <span className="job">
            Re-decoding <progress value={redecoding} max={1} data-testid="take-redecode-progress" />
            <button onClick={() => redecodeAbort.current?.abort()}>Cancel</button>
          </span>
        ) : candidate ? (
          <span className="job" data-testid="take-candidate">
            New track: {candidate.track.segments.length} segments (under the current one)
            <button onClick={acceptCandidate} data-testid="take-accept">Accept</button>
            <button onClick={() => setCandidate(null)} data-testid="take-discard">Discard</button>
          </span>
        ) : (
          <button
            onClick={() => void redecode()}
            disabled={!model}
            data-testid="take-redecode"
            title={model ? 'Recognise this take again with the set that is trained now; the old track stays until you accept' : 'Train or open a custom expression set first'}
          >
            Re-decode{model?.setName ? ` with “${model.setName}”` : ''}
          </button>
        )}
      </div>
      {message && <div className={`expr-message ${message.error ? 'error' : ''}`} data-testid="take-message">{message.text}</div>}
      <ExportBar take={exportable} cutoutId={cutoutId} meshId={meshId} bindings={session.expressionBindings} />
    </div>
  );
}
