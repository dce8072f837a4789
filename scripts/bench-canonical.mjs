// `node scripts/bench-canonical.mjs [--runs 200]`: inference time of each canonical network in
// onnxruntime-web (the browser's wasm backend, one thread, run here in Node) on one crop, with the
// session options the app uses (canonical/canonicalStage.ts). Prints median / p95 ms per run and the
// per-frame cost when the app runs the network on every 4th frame. The browser's own numbers come
// from `npm run bench` (stage "canonical").
import fs from 'node:fs';
import path from 'node:path';
import * as ort from 'onnxruntime-web';

const ROOT = path.resolve(import.meta.dirname, '..');
const runs = Number(process.argv[process.argv.indexOf('--runs') + 1] || 200) || 200;
const EVERY = 4; // tracker.worker.ts CANONICAL_EVERY
ort.env.wasm.numThreads = 1;

const NETWORKS = [
  { name: 'face-expression (face-api)', file: 'models/canonical/face_expression.onnx', dims: [1, 112, 112, 3], outputs: ['probabilities', 'features'] },
  { name: 'fer (mini-Xception)', file: 'models/canonical/fer_mini_xception.onnx', dims: [1, 64, 64, 1], outputs: ['probabilities'] },
];
const q = (v, p) => [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.floor(p * v.length))];

console.log(`onnxruntime-web ${ort.env.versions?.web ?? ''} wasm, 1 thread, ${runs} runs each (after 10 warm-up runs)`);
for (const n of NETWORKS) {
  {
    const session = await ort.InferenceSession.create(new Uint8Array(fs.readFileSync(path.join(ROOT, n.file))), { executionProviders: ['wasm'], graphOptimizationLevel: 'all' });
    const size = n.dims.reduce((a, b) => a * b, 1);
    const x = new Float32Array(size).map((_, i) => (i * 37) % 256);
    const feed = { input: new ort.Tensor('float32', x, n.dims) };
    for (let i = 0; i < 10; i++) await session.run(feed, n.outputs);
    const ms = [];
    for (let i = 0; i < runs; i++) {
      const t0 = performance.now();
      await session.run(feed, n.outputs);
      ms.push(performance.now() - t0);
    }
    const med = q(ms, 0.5);
    console.log(`${n.name.padEnd(28)} median ${med.toFixed(2)} ms, p95 ${q(ms, 0.95).toFixed(2)} ms; every ${EVERY}th frame: ${(med / EVERY).toFixed(2)} ms per frame`);
    await session.release();
  }
}
