/**
 * Reading a WebGL2 canvas back without blocking the page. Drawing a WebGL canvas into a 2D canvas
 * (or createImageBitmap of it) waits, on the main thread, for the GPU to finish the frame — 20 ms
 * for Mochi and far more for the face mesh with a software rasteriser, every frame. Instead the
 * pixels are copied into a pixel-pack buffer right after the render (same task: the drawing
 * buffer is still there), a fence is polled between event-loop turns, and only then read.
 *
 * The character's own context is used (getContext returns the one three.js made); the only state
 * touched is the PIXEL_PACK_BUFFER binding, restored to null as three.js expects.
 */

export class GlReadback {
  private readonly buffer: WebGLBuffer;
  private readonly bytes: Uint8Array;
  private readonly image: ImageData;
  private readonly scratch: OffscreenCanvas | HTMLCanvasElement;
  private readonly scratchCtx: OffscreenCanvasRenderingContext2D | CanvasRenderingContext2D;
  readonly widthPx: number;
  readonly heightPx: number;

  private constructor(private readonly gl: WebGL2RenderingContext) {
    this.widthPx = gl.drawingBufferWidth;
    this.heightPx = gl.drawingBufferHeight;
    this.bytes = new Uint8Array(this.widthPx * this.heightPx * 4);
    this.image = new ImageData(this.widthPx, this.heightPx);
    this.buffer = gl.createBuffer()!;
    gl.bindBuffer(gl.PIXEL_PACK_BUFFER, this.buffer);
    gl.bufferData(gl.PIXEL_PACK_BUFFER, this.bytes.byteLength, gl.STREAM_READ);
    gl.bindBuffer(gl.PIXEL_PACK_BUFFER, null);
    if (typeof OffscreenCanvas !== 'undefined') this.scratch = new OffscreenCanvas(this.widthPx, this.heightPx);
    else {
      this.scratch = document.createElement('canvas');
      this.scratch.width = this.widthPx;
      this.scratch.height = this.heightPx;
    }
    this.scratchCtx = this.scratch.getContext('2d') as OffscreenCanvasRenderingContext2D | CanvasRenderingContext2D;
  }

  /** A reader for `canvas`'s WebGL2 context, or null when it has none (then draw the canvas directly). */
  static for(canvas: HTMLCanvasElement): GlReadback | null {
    const gl = canvas.getContext('webgl2');
    if (!gl || gl.isContextLost()) return null;
    return new GlReadback(gl);
  }

  /**
   * Queue the copy of the frame just rendered (call in the same task as the render) and resolve
   * with a canvas holding it (unpremultiplied, top row first) once the GPU is done. `wait` runs
   * each poll through the caller's pacing (the event loop turns in between).
   */
  async read(wait: (p: Promise<void>) => Promise<void>): Promise<OffscreenCanvas | HTMLCanvasElement> {
    const gl = this.gl;
    const w = this.widthPx;
    const h = this.heightPx;
    gl.bindBuffer(gl.PIXEL_PACK_BUFFER, this.buffer);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, 0);
    gl.bindBuffer(gl.PIXEL_PACK_BUFFER, null);
    const fence = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0)!;
    gl.flush();
    try {
      for (let polls = 0; ; polls++) {
        const s = gl.clientWaitSync(fence, 0, 0);
        if (s === gl.ALREADY_SIGNALED || s === gl.CONDITION_SATISFIED) break;
        if (s === gl.WAIT_FAILED || gl.isContextLost()) throw new Error('the 3D view lost its WebGL context during the export: try again');
        // setTimeout, not a microtask: the GPU process needs real time; 2 ms keeps latency low.
        await wait(new Promise((r) => setTimeout(r, polls < 4 ? 0 : 2)));
      }
    } finally {
      gl.deleteSync(fence);
    }
    gl.bindBuffer(gl.PIXEL_PACK_BUFFER, this.buffer);
    gl.getBufferSubData(gl.PIXEL_PACK_BUFFER, 0, this.bytes);
    gl.bindBuffer(gl.PIXEL_PACK_BUFFER, null);
    // GL rows run bottom-up and the canvas is premultiplied (three.js's default): flip and divide.
    const src = this.bytes;
    const dst = this.image.data;
    const row = w * 4;
    for (let y = 0; y < h; y++) {
      let s = (h - 1 - y) * row;
      let d = y * row;
      for (let x = 0; x < w; x++, s += 4, d += 4) {
        const a = src[s + 3];
        if (a === 255 || a === 0) {
          dst[d] = src[s];
          dst[d + 1] = src[s + 1];
          dst[d + 2] = src[s + 2];
        } else {
          const k = 255 / a;
          dst[d] = src[s] * k;
          dst[d + 1] = src[s + 1] * k;
          dst[d + 2] = src[s + 2] * k;
        }
        dst[d + 3] = a;
      }
    }
    this.scratchCtx.putImageData(this.image, 0, 0);
    return this.scratch;
  }

  dispose(): void {
    if (!this.gl.isContextLost()) this.gl.deleteBuffer(this.buffer);
  }
}
