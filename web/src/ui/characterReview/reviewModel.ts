/**
 * The review grid's state, pure: each pack entry's label as the pack has it (construction or the
 * character network's reading), the user's relabels over it, undo / redo, what is saved, and which
 * tiles are selected. No DOM, no three.js: ReviewGrid.tsx draws it, reviewModel.test.ts checks it.
 */
import type { LabelSource } from '../../rig/retargetPack';
import { CANONICAL_EXPRESSIONS, type CanonicalExpression } from '../../characters/types';

export type Label = CanonicalExpression;
/** Tab order, and what keys 1–7 relabel to. */
export const REVIEW_CLASSES: readonly Label[] = CANONICAL_EXPRESSIONS;
export const PAGE_SIZE = 40;

export interface ReviewEntry {
  /** The database entry (0-based line of entries.jsonl): what a relabel names. */
  readonly entry: number;
  readonly packLabel: Label;
  readonly packSource: LabelSource;
}

interface Change {
  readonly entry: number;
  readonly before: Label | null;
  readonly after: Label | null;
}
type Edit = readonly Change[];

export interface ReviewState {
  /** In entry order. */
  readonly entries: readonly ReviewEntry[];
  readonly byEntry: ReadonlyMap<number, ReviewEntry>;
  /** Entry → the user's label. Holds relabels of entries the pack leaves out too, so a save keeps them. */
  readonly relabels: ReadonlyMap<number, Label>;
  /** The relabels as the server last stored them. */
  readonly saved: ReadonlyMap<number, Label>;
  readonly undo: readonly Edit[];
  readonly redo: readonly Edit[];
}

const isLabel = (v: unknown): v is Label => (REVIEW_CLASSES as readonly unknown[]).includes(v);

/** The state for a pack's entries with the stored relabels (entry index as a string → label) over them. */
export function createReview(entries: readonly ReviewEntry[], stored: Readonly<Record<string, string>> = {}): ReviewState {
  const sorted = [...entries].sort((a, b) => a.entry - b.entry);
  const relabels = new Map<number, Label>();
  for (const [k, v] of Object.entries(stored)) if (/^\d+$/.test(k) && isLabel(v)) relabels.set(Number(k), v);
  return { entries: sorted, byEntry: new Map(sorted.map((e) => [e.entry, e])), relabels, saved: new Map(relabels), undo: [], redo: [] };
}

/** An entry's label and where it comes from, the user's relabel winning. */
export function labelOf(state: ReviewState, entry: number): { label: Label; source: LabelSource } {
  const user = state.relabels.get(entry);
  const e = state.byEntry.get(entry);
  if (user !== undefined) return { label: user, source: 'user' };
  if (!e) throw new Error(`entry ${entry} is not in the pack`);
  return { label: e.packLabel, source: e.packSource };
}

function apply(relabels: ReadonlyMap<number, Label>, edit: Edit, forward: boolean): Map<number, Label> {
  const out = new Map(relabels);
  for (const c of edit) {
    const v = forward ? c.after : c.before;
    if (v === null) out.delete(c.entry);
    else out.set(c.entry, v);
  }
  return out;
}

/**
 * Relabel `entries` as `label`, one undo step. Setting an entry back to the label the pack gave it
 * (by construction or the network) drops the relabel rather than storing one that changes nothing.
 */
export function relabel(state: ReviewState, entries: Iterable<number>, label: Label): ReviewState {
  const edit: Change[] = [];
  for (const entry of new Set(entries)) {
    const e = state.byEntry.get(entry);
    if (!e) continue;
    const before = state.relabels.get(entry) ?? null;
    const after = e.packLabel === label && e.packSource !== 'user' ? null : label;
    if (before !== after && labelOf(state, entry).label !== label) edit.push({ entry, before, after });
  }
  if (!edit.length) return state;
  return { ...state, relabels: apply(state.relabels, edit, true), undo: [...state.undo, edit], redo: [] };
}

export function undo(state: ReviewState): ReviewState {
  const edit = state.undo.at(-1);
  if (!edit) return state;
  return { ...state, relabels: apply(state.relabels, edit, false), undo: state.undo.slice(0, -1), redo: [...state.redo, edit] };
}

export function redo(state: ReviewState): ReviewState {
  const edit = state.redo.at(-1);
  if (!edit) return state;
  return { ...state, relabels: apply(state.relabels, edit, true), undo: [...state.undo, edit], redo: state.redo.slice(0, -1) };
}

export type SourceFilter = 'all' | LabelSource;

/** The entries a tab shows, in entry order. */
export function classEntries(state: ReviewState, label: Label, filter: SourceFilter = 'all'): number[] {
  const out: number[] = [];
  for (const e of state.entries) {
    const l = labelOf(state, e.entry);
    if (l.label === label && (filter === 'all' || l.source === filter)) out.push(e.entry);
  }
  return out;
}

/** Entries per class (and per source within it), for the tabs and the filter. */
export function classCounts(state: ReviewState): Record<Label, Record<SourceFilter, number>> {
  const out = Object.fromEntries(REVIEW_CLASSES.map((l) => [l, { all: 0, construction: 0, network: 0, user: 0 }])) as Record<Label, Record<SourceFilter, number>>;
  for (const e of state.entries) {
    const l = labelOf(state, e.entry);
    out[l.label].all++;
    out[l.label][l.source]++;
  }
  return out;
}

/** The relabels as the server stores them (entry index as a string → label), in entry order. */
export function relabelsDocument(state: ReviewState): Record<string, Label> {
  return Object.fromEntries([...state.relabels].sort((a, b) => a[0] - b[0]).map(([k, v]) => [String(k), v]));
}

/** True when the relabels differ from what the server last stored. */
export function isDirty(state: ReviewState): boolean {
  if (state.relabels.size !== state.saved.size) return true;
  for (const [k, v] of state.relabels) if (state.saved.get(k) !== v) return true;
  return false;
}

/** After a save: what the server now stores (undo still works; undoing makes the grid dirty again). */
export function markSaved(state: ReviewState, stored: Readonly<Record<string, string>>): ReviewState {
  const saved = new Map<number, Label>();
  for (const [k, v] of Object.entries(stored)) if (isLabel(v)) saved.set(Number(k), v);
  return { ...state, saved };
}

export function pageCount(n: number, size = PAGE_SIZE): number {
  return Math.max(1, Math.ceil(n / size));
}

export function pageOf<T>(items: readonly T[], page: number, size = PAGE_SIZE): T[] {
  const p = Math.min(Math.max(0, page), pageCount(items.length, size) - 1);
  return items.slice(p * size, (p + 1) * size);
}

export interface Selection {
  readonly entries: ReadonlySet<number>;
  /** Where a shift-click range starts. */
  readonly anchor: number | null;
}

export const EMPTY_SELECTION: Selection = { entries: new Set(), anchor: null };

/**
 * A click on `entry` among `order` (the tab's entries): plain selects it alone, toggle (Ctrl/Cmd)
 * adds or removes it, range (Shift) selects from the anchor to it.
 */
export function clickSelect(sel: Selection, order: readonly number[], entry: number, mods: { range?: boolean; toggle?: boolean } = {}): Selection {
  if (mods.range && sel.anchor !== null && order.includes(sel.anchor)) {
    const a = order.indexOf(sel.anchor);
    const b = order.indexOf(entry);
    const [lo, hi] = a < b ? [a, b] : [b, a];
    const entries = new Set(mods.toggle ? sel.entries : []);
    for (let i = lo; i <= hi; i++) entries.add(order[i]);
    return { entries, anchor: sel.anchor };
  }
  if (mods.toggle) {
    const entries = new Set(sel.entries);
    if (entries.has(entry)) entries.delete(entry);
    else entries.add(entry);
    return { entries, anchor: entry };
  }
  return { entries: new Set([entry]), anchor: entry };
}
