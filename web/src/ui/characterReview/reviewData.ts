/**
 * What the review grid shows, gathered: the character's retarget pack (labels and their sources),
 * the database plan that reproduces each entry's pose for its thumbnail (planDatabase from the
 * pack's seed and count), and the user's stored relabels. The checks are pure and tested; only
 * loadReviewData fetches.
 */
import { api, type CharacterLabels } from '../../api/client';
import { CANONICAL_LABELS } from '../../classify/canonicalLabels';
import { DATABASE_VERSION, planDatabase, type DatabaseEntryPlan } from '../../characters/database/plan';
import type { StylisedDesign } from '../../characters/mesh/stylised/design';
import { STYLISED_DESIGNS } from '../../characters/mesh/stylised/stylisedCharacter';
import { LABEL_SOURCES, fetchRetargetPack, type RetargetPack } from '../../rig/retargetPack';
import type { Label, ReviewEntry } from './reviewModel';

export interface DatabaseRef {
  readonly seed: number;
  readonly count: number;
  readonly planVersion: number;
}

export interface ReviewData {
  readonly character: string;
  readonly displayName: string;
  readonly design: StylisedDesign;
  readonly database: DatabaseRef;
  readonly entries: readonly ReviewEntry[];
  /** Database entry → its plan (pose, head, gaze, camera): what a thumbnail renders. */
  readonly plans: readonly DatabaseEntryPlan[];
  /** The stored relabels that apply to this database, or why none could be read. */
  readonly stored: { readonly relabels: Readonly<Record<string, string>>; readonly note: string | null } | { readonly error: string };
}

const remake = (id: string) => `remake it: npm run characters:db -- --character ${id}, then python -m training.characters.ship and npm run setup`;

/** The pack's entries as the grid's model takes them. */
export function packEntries(pack: RetargetPack): ReviewEntry[] {
  return Array.from(pack.index, (entry, i) => ({
    entry,
    packLabel: CANONICAL_LABELS[pack.label[i]] as Label,
    packSource: LABEL_SOURCES[pack.labelSource[i]],
  }));
}

/**
 * Why the plan does not reproduce the pack's entries (null: it does). Checked by version and by
 * every entry's controls, so a thumbnail never shows another pose than the one its label names.
 */
export function planMismatch(pack: RetargetPack, plans: readonly DatabaseEntryPlan[], planVersion = DATABASE_VERSION): string | null {
  const db = pack.meta.database;
  const id = pack.meta.character;
  if (db.planVersion !== planVersion) return `the pack of ${id} was made by database plan version ${db.planVersion}; this app plans version ${planVersion}, so its thumbnails would not be the entries labelled: ${remake(id)}`;
  const n = pack.controlCount;
  let differ = 0;
  for (let i = 0; i < pack.count; i++) {
    const plan = plans[pack.index[i]];
    if (!plan) return `the pack of ${id} names entry ${pack.index[i]}, past its database's ${db.count} entries: ${remake(id)}`;
    for (let c = 0; c < n; c++) {
      if (Math.abs(plan.controls[c] * 255 - pack.controls[i * n + c]) > 1) {
        differ++;
        break;
      }
    }
  }
  return differ ? `the database plan no longer makes the poses of ${id}'s pack (${differ} of ${pack.count} entries differ): ${remake(id)}` : null;
}

/** The stored relabels that apply to `database`, and a note when the file names another database. */
export function storedFor(doc: Pick<CharacterLabels, 'database' | 'relabels'>, database: DatabaseRef): { relabels: Readonly<Record<string, string>>; note: string | null } {
  const d = doc.database;
  if (!d) return { relabels: {}, note: null };
  if (d.seed === database.seed && d.count === database.count && d.planVersion === database.planVersion) return { relabels: doc.relabels, note: null };
  const n = Object.keys(doc.relabels).length;
  return {
    relabels: {},
    note: `${n} stored relabel${n === 1 ? '' : 's'} name another database (seed ${d.seed}, ${d.count} entries, plan version ${d.planVersion}) than this pack's (seed ${database.seed}, ${database.count} entries, plan version ${database.planVersion}): they are not applied, and saving replaces them.`,
  };
}

/** Everything the grid needs for `character`; throws an Error whose message says what to do. */
export async function loadReviewData(character: string, baseUrl: string): Promise<ReviewData> {
  const design = STYLISED_DESIGNS.find((d) => d.rig.id === character);
  if (!design) throw new Error(`"${character}" is not a stylised mesh character; only Pip, Grumbold and Fennick have an expression database`);
  const name = design.rig.displayName;
  const pack = await fetchRetargetPack(baseUrl, character, design.rig.controlNames, name);
  const database = { seed: pack.meta.database.seed, count: pack.meta.database.count, planVersion: pack.meta.database.planVersion };
  const plans = planDatabase(design.rig, { seed: database.seed, count: database.count });
  const mismatch = planMismatch(pack, plans);
  if (mismatch) throw new Error(mismatch);
  let stored: ReviewData['stored'];
  try {
    stored = storedFor(await api.getCharacterLabels(character), database);
  } catch (err) {
    stored = { error: err instanceof Error ? err.message : String(err) };
  }
  return { character, displayName: name, design, database, entries: packEntries(pack), plans, stored };
}
