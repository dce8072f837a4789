/**
 * A take as a PNG sequence in a ZIP: one PNG per output frame at the take's frame rate
 * (`<name>/<name>_00000.png`, …), with alpha when the background is transparent. PNG encoding is
 * the browser's (OffscreenCanvas.convertToBlob / canvas.toBlob); the ZIP stores them as they are.
 */
import type { Take } from '../format';
import { Pace } from './chunks';
import { FrameRenderer, outputFrameCount, type RenderOptions } from './render';
import { ZipWriter } from './zip';

function toPng(canvas: OffscreenCanvas | HTMLCanvasElement): Promise<Blob> {
  if ('convertToBlob' in canvas) return canvas.convertToBlob({ type: 'image/png' });
  return new Promise((resolve, reject) =>
    canvas.toBlob((b) => (b ? resolve(b) : reject(new Error('the browser could not encode a PNG frame'))), 'image/png'),
  );
}

/** The ZIP; `folder` names the folder inside it and the frame files' prefix. */
export async function takeToPngZip(take: Take, options: RenderOptions, folder: string, pace: Pace = new Pace()): Promise<{ blob: Blob; frames: number }> {
  const renderer = await FrameRenderer.create(take, options);
  try {
    const created = new Date(take.createdAt);
    const zip = new ZipWriter(Number.isNaN(created.getTime()) ? new Date() : created);
    const n = outputFrameCount(take);
    const digits = Math.max(5, String(n - 1).length);
    for (let k = 0; k < n; k++) {
      await renderer.render(k, pace);
      const buffer: ArrayBuffer = await pace.wait<ArrayBuffer>(toPng(renderer.canvas).then((b) => b.arrayBuffer()));
      const png = new Uint8Array(buffer);
      zip.add(`${folder}/${folder}_${String(k).padStart(digits, '0')}.png`, png);
      await pace.step(k / n);
    }
    return { blob: zip.finish(), frames: n };
  } finally {
    renderer.dispose();
  }
}
