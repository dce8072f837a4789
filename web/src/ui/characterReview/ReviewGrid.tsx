/**
 * Review a stylised character's expression database by class and relabel what the character
 * network got wrong (issue 13 item 3). The pack (rig/retargetPack.ts) gives every entry's label and
 * where it comes from; the plan regenerates each entry's pose for its thumbnail; the user's
 * relabels are stored by the server and read by the next `python -m training.characters.ship`.
 *
 * `data-state` on the dialog says what a test may wait on: loading, error, rendering (thumbnails
 * of the visible page pending) or ready.
 */
import { useCallback, useEffect, useMemo, useState, type MouseEvent } from 'react';
import { api } from '../../api/client';
import { isTypingTarget } from '../keyboard';
import { loadReviewData, type ReviewData } from './reviewData';
import {
  EMPTY_SELECTION, REVIEW_CLASSES, classCounts, classEntries, clickSelect, createReview, isDirty, labelOf, markSaved,
  pageCount, pageOf, redo, relabel, relabelsDocument, undo, PAGE_SIZE, type Label, type ReviewState, type Selection, type SourceFilter,
} from './reviewModel';
import { ReviewTiles, type TileInfo } from './ReviewTiles';
import { Thumbnails } from './thumbnails';
import './review.css';

const TRAIN_COMMAND = 'python -m training.characters.ship';
const HELP =
  'Click a tile to select it, Shift+click for a range, Ctrl+click to add one · 1–7 (or the buttons) relabel the selection · ' +
  'Ctrl+Z undo · Ctrl+Shift+Z redo · Ctrl+A select the page · ←/→ page · Ctrl+S save · Esc clear the selection, then close';
const FILTERS: readonly SourceFilter[] = ['all', 'construction', 'network', 'user'];
const title = (l: string) => l[0].toUpperCase() + l.slice(1);

type Load = { kind: 'loading' } | { kind: 'error'; message: string } | { kind: 'ready'; data: ReviewData };
type Save = { kind: 'idle' | 'saving' } | { kind: 'saved' | 'error'; message: string };

interface Props {
  character: string;
  onClose: () => void;
}

export function ReviewGrid({ character, onClose }: Props) {
  const [load, setLoad] = useState<Load>({ kind: 'loading' });
  const [review, setReview] = useState<ReviewState | null>(null);
  const [tab, setTab] = useState<Label>('anger');
  const [filter, setFilter] = useState<SourceFilter>('all');
  const [page, setPage] = useState(0);
  const [selection, setSelection] = useState<Selection>(EMPTY_SELECTION);
  const [save, setSave] = useState<Save>({ kind: 'idle' });
  const [note, setNote] = useState<string | null>(null);
  const [action, setAction] = useState<string | null>(null);
  const [thumbs, setThumbs] = useState<Thumbnails | null>(null);
  const [thumbError, setThumbError] = useState<string | null>(null);
  const [, setTick] = useState(0);
  const [closeArmed, setCloseArmed] = useState(false);

  useEffect(() => {
    let gone = false;
    setLoad({ kind: 'loading' });
    loadReviewData(character, import.meta.env.BASE_URL).then(
      (data) => {
        if (gone) return;
        setReview(createReview(data.entries, 'relabels' in data.stored ? data.stored.relabels : {}));
        setNote('note' in data.stored ? data.stored.note : null);
        setLoad({ kind: 'ready', data });
      },
      (err: unknown) => !gone && setLoad({ kind: 'error', message: err instanceof Error ? err.message : String(err) }),
    );
    return () => {
      gone = true;
    };
  }, [character]);

  const data = load.kind === 'ready' ? load.data : null;
  const storedError = data && 'error' in data.stored ? data.stored.error : null;
  const editable = !!review && !storedError;

  // One renderer for the grid's life; closing frees its WebGL context and every bitmap.
  useEffect(() => {
    if (!data) return;
    const t = new Thumbnails(data.design);
    setThumbs(t);
    return () => {
      setThumbs(null);
      t.dispose();
    };
  }, [data]);

  const counts = useMemo(() => (review ? classCounts(review) : null), [review]);
  const list = useMemo(() => (review ? classEntries(review, tab, filter) : []), [review, tab, filter]);
  const pages = pageCount(list.length);
  const shownPage = Math.min(page, pages - 1);
  const visible = useMemo(() => pageOf(list, shownPage), [list, shownPage]);
  const visibleKey = visible.join(',');

  useEffect(() => {
    if (!thumbs || !data || thumbError) return;
    let cancelled = false;
    thumbs.render(visible.map((e) => data.plans[e]), () => cancelled, () => setTick((t) => t + 1)).catch((err: unknown) => {
      if (!cancelled) setThumbError(`thumbnails cannot be drawn (${err instanceof Error ? err.message : String(err)}); labels can still be reviewed by entry number`);
    });
    return () => {
      cancelled = true;
    };
    // visibleKey stands for `visible`: a new array with the same entries needs no new render.
    // eslint-disable-next-line react-hooks/exhaustive-deps
  }, [thumbs, data, thumbError, visibleKey]);

  /** Undo / redo: the "saved" line no longer describes what the grid shows. */
  const step = useCallback((fn: (r: ReviewState) => ReviewState) => {
    if (!editable) return;
    setReview((r) => (r ? fn(r) : r));
    setSave((s) => (s.kind === 'saved' ? { kind: 'idle' } : s));
  }, [editable]);

  const doRelabel = useCallback((label: Label) => {
    if (!editable || !selection.entries.size) return;
    const n = selection.entries.size;
    setReview((r) => (r ? relabel(r, selection.entries, label) : r));
    setSelection(EMPTY_SELECTION);
    setSave({ kind: 'idle' });
    setAction(`Relabelled ${n} entr${n === 1 ? 'y' : 'ies'} as ${label} (Ctrl+Z undoes).`);
  }, [editable, selection]);

  const doSave = useCallback(async () => {
    if (!review || !data || !editable || save.kind === 'saving') return;
    setSave({ kind: 'saving' });
    try {
      const doc = await api.putCharacterLabels(character, { database: data.database, relabels: relabelsDocument(review) });
      setReview((r) => (r ? markSaved(r, doc.relabels) : r));
      const n = Object.keys(doc.relabels).length;
      setNote(null);
      setAction(null);
      setSave({ kind: 'saved', message: `Saved ${n} relabel${n === 1 ? '' : 's'}, used by the next training: ${TRAIN_COMMAND}` });
    } catch (err) {
      setSave({ kind: 'error', message: err instanceof Error ? err.message : String(err) });
    }
  }, [review, data, editable, save.kind, character]);

  const dirty = !!review && isDirty(review);
  const close = useCallback(() => {
    if (dirty && !closeArmed) {
      setCloseArmed(true);
      return;
    }
    onClose();
  }, [dirty, closeArmed, onClose]);

  const onTile = useCallback((entry: number, e: MouseEvent) => {
    setSelection((s) => clickSelect(s, list, entry, { range: e.shiftKey, toggle: e.ctrlKey || e.metaKey }));
  }, [list]);

  // A dialog: while it is open its keys are the page's only ones (the live page's shortcuts wait).
  useEffect(() => {
    const onKey = (e: KeyboardEvent) => {
      if (isTypingTarget(e.target)) return;
      e.stopPropagation();
      const mod = e.ctrlKey || e.metaKey;
      const k = e.key.toLowerCase();
      if (mod && k === 'z' && e.shiftKey) step(redo);
      else if (mod && k === 'z') step(undo);
      else if (mod && k === 'y') step(redo);
      else if (mod && k === 's') void doSave();
      else if (mod && k === 'a') setSelection({ entries: new Set(visible), anchor: visible[0] ?? null });
      else if (!mod && !e.altKey && /^[1-7]$/.test(e.key)) doRelabel(REVIEW_CLASSES[Number(e.key) - 1]);
      else if (e.key === 'ArrowLeft' || e.key === 'PageUp') setPage(Math.max(0, shownPage - 1));
      else if (e.key === 'ArrowRight' || e.key === 'PageDown') setPage(Math.min(pages - 1, shownPage + 1));
      else if (e.key === 'Escape') {
        if (selection.entries.size) setSelection(EMPTY_SELECTION);
        else close();
      } else return;
      e.preventDefault();
    };
    window.addEventListener('keydown', onKey, true);
    return () => window.removeEventListener('keydown', onKey, true);
  });

  // After any change, Close asks again before discarding.
  useEffect(() => setCloseArmed(false), [review]);

  const tiles: TileInfo[] = data && review
    ? visible.map((entry) => ({ entry, ...labelOf(review, entry), plan: data.plans[entry], thumb: thumbs?.get(entry) }))
    : [];
  const state = load.kind !== 'ready' ? load.kind : thumbError || tiles.every((t) => t.thumb) ? 'ready' : 'rendering';
  const name = data?.displayName ?? character;

  return (
    <div className="review-backdrop" role="dialog" aria-modal="true" aria-label={`Review ${name}'s expression database`}
      data-testid="review-grid" data-state={state} data-character={character} data-dirty={dirty} data-save={save.kind}>
      <div className="review-panel">
        <header>
          <h2>{name}: expression database</h2>
          <span className="review-meta">
            {data && `${data.entries.length} entries with labels (database seed ${data.database.seed}, ${data.database.count} entries, plan version ${data.database.planVersion})`}
          </span>
          <button onClick={close} data-testid="review-close">{closeArmed ? 'Discard unsaved relabels' : 'Close'}</button>
        </header>
        {load.kind === 'loading' && <p className="review-help">Loading {name}'s retarget pack…</p>}
        {load.kind === 'error' && <p className="review-error" data-testid="review-error" role="alert">{load.message}</p>}
        {storedError && <p className="review-error" data-testid="review-error" role="alert">{storedError}. The labels below are the pack's; relabelling is off until the stored relabels can be read (reopen the grid).</p>}
        {closeArmed && <p className="review-note">Unsaved relabels: Save keeps them; Close again discards them.</p>}
        {note && <p className="review-note" data-testid="review-note">{note}</p>}
        {action && save.kind !== 'saved' && <p className="review-help" data-testid="review-action">{action}</p>}
        {save.kind === 'saved' && <p className="review-saved" data-testid="review-saved">{save.message}</p>}
        {save.kind === 'error' && <p className="review-error" data-testid="review-error" role="alert">{save.message}</p>}
        {thumbError && <p className="review-note">{thumbError}</p>}
        {review && counts && (
          <>
            <nav className="review-tabs" role="tablist">
              {REVIEW_CLASSES.map((l, i) => (
                <button key={l} role="tab" aria-selected={l === tab} data-testid={`review-tab-${l}`} data-count={counts[l].all}
                  onClick={() => { setTab(l); setPage(0); setSelection(EMPTY_SELECTION); }}>
                  <kbd>{i + 1}</kbd> {title(l)}<span className="count">{counts[l].all}</span>
                </button>
              ))}
            </nav>
            <div className="review-toolbar">
              <label>
                Show{' '}
                <select value={filter} data-testid="review-filter" aria-label="Show entries labelled by"
                  onChange={(e) => { setFilter(e.target.value as SourceFilter); setPage(0); setSelection(EMPTY_SELECTION); e.target.blur(); }}>
                  {FILTERS.map((f) => <option key={f} value={f}>{f === 'all' ? 'all' : `${f} only`} ({counts[tab][f]})</option>)}
                </select>
              </label>
              <span>Relabel {selection.entries.size || 'selected'} as</span>
              {REVIEW_CLASSES.map((l, i) => (
                <button key={l} disabled={!editable || !selection.entries.size} onClick={() => doRelabel(l)} data-testid={`review-relabel-${l}`}>
                  <kbd>{i + 1}</kbd> {l}
                </button>
              ))}
              <button disabled={!editable || !review.undo.length} onClick={() => step(undo)} data-testid="review-undo">Undo</button>
              <button disabled={!editable || !review.redo.length} onClick={() => step(redo)} data-testid="review-redo">Redo</button>
            </div>
            <div className="review-toolbar">
              <button disabled={shownPage === 0} onClick={() => setPage(shownPage - 1)} aria-label="Previous page">←</button>
              <span data-testid="review-page">page {shownPage + 1} of {pages} ({list.length} entries, {PAGE_SIZE} a page)</span>
              <button disabled={shownPage >= pages - 1} onClick={() => setPage(shownPage + 1)} aria-label="Next page">→</button>
              <span className="spacer" />
              <button disabled={!editable || !dirty || save.kind === 'saving'} onClick={() => void doSave()} data-testid="review-save">
                {save.kind === 'saving' ? 'Saving…' : 'Save relabels'}
              </button>
            </div>
            <p className="review-help" data-testid="review-help">{HELP}</p>
            <ReviewTiles tiles={tiles} selected={selection.entries} onClick={onTile} empty={`No ${filter === 'all' ? '' : `${filter}-labelled `}${tab} entries.`} />
          </>
        )}
      </div>
    </div>
  );
}
