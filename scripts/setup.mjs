// `npm run setup [-- --test]`: install and build everything without starting the server.
import { setupApp } from './lib/setup.mjs';

setupApp({ profile: process.argv.includes('--test') ? 'test' : 'app' });
