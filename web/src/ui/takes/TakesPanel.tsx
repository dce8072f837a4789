/**
 * Takes: record (O), rehearse (H) and stop a performance; the list of stored takes (open, rename,
 * delete, export JSON, import); and the editor of the open take. Recording keeps running while
 * the page's other panels are used; the server holds every take (web/src/takes/api.ts).
 */
import { useCallback, useEffect, useMemo, useRef, useState } from 'react';
import type { SessionPort } from '../../session/port';
import type { Take } from '../../takes/format';
import { LiveTakeRecorder, type RecorderStatus } from '../../takes/liveRecorder';
import { takesApi, type TakeSummary } from '../../takes/api';
import { parseTake } from '../../takes/validate';
import { TakeEditor } from './TakeEditor';
import { formatTime } from './timelineGeometry';
import { isTypingTarget } from '../keyboard';
import { errorFrom } from '../../api/client';
import { apiFetch } from '../../api/session';

interface Props {
  session: SessionPort;
  cutoutId: string;
  meshId: string;
}

export function TakesPanel({ session, cutoutId, meshId }: Props) {
  const recorder = useMemo(() => new LiveTakeRecorder(session), [session]);
  const [status, setStatus] = useState<RecorderStatus>(recorder.status);
  const [takes, setTakes] = useState<TakeSummary[] | null>(null);
  const [open, setOpen] = useState<Take | null>(null);
  const [name, setName] = useState('');
  const [keepVideo, setKeepVideo] = useState(false);
  const [message, setMessage] = useState<{ text: string; error: boolean } | null>(null);
  const [renaming, setRenaming] = useState<{ id: number; name: string } | null>(null);
  const importInput = useRef<HTMLInputElement>(null);
  const elapsedEl = useRef<HTMLSpanElement>(null);

  const fail = useCallback((err: unknown) => setMessage({ text: err instanceof Error ? err.message : String(err), error: true }), []);
  const refresh = useCallback(() => takesApi.list().then(setTakes, fail), [fail]);
  useEffect(() => {
    void refresh();
  }, [refresh]);

  useEffect(() => {
    recorder.onChange = setStatus;
    // The running clock is drawn without React state.
    const t = setInterval(() => {
      const s = recorder.status;
      if (elapsedEl.current && (s.mode === 'recording' || s.mode === 'rehearsing')) {
        elapsedEl.current.textContent = `${formatTime(s.elapsedMs)} · ${s.frames} frames`;
        elapsedEl.current.dataset.frames = String(s.frames);
      }
    }, 100);
    return () => {
      clearInterval(t);
      void recorder.stop().catch(() => {});
    };
  }, [recorder]);

  const nextName = () => name.trim() || `Take ${(takes?.length ?? 0) + 1}`;

  const start = async (rehearse: boolean) => {
    setMessage(null);
    if (open) setOpen(null); // recording shows the live performer on the characters
    try {
      await recorder.start({ name: nextName(), character: { kind: 'cutout', id: cutoutId }, rehearse, keepVideo });
    } catch (err) {
      fail(err);
    }
  };
  const stop = async () => {
    try {
      const take = await recorder.stop();
      if (take) {
        setName('');
        setMessage({ text: `Saved “${take.name}”: ${take.frames.length} frames, ${formatTime(take.durationMs)}.`, error: false });
        await refresh();
        setOpen(take);
      }
    } catch (err) {
      fail(err);
      await refresh();
    }
  };
  const toggleRecord = () => (status.mode === 'recording' ? void stop() : status.mode === 'idle' ? void start(false) : undefined);
  const toggleRehearse = () => (status.mode === 'rehearsing' ? void stop() : status.mode === 'idle' ? void start(true) : undefined);

  // O records / stops, H rehearses / stops (ignored while typing).
  useEffect(() => {
    const onKey = (e: KeyboardEvent) => {
      if (isTypingTarget(e.target)) return;
      if (e.ctrlKey || e.metaKey || e.altKey) return;
      if (e.key === 'o' || e.key === 'O') toggleRecord();
      else if (e.key === 'h' || e.key === 'H') toggleRehearse();
      else return;
      e.preventDefault();
    };
    window.addEventListener('keydown', onKey);
    return () => window.removeEventListener('keydown', onKey);
  });

  const openTake = async (id: number, keepMessage = false) => {
    if (!keepMessage) setMessage(null);
    try {
      setOpen(await takesApi.get(id));
    } catch (err) {
      fail(err);
    }
  };
  // Fetched first, so a take the server cannot export says why instead of saving an error page.
  const downloadJson = async (t: TakeSummary) => {
    setMessage(null);
    try {
      const res = await apiFetch(takesApi.exportUrl(t.id));
      if (!res.ok) throw await errorFrom(res, `Exporting “${t.name}”`);
      const url = URL.createObjectURL(await res.blob());
      const a = document.createElement('a');
      a.href = url;
      a.download = `${t.name.replace(/[^\w.-]+/g, '-') || 'take'}.mimic-take.json`;
      a.click();
      setTimeout(() => URL.revokeObjectURL(url), 10_000);
    } catch (err) {
      fail(err);
    }
  };
  const remove = async (t: TakeSummary) => {
    if (!window.confirm(`Delete the take “${t.name}”? This cannot be undone.`)) return;
    try {
      await takesApi.remove(t.id);
      if (open?.id === t.id) setOpen(null);
      await refresh();
    } catch (err) {
      fail(err);
    }
  };
  const rename = async () => {
    if (!renaming) return;
    const r = renaming;
    setRenaming(null);
    try {
      await takesApi.update(r.id, { name: r.name });
      if (open?.id === r.id) setOpen({ ...open, name: r.name });
      await refresh();
    } catch (err) {
      fail(err);
    }
  };
  const importFile = async (file: File) => {
    setMessage(null);
    try {
      // Checked here first, so a bad file gets its message without a round trip.
      const text = await file.text();
      parseTake(text);
      const summary = await takesApi.importTake(text);
      await refresh();
      setMessage({ text: `Imported “${summary.name}” (${summary.frameCount} frames).`, error: false });
      await openTake(summary.id, true);
    } catch (err) {
      setMessage({ text: `${file.name}: ${err instanceof Error ? err.message : String(err)}`, error: true });
    }
  };

  const busy = status.mode !== 'idle';
  return (
    <section className="takes" data-testid="takes-panel" data-mode={status.mode} data-count={takes?.length ?? ''}>
      <header className="takes-head">
        <h2>Takes</h2>
        <input placeholder={nextName()} value={name} onChange={(e) => setName(e.target.value)} disabled={busy} maxLength={120} aria-label="Name of the next take" data-testid="take-name" />
        {status.mode === 'recording' ? (
          <button className="rec on" onClick={() => void stop()} data-testid="take-stop">■ Stop <kbd>O</kbd></button>
        ) : (
          <button className="rec" onClick={() => void start(false)} disabled={busy} data-testid="take-record" title="Record a take (O)">● Record <kbd>O</kbd></button>
        )}
        {status.mode === 'rehearsing' ? (
          <button onClick={() => void stop()} data-testid="take-stop-rehearsal">■ Stop rehearsal <kbd>H</kbd></button>
        ) : (
          <button onClick={() => void start(true)} disabled={busy} data-testid="take-rehearse" title="Run through without recording (H)">Rehearse <kbd>H</kbd></button>
        )}
        <label className="muted">
          <input type="checkbox" checked={keepVideo} onChange={(e) => setKeepVideo(e.target.checked)} disabled={busy} /> keep source video
        </label>
        {(status.mode === 'recording' || status.mode === 'rehearsing') && (
          <span className={`take-clock ${status.mode}`} data-testid="take-clock">
            {status.mode === 'recording' ? '● REC ' : 'rehearsal '}
            <span ref={elapsedEl} />
          </span>
        )}
        {status.mode === 'saving' && <span className="muted">saving…</span>}
        {status.uploadError && <span className="warn" data-testid="take-upload-error">upload retrying: {status.uploadError}</span>}
        <span className="grow" />
        <button onClick={() => importInput.current?.click()} data-testid="take-import">Import…</button>
        <input
          ref={importInput}
          type="file"
          accept=".json,application/json"
          hidden
          data-testid="take-import-input"
          onChange={(e) => {
            const f = e.target.files?.[0];
            if (f) void importFile(f);
            e.target.value = '';
          }}
        />
      </header>
      {message && <div className={`expr-message ${message.error ? 'error' : ''}`} data-testid="takes-message">{message.text}</div>}
      <ul className="take-list" data-testid="take-list">
        {takes?.length === 0 && <li className="muted">No takes yet: press Record (O) and perform.</li>}
        {takes?.map((t) => (
          <li key={t.id} className={open?.id === t.id ? 'selected' : ''} data-testid={`take-row-${t.id}`} data-name={t.name} data-frames={t.frameCount} data-status={t.status}>
            {renaming !== null && renaming.id === t.id ? (
              <input
                autoFocus
                value={renaming.name}
                maxLength={120}
                onChange={(e) => setRenaming({ id: t.id, name: e.target.value })}
                onKeyDown={(e) => {
                  if (e.key === 'Enter') void rename();
                  else if (e.key === 'Escape') setRenaming(null);
                }}
                onBlur={() => void rename()}
                aria-label="New name"
                data-testid="take-rename-input"
              />
            ) : (
              <button className="take-open" onClick={() => void openTake(t.id)} data-testid={`take-open-${t.id}`} disabled={busy}>
                {t.name}
              </button>
            )}
            <span className="muted">
              {formatTime(t.durationMs)} · {t.frameCount} frames{t.status !== 'ready' ? ` · ${t.status}` : ''}{t.hasVideo ? ' · video' : ''}
            </span>
            <span className="grow" />
            <button onClick={() => setRenaming({ id: t.id, name: t.name })} title="Rename" data-testid={`take-rename-${t.id}`}>Rename</button>
            <button onClick={() => void downloadJson(t)} title="Download the take as JSON (imports back)" data-testid={`take-json-${t.id}`}>JSON</button>
            <button onClick={() => void remove(t)} title="Delete" data-testid={`take-delete-${t.id}`}>Delete</button>
          </li>
        ))}
      </ul>
      {open && (
        <TakeEditor
          key={open.id ?? 'unsaved'}
          take={open}
          session={session}
          cutoutId={cutoutId}
          meshId={meshId}
          onClose={() => setOpen(null)}
          // The editor keeps its own track; the list only shows that the take changed.
          onSaved={() => void refresh()}
        />
      )}
    </section>
  );
}
