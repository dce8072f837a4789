/// <reference types="vitest/config" />
import react from '@vitejs/plugin-react';
import path from 'node:path';
import { defineConfig } from 'vite';
import NoSkipsReporter from './noSkipsReporter.js';

const root = import.meta.dirname;

// Served headers: same-origin only. connect-src 'self' is the guarantee that nothing the page loads
// (the landmarker included) can report anywhere; COOP/COEP enable cross-origin isolation for WASM threads.
export const securityHeaders = {
  'Content-Security-Policy':
    "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; connect-src 'self'; worker-src 'self' blob:; " +
    "img-src 'self' data: blob:; media-src 'self' blob:; style-src 'self' 'unsafe-inline'; object-src 'none'; base-uri 'self'; frame-ancestors 'none'",
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

export default defineConfig({
  root,
  publicDir: path.resolve(root, '..', 'public'),
  plugins: [react()],
  build: {
    outDir: path.resolve(root, 'dist'),
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1500,
    rollupOptions: { input: { main: path.resolve(root, 'index.html'), batch: path.resolve(root, 'batch.html'), benchExport: path.resolve(root, 'bench-export.html'), characterDb: path.resolve(root, 'character-db.html') } },
  },
  // The tracker is a module worker; MediaPipe's ES-module WASM loader is imported at run time.
  worker: { format: 'es' },
  server: { host: '127.0.0.1', headers: securityHeaders },
  preview: { host: '127.0.0.1', headers: securityHeaders },
  test: {
    include: ['src/**/*.test.ts', 'src/**/*.test.tsx'],
    environment: 'node',
    // Under npm test (MIMIC_NO_SKIPS=1) or CI=true a skipped test fails the run; otherwise listed.
    reporters: ['default', new NoSkipsReporter()],
  },
});
