/**
 * A small undo/redo history of immutable states (the take editor keeps ExpressionTracks in it).
 * `push` records a new state and forgets what could be redone; the oldest states fall off past
 * the cap, so a long editing session keeps bounded memory.
 */

/** Default number of states kept (the current one included). */
export const DEFAULT_HISTORY_CAP = 100;

export class UndoHistory<T> {
  private past: T[] = [];
  private future: T[] = [];
  private present: T;
  readonly cap: number;

  /**
   * @param initial the state to start from (undo never goes before it, unless it fell off the cap).
   * @param cap states kept, the current one included; at least 1.
   */
  constructor(initial: T, cap = DEFAULT_HISTORY_CAP) {
    if (!(Number.isInteger(cap) && cap >= 1)) throw new RangeError(`history cap must be a whole number ≥ 1, not ${cap}`);
    this.present = initial;
    this.cap = cap;
  }

  /** The current state. */
  get current(): T {
    return this.present;
  }

  get canUndo(): boolean {
    return this.past.length > 0;
  }

  get canRedo(): boolean {
    return this.future.length > 0;
  }

  /** Make `state` current; the previous one can be undone, nothing can be redone any more. */
  push(state: T): T {
    this.past.push(this.present);
    if (this.past.length > this.cap - 1) this.past.splice(0, this.past.length - (this.cap - 1));
    this.present = state;
    this.future = [];
    return state;
  }

  /** Step back; returns the (new) current state, unchanged when there is nothing to undo. */
  undo(): T {
    if (this.past.length === 0) return this.present;
    this.future.push(this.present);
    this.present = this.past.pop() as T;
    return this.present;
  }

  /** Step forward again; returns the current state, unchanged when there is nothing to redo. */
  redo(): T {
    if (this.future.length === 0) return this.present;
    this.past.push(this.present);
    this.present = this.future.pop() as T;
    return this.present;
  }

  /** Forget everything and start again from `state` (e.g. another take was opened). */
  reset(state: T): void {
    this.past = [];
    this.future = [];
    this.present = state;
  }
}
