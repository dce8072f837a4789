// @vitest-environment node
import { describe, expect, it } from 'vitest';
import { PNG } from 'pngjs';
import { crc32, ZipWriter } from './zip';

interface Entry {
  name: string;
  data: Uint8Array;
  crc: number;
}

/** A small reader: walks the central directory (as unzip does) and checks each local header. */
function readZip(bytes: Uint8Array): Entry[] {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const endAt = bytes.length - 22;
  expect(dv.getUint32(endAt, true)).toBe(0x06054b50);
  const count = dv.getUint16(endAt + 10, true);
  let p = dv.getUint32(endAt + 16, true);
  const out: Entry[] = [];
  for (let i = 0; i < count; i++) {
    expect(dv.getUint32(p, true)).toBe(0x02014b50);
    const method = dv.getUint16(p + 10, true);
    expect(method).toBe(0);
    const crc = dv.getUint32(p + 16, true);
    const size = dv.getUint32(p + 24, true);
    const nameLen = dv.getUint16(p + 28, true);
    const extraLen = dv.getUint16(p + 30, true);
    const commentLen = dv.getUint16(p + 32, true);
    const local = dv.getUint32(p + 42, true);
    const name = new TextDecoder().decode(bytes.subarray(p + 46, p + 46 + nameLen));
    expect(dv.getUint32(local, true)).toBe(0x04034b50);
    const lNameLen = dv.getUint16(local + 26, true);
    const lExtra = dv.getUint16(local + 28, true);
    const start = local + 30 + lNameLen + lExtra;
    out.push({ name, data: bytes.slice(start, start + size), crc });
    p += 46 + nameLen + extraLen + commentLen;
  }
  return out;
}

function png(width: number, height: number, shade: number): Uint8Array {
  const img = new PNG({ width, height });
  img.data.fill(shade);
  return new Uint8Array(PNG.sync.write(img));
}

describe('ZipWriter', () => {
  it('crc32 matches the standard check value', () => {
    expect(crc32(new TextEncoder().encode('123456789'))).toBe(0xcbf43926);
  });

  it('stores PNG frames that unzip intact, with valid signatures and CRCs', async () => {
    const zip = new ZipWriter(new Date(2026, 0, 2, 3, 4, 6));
    const frames = [png(4, 3, 10), png(4, 3, 200), png(4, 3, 90)];
    frames.forEach((f, i) => zip.add(`take/frame_${String(i).padStart(5, '0')}.png`, f));
    const bytes = new Uint8Array(await zip.finish().arrayBuffer());
    const entries = readZip(bytes);
    expect(entries.map((e) => e.name)).toEqual(['take/frame_00000.png', 'take/frame_00001.png', 'take/frame_00002.png']);
    entries.forEach((e, i) => {
      expect(Array.from(e.data.subarray(0, 8))).toEqual([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
      expect(e.crc).toBe(crc32(e.data));
      expect(e.data).toEqual(frames[i]);
      const decoded = PNG.sync.read(Buffer.from(e.data));
      expect([decoded.width, decoded.height, decoded.data[0]]).toEqual([4, 3, [10, 200, 90][i]]);
    });
  });

  it('an empty archive is still a valid ZIP', async () => {
    const bytes = new Uint8Array(await new ZipWriter().finish().arrayBuffer());
    expect(bytes.length).toBe(22);
    expect(readZip(bytes)).toEqual([]);
  });
});
