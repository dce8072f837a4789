// `npm run setup [-- --train | --test]`: install and build everything without starting the server.
// --train adds PyTorch and ONNX for the training commands (training/); --test adds the test tools too.
import { setupApp } from './lib/setup.mjs';

const profile = process.argv.includes('--test') ? 'test' : process.argv.includes('--train') ? 'train' : 'app';
setupApp({ profile });
