/**
 * A store-only ZIP writer (no compression: PNGs are already deflated). Entries are added one at
 * a time and kept as Blob parts, so a 1800-frame sequence never sits in one big buffer.
 * Format: PKWARE APPNOTE 6.3 — local header + data per entry, then the central directory and the
 * end record. No ZIP64: the archive must stay under 4 GiB and 65535 entries (checked).
 */

const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();

/** CRC-32 (IEEE 802.3, as ZIP and PNG use it), continued from `crc` when given. */
export function crc32(data: Uint8Array, crc = 0): number {
  let c = ~crc >>> 0;
  for (let i = 0; i < data.length; i++) c = CRC_TABLE[(c ^ data[i]) & 0xff] ^ (c >>> 8);
  return ~c >>> 0;
}

interface CentralEntry {
  readonly name: Uint8Array;
  readonly crc: number;
  readonly size: number;
  readonly offset: number;
}

const MAX_U32 = 0xffffffff;

/** DOS date/time fields for `d` (local time, 2 s resolution). */
function dosDateTime(d: Date): { time: number; date: number } {
  const year = Math.max(1980, d.getFullYear());
  return {
    time: (d.getHours() << 11) | (d.getMinutes() << 5) | (d.getSeconds() >> 1),
    date: ((year - 1980) << 9) | ((d.getMonth() + 1) << 5) | d.getDate(),
  };
}

export class ZipWriter {
  private readonly parts: BlobPart[] = [];
  private readonly entries: CentralEntry[] = [];
  private offset = 0;
  private readonly stamp: { time: number; date: number };

  constructor(modified: Date = new Date()) {
    this.stamp = dosDateTime(modified);
  }

  get entryCount(): number {
    return this.entries.length;
  }

  /** Add a file (stored). `name` uses "/" for folders; it is written as UTF-8. */
  add(name: string, data: Uint8Array): void {
    if (this.entries.length >= 0xffff) throw new Error('too many files for a ZIP without ZIP64 (65535 at most)');
    if (this.offset + data.length + 30 + name.length > MAX_U32) throw new Error('the ZIP would exceed 4 GiB: export fewer frames or a smaller size');
    const nameBytes = new TextEncoder().encode(name);
    const crc = crc32(data);
    const h = new DataView(new ArrayBuffer(30));
    h.setUint32(0, 0x04034b50, true);
    h.setUint16(4, 20, true); // version needed: 2.0
    h.setUint16(6, 0x0800, true); // UTF-8 names
    h.setUint16(8, 0, true); // stored
    h.setUint16(10, this.stamp.time, true);
    h.setUint16(12, this.stamp.date, true);
    h.setUint32(14, crc, true);
    h.setUint32(18, data.length, true);
    h.setUint32(22, data.length, true);
    h.setUint16(26, nameBytes.length, true);
    h.setUint16(28, 0, true);
    this.parts.push(h.buffer, nameBytes as BlobPart, data as BlobPart);
    this.entries.push({ name: nameBytes, crc, size: data.length, offset: this.offset });
    this.offset += 30 + nameBytes.length + data.length;
  }

  /** The archive. The writer can still be read again, not added to. */
  finish(): Blob {
    const dirParts: BlobPart[] = [];
    let dirSize = 0;
    for (const e of this.entries) {
      const c = new DataView(new ArrayBuffer(46));
      c.setUint32(0, 0x02014b50, true);
      c.setUint16(4, 20, true); // made by 2.0
      c.setUint16(6, 20, true);
      c.setUint16(8, 0x0800, true);
      c.setUint16(10, 0, true);
      c.setUint16(12, this.stamp.time, true);
      c.setUint16(14, this.stamp.date, true);
      c.setUint32(16, e.crc, true);
      c.setUint32(20, e.size, true);
      c.setUint32(24, e.size, true);
      c.setUint16(28, e.name.length, true);
      // extra, comment, disk, internal attrs, external attrs stay 0
      c.setUint32(42, e.offset, true);
      dirParts.push(c.buffer, e.name as BlobPart);
      dirSize += 46 + e.name.length;
    }
    const end = new DataView(new ArrayBuffer(22));
    end.setUint32(0, 0x06054b50, true);
    end.setUint16(8, this.entries.length, true);
    end.setUint16(10, this.entries.length, true);
    end.setUint32(12, dirSize, true);
    end.setUint32(16, this.offset, true);
    return new Blob([...this.parts, ...dirParts, end.buffer], { type: 'application/zip' });
  }
}
