/** UndoHistory: undo / redo in order, redo forgotten after a new edit, the oldest states fall off the cap. */
import { describe, expect, it } from 'vitest';
import { UndoHistory } from './history';

describe('UndoHistory', () => {
  it('undoes and redoes edits in order', () => {
    const h = new UndoHistory('a');
    expect(h.canUndo).toBe(false);
    h.push('b');
    h.push('c');
    expect(h.undo()).toBe('b');
    expect(h.undo()).toBe('a');
    expect(h.canUndo).toBe(false);
    expect(h.undo()).toBe('a'); // nothing left: unchanged
    expect(h.redo()).toBe('b');
    expect(h.redo()).toBe('c');
    expect(h.canRedo).toBe(false);
    expect(h.redo()).toBe('c');
  });

  it('forgets what could be redone once a new edit is made', () => {
    const h = new UndoHistory(1);
    h.push(2);
    h.undo();
    h.push(3);
    expect(h.canRedo).toBe(false);
    expect(h.current).toBe(3);
    expect(h.undo()).toBe(1);
  });

  it('keeps at most `cap` states', () => {
    const h = new UndoHistory(0, 3);
    for (let i = 1; i <= 10; i++) h.push(i);
    expect(h.undo()).toBe(9);
    expect(h.undo()).toBe(8);
    expect(h.canUndo).toBe(false);
    expect(() => new UndoHistory(0, 0)).toThrow(/cap/);
  });

  it('reset starts a fresh history', () => {
    const h = new UndoHistory('x');
    h.push('y');
    h.reset('z');
    expect([h.current, h.canUndo, h.canRedo]).toEqual(['z', false, false]);
  });
});
