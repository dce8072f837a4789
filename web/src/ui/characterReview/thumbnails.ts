/**
 * Thumbnails of database entries, rendered on demand with the database's own renderer
 * (DatabaseRenderer: the entry's controls, head, gaze and camera) into one offscreen WebGL canvas
 * and kept as ImageBitmaps, so flipping back to a page does not render it again. One WebGL context
 * for the whole grid (browsers cap live contexts); dispose() frees it and every bitmap.
 */
import type { DatabaseEntryPlan } from '../../characters/database/plan';
import { DatabaseRenderer } from '../../characters/mesh/stylised/databaseRenderer';
import type { StylisedDesign } from '../../characters/mesh/stylised/design';
import { prepareHeadData } from '../../characters/mesh/stylised/stylisedGeometry';
import { nextTask } from '../../characters/mesh/meshStage';

/** Render size, px: the tile shows it at about this size, so no detail is wasted. */
export const THUMB_PX = 128;
/** Bitmaps kept (~64 KB each): a few pages of every tab. */
const CACHE_LIMIT = 800;

export class Thumbnails {
  private renderer: DatabaseRenderer | null = null;
  private setup: Promise<DatabaseRenderer> | null = null;
  private readonly cache = new Map<number, ImageBitmap>();
  private disposed = false;
  /** Runs one after another: two loops must not share the renderer between its render and the copy. */
  private running: Promise<void> = Promise.resolve();

  constructor(private readonly design: StylisedDesign) {}

  get(entry: number): ImageBitmap | undefined {
    return this.cache.get(entry);
  }

  private ready(): Promise<DatabaseRenderer> {
    this.setup ??= prepareHeadData(this.design, nextTask).then((data) => {
      if (this.disposed) throw new Error('closed');
      // Throws without WebGL; the grid then shows tiles without pictures.
      this.renderer = new DatabaseRenderer(this.design, data, THUMB_PX);
      return this.renderer;
    });
    return this.setup;
  }

  /**
   * Render the entries not yet cached, one task each so the page stays responsive; `onTile` after
   * each. Stops early when `cancelled()` turns true (the user moved to another page).
   */
  render(plans: readonly DatabaseEntryPlan[], cancelled: () => boolean, onTile: (entry: number) => void): Promise<void> {
    const run = this.running.then(() => this.loop(plans, cancelled, onTile));
    this.running = run.catch(() => {});
    return run;
  }

  private async loop(plans: readonly DatabaseEntryPlan[], cancelled: () => boolean, onTile: (entry: number) => void): Promise<void> {
    const todo = plans.filter((p) => !this.cache.has(p.index));
    if (!todo.length || cancelled()) return;
    const r = await this.ready();
    for (const plan of todo) {
      if (cancelled() || this.disposed) return;
      if (this.cache.has(plan.index)) continue;
      r.render(plan);
      const bitmap = await createImageBitmap(r.canvas);
      if (this.disposed) {
        bitmap.close();
        return;
      }
      this.remember(plan.index, bitmap);
      onTile(plan.index);
      await nextTask();
    }
  }

  private remember(entry: number, bitmap: ImageBitmap): void {
    this.cache.set(entry, bitmap);
    // Oldest first: a Map iterates in insertion order.
    for (const [k, b] of this.cache) {
      if (this.cache.size <= CACHE_LIMIT) break;
      b.close();
      this.cache.delete(k);
    }
  }

  dispose(): void {
    this.disposed = true;
    for (const b of this.cache.values()) b.close();
    this.cache.clear();
    this.renderer?.dispose();
    this.renderer = null;
  }
}
