// Where the core's own time goes in WebAssembly: ts_frames on inputs and
// outputs already in wasm memory (no copies, no allocation: what a
// meshBuffer call runs), on a three.js SphereGeometry of 2M triangles,
// against the same call over its first 16,384 triangles repeated (inputs
// and outputs in cache: the kernel's cost alone). Equal figures mean the
// kernel, not memory, sets the time. Both builds, rounds alternating,
// median and minimum of the rounds after one warm-up.
//
//   npm run build && node bench/core.mjs [SEGMENTS] [ROUNDS]
import { scalarBase64, simd128Base64 } from '../generated/texspace_wasm.js';
import { sphereFromArgs } from './sphere.mjs';

const { positions: P, uvs: U, indices: I, T, V, rounds } = sphereFromArgs(11);
const SMALL = Math.min(16384, T);
const kind = I instanceof Uint16Array ? 2 : 1;

const cases = {};
for (const [name, b64] of [
  ['scalar', scalarBase64],
  ['simd128', simd128Base64],
]) {
  const W = (await WebAssembly.instantiate(Buffer.from(b64, 'base64'), {})).instance.exports;
  const put = (a) => {
    const p = W.ts_alloc(a.byteLength);
    new a.constructor(W.memory.buffer, p, a.length).set(a);
    return p;
  };
  const [pp, pu, pi] = [P, U, I].map(put);
  const po = W.ts_alloc(36 * T);
  const ps = W.ts_alloc(T);
  const call = (t) => {
    // estimate rule (code 6), depth 1, direction mode; index kind 1 u32, 2 u16
    if (W.ts_frames(pp, pu, V, pi, 3 * t, kind, 6, 0, 1, 0, po, ps) !== 0) throw new Error('ts_frames failed');
  };
  const reps = Math.round(T / SMALL);
  cases[`${name}: ${T.toLocaleString()} triangles, one call`] = [() => call(T), T];
  cases[`${name}: ${SMALL} triangles × ${reps} (in cache)`] = [() => {
    for (let r = 0; r < reps; r++) call(SMALL);
  }, SMALL * reps];
}
const times = Object.fromEntries(Object.keys(cases).map((k) => [k, []]));
for (let r = 0; r <= rounds; r++) {
  for (const [k, [f, n]] of Object.entries(cases)) {
    const t0 = performance.now();
    f();
    if (r > 0) times[k].push(((performance.now() - t0) * 1e6) / n);
  }
}
console.log(`ns per triangle, median (min) of ${rounds} rounds after one warm-up`);
for (const [k, a] of Object.entries(times)) {
  a.sort((x, y) => x - y);
  console.log(`${k}: ${a[a.length >> 1].toFixed(1)} (${a[0].toFixed(1)})`);
}
