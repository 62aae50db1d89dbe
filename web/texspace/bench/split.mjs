// Where computeFrames' and vertexFrames' time goes on a 2M-triangle mesh
// (an indexed grid of 1000×1000 quads with a wavy height and uv): argument
// validation, allocation + copy into wasm memory, the core, the copy out;
// and the no-copy paths (into: a framesBuffer; a meshBuffer's calls).
// Medians of 7 runs after 2 warm-ups, from the functions' own `timings`.
//
//   npm run build && node bench/split.mjs [QUADS_PER_SIDE]
import { init, computeFrames, vertexFrames, framesBuffer, meshBuffer } from '../index.js';

await init();
const n = Number(process.argv[2] ?? 1000);
const V = (n + 1) * (n + 1);
const positions = new Float32Array(3 * V);
const uvs = new Float32Array(2 * V);
for (let j = 0, k = 0; j <= n; j++) {
  for (let i = 0; i <= n; i++, k++) {
    const x = i / n;
    const y = j / n;
    positions.set([x, y, 0.05 * Math.sin(12 * x) * Math.cos(9 * y)], 3 * k);
    uvs.set([x * 1.7 + 0.1 * y, y], 2 * k);
  }
}
const indices = new Uint32Array(6 * n * n);
for (let j = 0, q = 0; j < n; j++) {
  for (let i = 0; i < n; i++, q++) {
    const a = j * (n + 1) + i;
    indices.set([a, a + 1, a + n + 2, a, a + n + 2, a + n + 1], 6 * q);
  }
}
const T = indices.length / 3;
console.log(`mesh: ${T.toLocaleString()} triangles, ${V.toLocaleString()} vertices; node ${process.version}`);

function bench(label, call) {
  const runs = [];
  for (let i = 0; i < 9; i++) {
    const timings = {};
    const t0 = performance.now();
    call(timings);
    timings.total = performance.now() - t0;
    if (i >= 2) runs.push(timings);
  }
  const med = (k) => runs.map((r) => r[k] ?? 0).sort((a, b) => a - b)[runs.length >> 1];
  const total = med('total');
  const parts = ['validate', 'copyIn', 'core', 'copyOut'].map((k) => `${k} ${med(k).toFixed(1)} ms (${((100 * med(k)) / total).toFixed(0)}%)`);
  console.log(`${label}: total ${total.toFixed(1)} ms = ${parts.join(', ')}`);
}

const frames = new Float32Array(9 * T);
const status = new Uint8Array(T);
bench('computeFrames', (timings) => computeFrames(positions, uvs, indices, { timings }));
bench('computeFrames, out: arrays', (timings) => computeFrames(positions, uvs, indices, { timings, out: { frames, status } }));
const fb = framesBuffer(T);
bench('computeFrames, into: framesBuffer', (timings) => computeFrames(positions, uvs, indices, { timings, into: fb }));
const mesh = meshBuffer(positions, uvs, indices);
bench('meshBuffer.computeFrames (inputs resident)', (timings) => mesh.computeFrames({ timings }));
bench('vertexFrames', (timings) => vertexFrames(positions, uvs, indices, { timings }));
