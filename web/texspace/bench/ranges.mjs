// What chunked.js buys, at the ABI level, on one SIMD128 module: the
// package's two copying paths done with whole-mesh copies (the mesh copied
// in, ts_frames over all triangles, one copy of the frames out) against
// ranges of CHUNK triangles (positions and uvs copied in once, the indices
// of each range copied in and computed with ts_frames_part, its frames
// copied out from the cache-sized buffer), on a three.js SphereGeometry;
// `out:` arrays and `into:` (whole-mesh frames buffer in wasm memory).
// Interleaved rounds, median (minimum) of the rounds after one warm-up.
//
//   npm run build && node bench/ranges.mjs [SEGMENTS] [ROUNDS]
import { simd128Base64 } from '../generated/texspace_wasm.js';
import { CHUNK } from '../chunked.js';
import { sphereFromArgs } from './sphere.mjs';

const { positions: P, uvs: U, indices: I, T, V, rounds } = sphereFromArgs(11);
if (!(I instanceof Uint32Array)) throw new Error('ranges.mjs needs u32 indices (a larger sphere)');
const W = (await WebAssembly.instantiate(Buffer.from(simd128Base64, 'base64'), {})).instance.exports;
const at = (n) => {
  const p = W.ts_alloc(n);
  if (p === 0) throw new Error('out of wasm memory');
  return p;
};
const [pp, pu, pi, po, ps] = [P.byteLength, U.byteLength, I.byteLength, 36 * T, T].map(at);
const [pic, poc, psc] = [12 * CHUNK, 36 * CHUNK, CHUNK].map(at);
const outF = new Float32Array(9 * T);
const outS = new Uint8Array(T);
const mem = () => W.memory.buffer;
const copyIn = (withIndices) => {
  new Float32Array(mem(), pp, P.length).set(P);
  new Float32Array(mem(), pu, U.length).set(U);
  if (withIndices) new Uint32Array(mem(), pi, I.length).set(I);
};
const ok = (rc) => {
  if (rc !== 0) throw new Error('core call failed');
};
// estimate rule (code 6), depth 1, direction mode; u32 indices (kind 1)
const whole = (copyOut) => {
  copyIn(true);
  ok(W.ts_frames(pp, pu, V, pi, 3 * T, 1, 6, 0, 1, 0, po, ps));
  if (copyOut) {
    outF.set(new Float32Array(mem(), po, 9 * T));
    outS.set(new Uint8Array(mem(), ps, T));
  }
};
const ranges = (copyOut) => {
  copyIn(false);
  const f = new Float32Array(mem(), poc, 9 * CHUNK);
  const s = new Uint8Array(mem(), psc, CHUNK);
  const ix = new Uint32Array(mem(), pic, 3 * CHUNK);
  for (let t0 = 0; t0 < T; t0 += CHUNK) {
    const n = Math.min(CHUNK, T - t0);
    ix.set(I.subarray(3 * t0, 3 * (t0 + n)));
    if (copyOut) {
      ok(W.ts_frames_part(pp, pu, V, pic, n, 6, 0, 1, 0, t0, poc, psc));
      outF.set(n === CHUNK ? f : f.subarray(0, 9 * n), 9 * t0);
      outS.set(n === CHUNK ? s : s.subarray(0, n), t0);
    } else {
      ok(W.ts_frames_part(pp, pu, V, pic, n, 6, 0, 1, 0, t0, po + 36 * t0, ps + t0));
    }
  }
};
const cases = {
  'out: arrays, whole copies': () => whole(true),
  [`out: arrays, ranges of ${CHUNK}`]: () => ranges(true),
  'into: wasm memory, whole copy in': () => whole(false),
  [`into: wasm memory, index ranges of ${CHUNK}`]: () => ranges(false),
};
const times = Object.fromEntries(Object.keys(cases).map((k) => [k, []]));
for (let r = 0; r <= rounds; r++) {
  for (const [k, f] of Object.entries(cases)) {
    const t0 = performance.now();
    f();
    if (r > 0) times[k].push(((performance.now() - t0) * 1e6) / T);
  }
}
console.log(`ns per triangle, median (min) of ${rounds} rounds after one warm-up (SIMD128 module)`);
for (const [k, a] of Object.entries(times)) {
  a.sort((x, y) => x - y);
  console.log(`${k}: ${a[a.length >> 1].toFixed(1)} (${a[0].toFixed(1)})`);
}
