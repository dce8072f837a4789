import { describe, expect, it } from 'vitest';
import {
  EMPTY_SELECTION,
  PAGE_SIZE,
  classCounts,
  classEntries,
  clickSelect,
  createReview,
  isDirty,
  labelOf,
  markSaved,
  pageCount,
  pageOf,
  redo,
  relabel,
  relabelsDocument,
  undo,
  type ReviewEntry,
} from './reviewModel';

const ENTRIES: ReviewEntry[] = [
  { entry: 0, packLabel: 'joy', packSource: 'construction' },
  { entry: 1, packLabel: 'anger', packSource: 'construction' },
  { entry: 7, packLabel: 'joy', packSource: 'network' },
  { entry: 5, packLabel: 'fear', packSource: 'network' },
  { entry: 9, packLabel: 'sadness', packSource: 'user' },
];

describe('review model', () => {
  it('shows the pack labels, with stored relabels over them marked user', () => {
    const s = createReview(ENTRIES, { 5: 'surprise', 3000: 'joy', x: 'joy', 6: 'happy' });
    expect(s.entries.map((e) => e.entry)).toEqual([0, 1, 5, 7, 9]);
    expect(labelOf(s, 0)).toEqual({ label: 'joy', source: 'construction' });
    expect(labelOf(s, 5)).toEqual({ label: 'surprise', source: 'user' });
    expect(classEntries(s, 'joy')).toEqual([0, 7]);
    expect(classEntries(s, 'joy', 'network')).toEqual([7]);
    expect(classCounts(s).joy).toEqual({ all: 2, construction: 1, network: 1, user: 0 });
    expect(classCounts(s).surprise.user).toBe(1);
    // A relabel of an entry the pack leaves out is kept for the save; malformed ones are dropped.
    expect(relabelsDocument(s)).toEqual({ 5: 'surprise', 3000: 'joy' });
    expect(isDirty(s)).toBe(false);
  });

  it('relabels, undoes and redoes as single steps', () => {
    let s = createReview(ENTRIES);
    s = relabel(s, [7, 0], 'sadness');
    expect(classEntries(s, 'sadness')).toEqual([0, 7, 9]);
    expect(labelOf(s, 7)).toEqual({ label: 'sadness', source: 'user' });
    expect(isDirty(s)).toBe(true);
    s = relabel(s, [1], 'fear');
    s = undo(s);
    expect(labelOf(s, 1).label).toBe('anger');
    s = undo(s);
    expect(labelOf(s, 7)).toEqual({ label: 'joy', source: 'network' });
    expect(labelOf(s, 0)).toEqual({ label: 'joy', source: 'construction' });
    expect(isDirty(s)).toBe(false);
    expect(undo(s)).toBe(s);
    s = redo(s);
    expect(classEntries(s, 'sadness')).toEqual([0, 7, 9]);
    s = redo(s);
    expect(labelOf(s, 1).label).toBe('fear');
    expect(redo(s)).toBe(s);
  });

  it('a new relabel clears redo; relabelling to the current label is no step', () => {
    let s = relabel(createReview(ENTRIES), [7], 'fear');
    s = undo(s);
    s = relabel(s, [5], 'joy');
    expect(s.redo).toHaveLength(0);
    expect(relabel(s, [0], 'joy')).toBe(s);
    expect(relabel(s, [42], 'joy')).toBe(s);
  });

  it("setting an entry back to the pack's own label drops the relabel", () => {
    let s = createReview(ENTRIES, { 7: 'anger' });
    s = relabel(s, [7], 'joy');
    expect(labelOf(s, 7)).toEqual({ label: 'joy', source: 'network' });
    expect(relabelsDocument(s)).toEqual({});
    // The pack's "user" label came from a relabel: going back to it stays a relabel.
    s = relabel(relabel(s, [9], 'joy'), [9], 'sadness');
    expect(relabelsDocument(s)).toEqual({ 9: 'sadness' });
  });

  it('knows what is saved', () => {
    let s = relabel(createReview(ENTRIES), [7], 'sadness');
    s = markSaved(s, relabelsDocument(s));
    expect(isDirty(s)).toBe(false);
    expect(isDirty(undo(s))).toBe(true);
  });

  it('pages a tab', () => {
    const items = Array.from({ length: 2 * PAGE_SIZE + 3 }, (_, i) => i);
    expect(pageCount(items.length)).toBe(3);
    expect(pageCount(0)).toBe(1);
    expect(pageOf(items, 2)).toEqual([80, 81, 82]);
    expect(pageOf(items, 9)).toEqual([80, 81, 82]);
    expect(pageOf([], 0)).toEqual([]);
  });

  it('selects by click, toggle and range', () => {
    const order = [2, 4, 6, 8, 10];
    let sel = clickSelect(EMPTY_SELECTION, order, 4);
    expect([...sel.entries]).toEqual([4]);
    sel = clickSelect(sel, order, 8, { range: true });
    expect([...sel.entries].sort((a, b) => a - b)).toEqual([4, 6, 8]);
    sel = clickSelect(sel, order, 2, { range: true });
    expect([...sel.entries].sort((a, b) => a - b)).toEqual([2, 4]);
    sel = clickSelect(sel, order, 10, { toggle: true });
    expect([...sel.entries].sort((a, b) => a - b)).toEqual([2, 4, 10]);
    sel = clickSelect(sel, order, 10, { toggle: true });
    expect([...sel.entries].sort((a, b) => a - b)).toEqual([2, 4]);
    // A shift-click with no anchor in this tab selects the one tile.
    expect([...clickSelect({ entries: new Set([99]), anchor: 99 }, order, 6, { range: true }).entries]).toEqual([6]);
  });
});
