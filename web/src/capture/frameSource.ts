/**
 * One interface over the three inputs — webcam, video file, still image — so the rest of the
 * pipeline never knows which it is fed. A source calls `onFrame` once per new frame; the tracker
 * client decides whether to take it (one in flight) or drop it.
 */
import { CaptureError, openCamera, stopStream, type Resolution } from './camera';

export type SourceKind = 'camera' | 'video' | 'image';

export interface FrameSource {
  readonly kind: SourceKind;
  readonly label: string;
  /** The element shown in the preview (a <video> for camera and files, an <img> for stills). */
  readonly element: HTMLVideoElement | HTMLImageElement;
  readonly widthPx: number;
  readonly heightPx: number;
  start(onFrame: (image: ImageBitmapSource, sourceTimestampMs: number) => void): void;
  stop(): void;
}

type VideoFrameCallback = (now: number, meta: { mediaTime: number; presentedFrames: number }) => void;
type VideoWithRvfc = HTMLVideoElement & {
  requestVideoFrameCallback?: (cb: VideoFrameCallback) => number;
  cancelVideoFrameCallback?: (h: number) => void;
};

function videoSource(kind: 'camera' | 'video', label: string, video: VideoWithRvfc, cleanup: () => void): FrameSource {
  let handle = 0;
  let raf = 0;
  let running = false;
  let lastMediaTime = -1;
  return {
    kind,
    label,
    element: video,
    get widthPx() {
      return video.videoWidth;
    },
    get heightPx() {
      return video.videoHeight;
    },
    start(onFrame) {
      running = true;
      if (video.requestVideoFrameCallback) {
        const cb: VideoFrameCallback = (now, meta) => {
          if (!running) return;
          // Files: the frame's media time (reproducible); cameras: when it was presented.
          onFrame(video, kind === 'video' ? meta.mediaTime * 1000 : now);
          handle = video.requestVideoFrameCallback!(cb);
        };
        handle = video.requestVideoFrameCallback(cb);
      } else {
        // Fallback: poll on animation frames and skip repeats of the same media time.
        const tick = (now: number) => {
          if (!running) return;
          if (video.readyState >= 2 && video.currentTime !== lastMediaTime) {
            lastMediaTime = video.currentTime;
            onFrame(video, kind === 'video' ? video.currentTime * 1000 : now);
          }
          raf = requestAnimationFrame(tick);
        };
        raf = requestAnimationFrame(tick);
      }
    },
    stop() {
      running = false;
      video.cancelVideoFrameCallback?.(handle);
      cancelAnimationFrame(raf);
      cleanup();
    },
  };
}

function waitForMetadata(video: HTMLVideoElement, what: string): Promise<void> {
  return new Promise((resolve, reject) => {
    if (video.readyState >= 1 && video.videoWidth > 0) return resolve();
    video.onloadedmetadata = () => resolve();
    video.onerror = () =>
      reject(new CaptureError('unreadable-file', `${what} could not be decoded by this browser. Try an MP4 (H.264) or WebM file.`));
  });
}

export async function cameraSource(deviceId: string | null, resolution: Resolution, label = 'Camera'): Promise<FrameSource> {
  const stream = await openCamera(deviceId, resolution);
  const video = document.createElement('video');
  video.muted = true;
  video.playsInline = true;
  video.srcObject = stream;
  await waitForMetadata(video, 'The camera stream');
  await video.play();
  const track = stream.getVideoTracks()[0];
  return videoSource('camera', track?.label || label, video, () => {
    stopStream(stream);
    video.srcObject = null;
  });
}

export async function videoFileSource(file: Blob & { name?: string }): Promise<FrameSource> {
  const url = URL.createObjectURL(file);
  const video = document.createElement('video');
  video.muted = true;
  video.playsInline = true;
  video.loop = true;
  video.src = url;
  try {
    await waitForMetadata(video, `"${file.name ?? 'The video'}"`);
    await video.play();
  } catch (err) {
    URL.revokeObjectURL(url);
    throw err instanceof CaptureError ? err : new CaptureError('unreadable-file', `The video could not be played: ${String(err)}`);
  }
  return videoSource('video', file.name ?? 'Video file', video, () => {
    video.pause();
    URL.revokeObjectURL(url);
  });
}

/** A still image, offered repeatedly (15 fps) so tracking and smoothing settle on it. */
export async function imageFileSource(file: Blob & { name?: string }): Promise<FrameSource> {
  const url = URL.createObjectURL(file);
  const img = new Image();
  img.src = url;
  try {
    await img.decode();
  } catch {
    URL.revokeObjectURL(url);
    throw new CaptureError('unreadable-file', `"${file.name ?? 'The image'}" is not an image this browser can read. Use PNG, JPEG, WebP or BMP.`);
  }
  let timer = 0;
  return {
    kind: 'image',
    label: file.name ?? 'Image',
    element: img,
    widthPx: img.naturalWidth,
    heightPx: img.naturalHeight,
    start(onFrame) {
      let t = 0;
      timer = window.setInterval(() => {
        onFrame(img, (t += 1000 / 15));
      }, 1000 / 15);
    },
    stop() {
      clearInterval(timer);
      URL.revokeObjectURL(url);
    },
  };
}

/** Pick the source type for a dropped or chosen file, or explain why it cannot be used. */
export function sourceForFile(file: File): Promise<FrameSource> {
  if (file.type.startsWith('video/') || /\.(mp4|webm|mov|mkv|ogv|m4v)$/i.test(file.name)) return videoFileSource(file);
  if (file.type.startsWith('image/') || /\.(png|jpe?g|webp|bmp|gif|avif)$/i.test(file.name)) return imageFileSource(file);
  return Promise.reject(new CaptureError('unreadable-file', `"${file.name}" is neither a video nor an image. Drop an MP4/WebM video or a PNG/JPEG image.`));
}
