/** Webcam access with errors a person can act on. */

export type CaptureErrorKind = 'permission-denied' | 'no-camera' | 'camera-busy' | 'unsupported' | 'no-face-source' | 'unreadable-file' | 'other';

export class CaptureError extends Error {
  constructor(readonly kind: CaptureErrorKind, message: string) {
    super(message);
    this.name = 'CaptureError';
  }
}

export interface CameraInfo {
  readonly deviceId: string;
  readonly label: string;
}

export interface Resolution {
  readonly width: number;
  readonly height: number;
}

export const RESOLUTIONS: readonly Resolution[] = [
  { width: 640, height: 480 },
  { width: 1280, height: 720 },
  { width: 1920, height: 1080 },
];

/** Translate a getUserMedia failure into a kind and a message that says what to do. */
export function describeCameraError(err: unknown): CaptureError {
  const name = err instanceof DOMException || err instanceof Error ? err.name : '';
  switch (name) {
    case 'NotAllowedError':
    case 'SecurityError':
      return new CaptureError('permission-denied', 'Camera permission was denied. Allow the camera for this page in the browser\'s site settings, then press Start again — or open a video file instead.');
    case 'NotFoundError':
    case 'OverconstrainedError':
      return new CaptureError('no-camera', 'No camera was found. Connect a webcam and press Start, or drop a video file or image onto the page.');
    case 'NotReadableError':
    case 'AbortError':
      return new CaptureError('camera-busy', 'The camera is in use by another application or could not be started. Close other apps using it and try again.');
    default:
      return new CaptureError('other', `The camera could not be started: ${err instanceof Error ? err.message : String(err)}`);
  }
}

/** Cameras the browser reports (labels appear only after permission was granted once). */
export async function listCameras(): Promise<CameraInfo[]> {
  if (!navigator.mediaDevices?.enumerateDevices) return [];
  const devices = await navigator.mediaDevices.enumerateDevices();
  return devices
    .filter((d) => d.kind === 'videoinput')
    .map((d, i) => ({ deviceId: d.deviceId, label: d.label || `Camera ${i + 1}` }));
}

export async function openCamera(deviceId: string | null, resolution: Resolution): Promise<MediaStream> {
  if (!navigator.mediaDevices?.getUserMedia) {
    throw new CaptureError('unsupported', 'This browser does not offer camera access on this page (it needs a secure context such as http://127.0.0.1).');
  }
  try {
    return await navigator.mediaDevices.getUserMedia({
      audio: false,
      video: {
        ...(deviceId ? { deviceId: { exact: deviceId } } : {}),
        width: { ideal: resolution.width },
        height: { ideal: resolution.height },
      },
    });
  } catch (err) {
    throw describeCameraError(err);
  }
}

export function stopStream(stream: MediaStream | null) {
  stream?.getTracks().forEach((t) => t.stop());
}
