import { defineConfig } from 'vite';

export default defineConfig({
  // Relative asset paths: the built folder works from any directory of any
  // static server (`texspace publish` copies it).
  base: './',
  // The viewer's main.js awaits texspace's init() at the top level.
  build: { target: 'es2022', chunkSizeWarningLimit: 1500 },
  // The frames worker (src/frames.worker.js) as an ES module, like the page.
  worker: { format: 'es' },
  esbuild: { target: 'es2022' },
  optimizeDeps: { esbuildOptions: { target: 'es2022' } },
  server: {
    host: '127.0.0.1',
    port: 5173,
    // The texspace package is linked from ../texspace.
    fs: { allow: ['..'] },
  },
  preview: { host: '127.0.0.1', port: 4173 },
});
