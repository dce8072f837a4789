/// <reference lib="webworker" />
/**
 * The face-model worker: the landmark model (or the expression encoder) and the decoder for the
 * semantic face run here, off the main thread, which keeps drawing (host.ts has the handler). The
 * client keeps at most one live frame in flight, so nothing queues up behind a slow frame.
 */
import { createFaceModelHost } from './host';
import type { ToFaceModelWorker } from './protocol';

declare const self: DedicatedWorkerGlobalScope;

const handle = createFaceModelHost((m, transfer = []) => self.postMessage(m, transfer));
self.onmessage = (ev: MessageEvent<ToFaceModelWorker>) => handle(ev.data);
