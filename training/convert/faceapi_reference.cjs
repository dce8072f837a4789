// Reference outputs of face-api's own FaceExpressionNet, run by tfjs (pure JS cpu backend) in Node.
//
// Usage: node training/convert/faceapi_reference.cjs INPUTS.json > OUTPUTS.json
//   INPUTS.json: {"inputs": [{"name": str, "rgb_b64": base64 of 112*112*3 uint8 RGB, row-major}]}
//   stdout:      {"package": ..., "tfjs": ..., "backend": "cpu", "outputs": [{"name", "probabilities": [7]}]}
//
// Called by `python -m training.convert.faceapi_vectors`; nothing here downloads anything: the
// weights are read from node_modules/@vladmandic/face-api/model with face-api's own loader.
'use strict';

const fs = require('node:fs');
const path = require('node:path');
// face-api's Node build for platforms without the native tfjs-node binding: it requires
// @tensorflow/tfjs and @tensorflow/tfjs-backend-wasm; we select the plain JS cpu backend.
const faceapi = require('@vladmandic/face-api/dist/face-api.node-wasm.js');

const tf = faceapi.tf;
const SIZE = 112;

async function main() {
  const inputsPath = process.argv[2];
  if (!inputsPath) throw new Error('usage: node faceapi_reference.cjs INPUTS.json');
  await tf.setBackend('cpu');
  await tf.ready();
  const pkgDir = path.dirname(require.resolve('@vladmandic/face-api/package.json'));
  const pkg = JSON.parse(fs.readFileSync(path.join(pkgDir, 'package.json'), 'utf8'));
  await faceapi.nets.faceExpressionNet.loadFromDisk(path.join(pkgDir, 'model'));

  const { inputs } = JSON.parse(fs.readFileSync(inputsPath, 'utf8'));
  const outputs = [];
  for (const item of inputs) {
    const bytes = Buffer.from(item.rgb_b64, 'base64');
    if (bytes.length !== SIZE * SIZE * 3) throw new Error(`${item.name}: expected ${SIZE * SIZE * 3} bytes, got ${bytes.length}`);
    const img = tf.tensor3d(new Uint8Array(bytes), [SIZE, SIZE, 3], 'int32');
    // forward() takes a tensor as face-api's NetInput: a 112x112 input is neither padded nor resized.
    const probs = await faceapi.nets.faceExpressionNet.forward(img);
    outputs.push({ name: item.name, probabilities: Array.from(await probs.data()) });
    img.dispose();
    probs.dispose();
  }
  process.stdout.write(JSON.stringify({
    package: `@vladmandic/face-api@${pkg.version}`,
    tfjs: tf.version_core,
    backend: tf.getBackend(),
    outputs,
  }) + '\n');
}

main().catch((err) => {
  console.error(err);
  process.exit(1);
});
