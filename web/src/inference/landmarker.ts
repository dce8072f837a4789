/**
 * MediaPipe FaceLandmarker behind the LandmarkSource seam. Runs inside the tracking worker.
 * tasks-vision is pinned to 0.10.35, which has no usage-logging code (1.x posts logs to a remote
 * endpoint); the page's CSP (connect-src 'self') would block such a request anyway.
 */
import { FaceLandmarker, FilesetResolver } from '@mediapipe/tasks-vision';
import type { LandmarkSource, RawFaces } from './pipeline';
import type { TrackerConfig } from './protocol';

/** Create a VIDEO-mode FaceLandmarker with an explicit delegate. */
export async function createMediaPipeLandmarker(config: TrackerConfig): Promise<LandmarkSource & { close(): void }> {
  // The ES-module build of the WASM loader: this code runs in a module worker (no importScripts).
  const fileset = await FilesetResolver.forVisionTasks(config.wasmBaseUrl, true);
  const response = await fetch(config.modelUrl);
  if (!response.ok) throw new Error(`the face model ${config.modelUrl} could not be loaded (HTTP ${response.status}); run npm run app to set it up`);
  const modelAssetBuffer = new Uint8Array(await response.arrayBuffer());
  const landmarker = await FaceLandmarker.createFromOptions(fileset, {
    baseOptions: { modelAssetBuffer, delegate: config.delegate },
    runningMode: 'VIDEO',
    numFaces: Math.max(1, config.maxFaces),
    outputFaceBlendshapes: true,
    outputFacialTransformationMatrixes: true,
  });
  return {
    detect(image, timestampMs): RawFaces {
      const r = landmarker.detectForVideo(image, timestampMs);
      return {
        landmarks: r.faceLandmarks.map((pts) => {
          const a = new Float32Array(pts.length * 3);
          pts.forEach((p, i) => {
            a[i * 3] = p.x;
            a[i * 3 + 1] = p.y;
            a[i * 3 + 2] = p.z;
          });
          return a;
        }),
        blendshapes: (r.faceBlendshapes ?? []).map((c) => {
          const a = new Float32Array(c.categories.length);
          for (const cat of c.categories) a[cat.index] = cat.score;
          return a;
        }),
        matrices: (r.facialTransformationMatrixes ?? []).map((m) => Float32Array.from(m.data)),
      };
    },
    close() {
      landmarker.close();
    },
  };
}
