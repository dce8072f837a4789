// @vitest-environment node
import { describe, expect, it } from 'vitest';
import { WebmMuxer } from './webmMuxer';

interface Node {
  id: number;
  /** Offset of the element itself (its id). */
  at: number;
  start: number; // offset of the element's data
  size: number;
  children?: Node[];
}

const MASTER = new Set([0x1a45dfa3, 0x18538067, 0x114d9b74, 0x4dbb, 0x1549a966, 0x1654ae6b, 0xae, 0xe0, 0x1f43b675, 0xa0, 0x75a1, 0xa6, 0x1c53bb6b, 0xbb, 0xb7]);

/** A small EBML reader: ids, sizes and nesting, as a player's demuxer walks them. */
function readVint(b: Uint8Array, p: number, keepMarker: boolean): [number, number] {
  const first = b[p];
  let w = 1;
  while (w <= 8 && !(first & (0x80 >> (w - 1)))) w++;
  let v = keepMarker ? first : first & ((0x80 >> (w - 1)) - 1);
  for (let i = 1; i < w; i++) v = v * 256 + b[p + i];
  return [v, w];
}

function parse(b: Uint8Array, start: number, end: number): Node[] {
  const out: Node[] = [];
  let p = start;
  while (p < end) {
    const [id, iw] = readVint(b, p, true);
    const [size, sw] = readVint(b, p + iw, false);
    const node: Node = { id, at: p, start: p + iw + sw, size };
    if (MASTER.has(id)) node.children = parse(b, node.start, node.start + size);
    out.push(node);
    p = node.start + size;
  }
  expect(p).toBe(end);
  return out;
}

const find = (nodes: Node[] | undefined, id: number) => nodes?.filter((n) => n.id === id) ?? [];
const uintOf = (b: Uint8Array, n: Node) => Array.from(b.subarray(n.start, n.start + n.size)).reduce((a, x) => a * 256 + x, 0);

describe('WebmMuxer', () => {
  it('writes a well-formed WebM: duration, size, one block per frame, cues that point at clusters', async () => {
    const m = new WebmMuxer({ codecId: 'V_VP9', widthPx: 320, heightPx: 240, fps: 30, alpha: false });
    for (let k = 0; k < 150; k++) m.addFrame(new Uint8Array(50 + (k % 7)).fill(k), (k * 1000) / 30, k % 60 === 0);
    const bytes = new Uint8Array(await m.finish(5000).arrayBuffer());
    const top = parse(bytes, 0, bytes.length);
    expect(top.map((n) => n.id)).toEqual([0x1a45dfa3, 0x18538067]);
    const seg = top[1].children!;
    const info = find(seg, 0x1549a966)[0];
    const dur = find(info.children, 0x4489)[0];
    expect(new DataView(bytes.buffer, dur.start, 8).getFloat64(0)).toBe(5000);
    const video = find(find(find(seg, 0x1654ae6b)[0].children, 0xae)[0].children, 0xe0)[0];
    expect(uintOf(bytes, find(video.children, 0xb0)[0])).toBe(320);
    expect(uintOf(bytes, find(video.children, 0xba)[0])).toBe(240);
    const clusters = find(seg, 0x1f43b675);
    expect(clusters).toHaveLength(3); // a key frame every 60 frames
    const blocks = clusters.flatMap((c) => find(c.children, 0xa3));
    expect(blocks).toHaveLength(150);
    expect(bytes[blocks[0].start + 3] & 0x80).toBe(0x80); // key frame flag
    expect(bytes[blocks[1].start + 3] & 0x80).toBe(0);
    const cues = find(find(seg, 0x1c53bb6b)[0].children, 0xbb);
    const segData = top[1].start;
    expect(cues.map((c) => segData + uintOf(bytes, find(find(c.children, 0xb7)[0].children, 0xf1)[0]))).toEqual(clusters.map((c) => c.at));
    // SeekHead entries point at Info, Tracks and Cues.
    const seeks = find(find(seg, 0x114d9b74)[0].children, 0x4dbb);
    const targets = seeks.map((s) => segData + uintOf(bytes, find(s.children, 0x53ac)[0]));
    const idAt = (p: number) => readVint(bytes, p, true)[0];
    expect(targets.map(idAt)).toEqual([0x1549a966, 0x1654ae6b, 0x1c53bb6b]);
  });

  it('carries alpha as BlockAdditions and refuses frames out of order', async () => {
    const m = new WebmMuxer({ codecId: 'V_VP8', widthPx: 16, heightPx: 16, fps: 10, alpha: true });
    m.addFrame(new Uint8Array([1, 2, 3]), 0, true, new Uint8Array([9, 9]));
    m.addFrame(new Uint8Array([4, 5]), 100, false, new Uint8Array([8]));
    expect(() => m.addFrame(new Uint8Array([1]), 50, false)).toThrow('WebM frames must come in time order');
    const bytes = new Uint8Array(await m.finish(200).arrayBuffer());
    const seg = parse(bytes, 0, bytes.length)[1].children!;
    const groups = find(find(seg, 0x1f43b675)[0].children, 0xa0);
    expect(groups).toHaveLength(2);
    const additional = find(find(find(groups[0].children, 0x75a1)[0].children, 0xa6)[0].children, 0xa5)[0];
    expect(Array.from(bytes.subarray(additional.start, additional.start + additional.size))).toEqual([9, 9]);
    expect(find(groups[1].children, 0xfb)).toHaveLength(1); // non-key frame
    expect(() => new WebmMuxer({ codecId: 'V_VP8', widthPx: 16, heightPx: 16, fps: 10, alpha: false }).addFrame(new Uint8Array(1), 0, false)).toThrow('must start with a key frame');
  });
});
