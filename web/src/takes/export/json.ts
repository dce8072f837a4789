/**
 * The take as its own JSON file (schema-versioned, imports back): byte for byte what
 * validate.ts's `serializeTake` writes — canonical key order, one frame per line — but written in
 * slices, because stringifying a 60 s take in one go blocks the page for a quarter of a second.
 * json.test.ts pins the equality with serializeTake.
 */
import type { Take } from '../format';
import { validateTake } from '../validate';
import { Pace } from './chunks';

export async function takeToJson(take: Take, pace: Pace = new Pace()): Promise<Blob> {
  // Validation is one pass (tens of ms for 60 s): what is written must import back.
  const t = validateTake(take) as unknown as Record<string, unknown>;
  const parts: string[] = ['{'];
  const keys = Object.keys(t); // validateTake returns the canonical key order
  for (let k = 0; k < keys.length; k++) {
    const key = keys[k];
    if (k > 0) parts.push(',\n');
    parts.push(`${JSON.stringify(key)}:`);
    if (key !== 'frames') {
      parts.push(JSON.stringify(t[key]));
      continue;
    }
    const frames = t.frames as Take['frames'];
    parts.push('[');
    for (let i = 0; i < frames.length; i++) {
      if (i > 0) parts.push(',\n');
      parts.push(JSON.stringify(frames[i]));
      if ((i & 7) === 7) await pace.step(i / frames.length);
    }
    parts.push(']');
  }
  parts.push('}\n');
  return new Blob(parts, { type: 'application/json' });
}
