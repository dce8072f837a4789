/** The app's list of retarget packs is the one models/characters/SHA256SUMS describes, and every listed character has its pack. */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { CHARACTER_PACK_FILES, RETARGET_CHARACTERS } from './characterPacks';
import { STYLISED_DESIGNS } from '../characters/mesh/stylised/stylisedCharacter';

const DIR = path.resolve(import.meta.dirname, '../../../models/characters');
const sums = Object.fromEntries(
  readFileSync(path.join(DIR, 'SHA256SUMS'), 'utf8')
    .trim()
    .split('\n')
    .map((l) => l.split(/ {2}/).reverse()),
);

describe('models/characters', () => {
  it('has the sha256 the app lists for each pack file (regenerate both with python -m training.characters.ship)', () => {
    for (const [file, sha] of Object.entries(CHARACTER_PACK_FILES)) expect(sums[file], file).toBe(sha);
  });

  it('has a pack, made for its current controls, for every retargetable character', () => {
    for (const id of RETARGET_CHARACTERS) {
      expect(CHARACTER_PACK_FILES).toHaveProperty([`${id}.pack.json`]);
      const meta = JSON.parse(readFileSync(path.join(DIR, `${id}.pack.json`), 'utf8'));
      const design = STYLISED_DESIGNS.find((d) => d.rig.id === id)!;
      expect(meta.controlNames).toEqual(design.rig.controlNames);
    }
  });
});
