/**
 * A small WebM (Matroska) muxer for one video track: EBML header, Segment with SeekHead, Info
 * (Duration written, so players know the length without scanning), Tracks, Clusters of
 * SimpleBlocks (BlockGroups with a BlockAdditional when the frame carries VP8/VP9 alpha), and
 * Cues (one per cluster) for seeking. Everything is kept as byte parts and assembled in finish(),
 * when every size is known. Spec: the Matroska element specification (EBML element ids and sizes).
 */

type Bytes = Uint8Array;

const ID = {
  EBML: 0x1a45dfa3, EBMLVersion: 0x4286, EBMLReadVersion: 0x42f7, EBMLMaxIDLength: 0x42f2, EBMLMaxSizeLength: 0x42f3,
  DocType: 0x4282, DocTypeVersion: 0x4287, DocTypeReadVersion: 0x4285,
  Segment: 0x18538067, SeekHead: 0x114d9b74, Seek: 0x4dbb, SeekID: 0x53ab, SeekPosition: 0x53ac,
  Info: 0x1549a966, TimestampScale: 0x2ad7b1, Duration: 0x4489, MuxingApp: 0x4d80, WritingApp: 0x5741,
  Tracks: 0x1654ae6b, TrackEntry: 0xae, TrackNumber: 0xd7, TrackUID: 0x73c5, TrackType: 0x83, FlagLacing: 0x9c,
  CodecID: 0x86, DefaultDuration: 0x23e383, Video: 0xe0, PixelWidth: 0xb0, PixelHeight: 0xba, AlphaMode: 0x53c0,
  Cluster: 0x1f43b675, Timestamp: 0xe7, SimpleBlock: 0xa3, BlockGroup: 0xa0, Block: 0xa1, ReferenceBlock: 0xfb,
  BlockAdditions: 0x75a1, BlockMore: 0xa6, BlockAddID: 0xee, BlockAdditional: 0xa5,
  Cues: 0x1c53bb6b, CuePoint: 0xbb, CueTime: 0xb3, CueTrackPositions: 0xb7, CueTrack: 0xf7, CueClusterPosition: 0xf1,
} as const; // prettier-ignore

function idBytes(id: number): Bytes {
  const out: number[] = [];
  for (let v = id; v > 0; v = Math.floor(v / 256)) out.unshift(v & 0xff);
  return Uint8Array.from(out);
}

/** EBML variable-size integer for an element size (8 bytes when `width` is 8, else the shortest). */
function vint(size: number, width?: number): Bytes {
  let w = width ?? 1;
  if (width === undefined) while (size >= 2 ** (7 * w) - 1 && w < 8) w++;
  const out = new Uint8Array(w);
  let v = size;
  for (let i = w - 1; i >= 0; i--) {
    out[i] = v % 256;
    v = Math.floor(v / 256);
  }
  out[0] |= 1 << (8 - w);
  return out;
}

function concat(parts: readonly Bytes[]): Bytes {
  let n = 0;
  for (const p of parts) n += p.length;
  const out = new Uint8Array(n);
  let o = 0;
  for (const p of parts) {
    out.set(p, o);
    o += p.length;
  }
  return out;
}

function el(id: number, ...children: Bytes[]): Bytes {
  const body = concat(children);
  return concat([idBytes(id), vint(body.length), body]);
}

function uint(id: number, value: number, width?: number): Bytes {
  const out: number[] = [];
  for (let v = value; v > 0; v = Math.floor(v / 256)) out.unshift(v & 0xff);
  while (out.length < (width ?? 1)) out.unshift(0);
  return el(id, Uint8Array.from(out));
}

function float(id: number, value: number): Bytes {
  const b = new Uint8Array(8);
  new DataView(b.buffer).setFloat64(0, value);
  return el(id, b);
}

function str(id: number, value: string): Bytes {
  return el(id, new TextEncoder().encode(value));
}

/** Block header: track 1, timestamp relative to the cluster (int16), flags. */
function blockHeader(relMs: number, flags: number): Bytes {
  const h = new Uint8Array(4);
  h[0] = 0x81;
  new DataView(h.buffer).setInt16(1, relMs);
  h[3] = flags;
  return h;
}

export interface WebmTrack {
  /** 'V_VP8' or 'V_VP9'. */
  readonly codecId: 'V_VP8' | 'V_VP9';
  readonly widthPx: number;
  readonly heightPx: number;
  readonly fps: number;
  /** Frames carry an alpha channel (BlockAdditional, AlphaMode 1). */
  readonly alpha: boolean;
}

interface ClusterRecord {
  readonly timestampMs: number;
  readonly bytes: Bytes;
}

/** Longest span one cluster may cover: block timestamps are int16 ms relative to the cluster. */
const MAX_CLUSTER_SPAN_MS = 30_000;

export class WebmMuxer {
  private readonly clusters: ClusterRecord[] = [];
  private current: { timestampMs: number; blocks: Bytes[] } | null = null;
  private lastMs = -Infinity;
  private frames = 0;

  constructor(private readonly track: WebmTrack) {}

  get frameCount(): number {
    return this.frames;
  }

  /** Add one encoded frame (timestamps in ms, increasing). A key frame starts a new cluster. */
  addFrame(data: Bytes, timestampMs: number, keyFrame: boolean, alpha: Bytes | null = null): void {
    const t = Math.round(timestampMs);
    if (t < this.lastMs) throw new Error(`WebM frames must come in time order (${t} ms after ${this.lastMs} ms)`);
    if (this.current === null && !keyFrame) throw new Error('a WebM video must start with a key frame');
    if (keyFrame || this.current === null || t - this.current.timestampMs > MAX_CLUSTER_SPAN_MS) {
      this.closeCluster();
      this.current = { timestampMs: t, blocks: [] };
    }
    const rel = t - this.current.timestampMs;
    if (alpha && this.track.alpha) {
      // Alpha needs BlockAdditions, which SimpleBlock cannot carry.
      const more = el(ID.BlockMore, uint(ID.BlockAddID, 1), el(ID.BlockAdditional, alpha));
      const parts = [el(ID.Block, blockHeader(rel, 0), data), el(ID.BlockAdditions, more)];
      // A ReferenceBlock (-1: the frame before) marks a non-key frame.
      if (!keyFrame) parts.push(el(ID.ReferenceBlock, Uint8Array.of(0xff)));
      this.current.blocks.push(el(ID.BlockGroup, ...parts));
    } else {
      this.current.blocks.push(el(ID.SimpleBlock, blockHeader(rel, keyFrame ? 0x80 : 0), data));
    }
    this.lastMs = t;
    this.frames++;
  }

  private closeCluster(): void {
    if (!this.current) return;
    this.clusters.push({ timestampMs: this.current.timestampMs, bytes: el(ID.Cluster, uint(ID.Timestamp, this.current.timestampMs), ...this.current.blocks) });
    this.current = null;
  }

  /** The WebM file. `durationMs` is the video's length (last frame's time + its duration). */
  finish(durationMs: number): Blob {
    this.closeCluster();
    const t = this.track;
    const header = el(
      ID.EBML,
      uint(ID.EBMLVersion, 1), uint(ID.EBMLReadVersion, 1), uint(ID.EBMLMaxIDLength, 4), uint(ID.EBMLMaxSizeLength, 8),
      str(ID.DocType, 'webm'), uint(ID.DocTypeVersion, 4), uint(ID.DocTypeReadVersion, 2),
    ); // prettier-ignore
    const info = el(ID.Info, uint(ID.TimestampScale, 1_000_000), float(ID.Duration, durationMs), str(ID.MuxingApp, 'Mimic'), str(ID.WritingApp, 'Mimic'));
    const video = [uint(ID.PixelWidth, t.widthPx), uint(ID.PixelHeight, t.heightPx)];
    if (t.alpha) video.push(uint(ID.AlphaMode, 1));
    const tracks = el(
      ID.Tracks,
      el(
        ID.TrackEntry,
        uint(ID.TrackNumber, 1), uint(ID.TrackUID, 1), uint(ID.TrackType, 1), uint(ID.FlagLacing, 0), str(ID.CodecID, t.codecId),
        uint(ID.DefaultDuration, Math.round(1e9 / t.fps)), el(ID.Video, ...video),
      ),
    ); // prettier-ignore

    // Positions are relative to the start of the Segment's data. The SeekHead uses fixed 8-byte
    // positions so its size does not depend on the values it holds.
    const seek = (id: number, pos: number) => el(ID.Seek, el(ID.SeekID, idBytes(id)), uint(ID.SeekPosition, pos, 8));
    const seekHeadSize = seek(ID.Info, 0).length * 3 + idBytes(ID.SeekHead).length + vint(seek(ID.Info, 0).length * 3).length;
    const infoPos = seekHeadSize;
    const tracksPos = infoPos + info.length;
    let pos = tracksPos + tracks.length;
    const cuePoints: Bytes[] = [];
    for (const c of this.clusters) {
      cuePoints.push(el(ID.CuePoint, uint(ID.CueTime, c.timestampMs), el(ID.CueTrackPositions, uint(ID.CueTrack, 1), uint(ID.CueClusterPosition, pos, 8))));
      pos += c.bytes.length;
    }
    const cuesPos = pos;
    const cues = el(ID.Cues, ...cuePoints);
    const seekHead = el(ID.SeekHead, seek(ID.Info, infoPos), seek(ID.Tracks, tracksPos), seek(ID.Cues, cuesPos));
    if (seekHead.length !== seekHeadSize) throw new Error('internal error: WebM SeekHead size changed');
    const segmentSize = cuesPos + cues.length;
    const segmentHead = concat([idBytes(ID.Segment), vint(segmentSize, 8)]);
    return new Blob([header, segmentHead, seekHead, info, tracks, ...this.clusters.map((c) => c.bytes), cues] as BlobPart[], { type: 'video/webm' });
  }
}
