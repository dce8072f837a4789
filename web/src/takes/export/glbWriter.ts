/**
 * A minimal glTF 2.0 binary (GLB) writer: one buffer, tightly packed 4-byte-aligned buffer views,
 * accessors with the min/max the spec requires for positions and animation inputs. The caller
 * builds the JSON's nodes, meshes, materials and animations with the indices this returns.
 * Spec: the Khronos glTF 2.0 specification (GLB container: section 4.4).
 */

export const FLOAT = 5126;
export const UNSIGNED_SHORT = 5123;
export const UNSIGNED_INT = 5125;
const ARRAY_BUFFER = 34962;
const ELEMENT_ARRAY_BUFFER = 34963;

export type AccessorType = 'SCALAR' | 'VEC2' | 'VEC3' | 'VEC4' | 'MAT4';
const COMPONENTS: Record<AccessorType, number> = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 };

export type GltfJson = Record<string, unknown> & {
  asset: { version: '2.0'; generator: string };
};

interface AccessorOptions {
  /** Write per-component min/max (required for POSITION and animation inputs). */
  readonly minMax?: boolean;
  /** Vertex attributes and indices get a bufferView target; animation data does not. */
  readonly target?: 'vertex' | 'index';
}

export class GlbBuilder {
  readonly json: GltfJson;
  private readonly chunks: Uint8Array[] = [];
  private byteLength = 0;
  private readonly bufferViews: Record<string, unknown>[] = [];
  private readonly accessors: Record<string, unknown>[] = [];

  constructor(generator: string) {
    this.json = { asset: { version: '2.0', generator } };
  }

  /** Add an accessor over a copy of `data`; returns its index. */
  accessor(data: Float32Array | Uint16Array | Uint32Array, type: AccessorType, options: AccessorOptions = {}): number {
    const n = COMPONENTS[type];
    if (data.length % n !== 0) throw new Error(`accessor data of ${data.length} values is not a whole number of ${type}`);
    const componentType = data instanceof Float32Array ? FLOAT : data instanceof Uint16Array ? UNSIGNED_SHORT : UNSIGNED_INT;
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    const view: Record<string, unknown> = { buffer: 0, byteOffset: this.byteLength, byteLength: bytes.length };
    if (options.target) view.target = options.target === 'index' ? ELEMENT_ARRAY_BUFFER : ARRAY_BUFFER;
    this.chunks.push(bytes.slice());
    this.byteLength += bytes.length;
    const pad = (4 - (this.byteLength % 4)) % 4;
    if (pad) {
      this.chunks.push(new Uint8Array(pad));
      this.byteLength += pad;
    }
    this.bufferViews.push(view);
    const acc: Record<string, unknown> = { bufferView: this.bufferViews.length - 1, componentType, count: data.length / n, type };
    if (options.minMax) {
      const min = new Array<number>(n).fill(Infinity);
      const max = new Array<number>(n).fill(-Infinity);
      for (let i = 0; i < data.length; i++) {
        const c = i % n;
        if (data[i] < min[c]) min[c] = data[i];
        if (data[i] > max[c]) max[c] = data[i];
      }
      // Math.fround: min/max must equal the stored float32 values exactly.
      acc.min = min.map((v) => (Number.isFinite(v) ? Math.fround(v) : 0));
      acc.max = max.map((v) => (Number.isFinite(v) ? Math.fround(v) : 0));
    }
    this.accessors.push(acc);
    return this.accessors.length - 1;
  }

  /** The GLB file: header, JSON chunk (space-padded), BIN chunk (zero-padded). */
  finish(): ArrayBuffer {
    const json: Record<string, unknown> = { ...this.json, buffers: [{ byteLength: this.byteLength }], bufferViews: this.bufferViews, accessors: this.accessors };
    let text = JSON.stringify(json);
    text += ' '.repeat((4 - (new TextEncoder().encode(text).length % 4)) % 4);
    const jsonBytes = new TextEncoder().encode(text);
    const total = 12 + 8 + jsonBytes.length + 8 + this.byteLength;
    const out = new Uint8Array(total);
    const dv = new DataView(out.buffer);
    dv.setUint32(0, 0x46546c67, true); // "glTF"
    dv.setUint32(4, 2, true);
    dv.setUint32(8, total, true);
    dv.setUint32(12, jsonBytes.length, true);
    dv.setUint32(16, 0x4e4f534a, true); // "JSON"
    out.set(jsonBytes, 20);
    let o = 20 + jsonBytes.length;
    dv.setUint32(o, this.byteLength, true);
    dv.setUint32(o + 4, 0x004e4942, true); // "BIN\0"
    o += 8;
    for (const c of this.chunks) {
      out.set(c, o);
      o += c.length;
    }
    return out.buffer;
  }
}

/** Quaternion [x, y, z, w] of an Euler rotation applied in YXZ order (three.js's formula). */
export function quaternionYXZ(x: number, y: number, z: number, out: Float32Array, offset: number): void {
  const c1 = Math.cos(x / 2), c2 = Math.cos(y / 2), c3 = Math.cos(z / 2);
  const s1 = Math.sin(x / 2), s2 = Math.sin(y / 2), s3 = Math.sin(z / 2);
  out[offset] = s1 * c2 * c3 + c1 * s2 * s3;
  out[offset + 1] = c1 * s2 * c3 - s1 * c2 * s3;
  out[offset + 2] = c1 * c2 * s3 - s1 * s2 * c3;
  out[offset + 3] = c1 * c2 * c3 + s1 * s2 * s3;
}

/** sRGB 0xRRGGBB → linear RGBA factors (glTF colour factors are linear). */
export function linearColor(hex: number, alpha = 1): [number, number, number, number] {
  const lin = (c: number) => {
    const v = c / 255;
    return v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4;
  };
  return [lin((hex >> 16) & 255), lin((hex >> 8) & 255), lin(hex & 255), alpha];
}
