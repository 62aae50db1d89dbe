// computeFrames and vertexFrames against three.js's
// BufferGeometry.computeTangents() on one mesh in one Node process: a
// three.js SphereGeometry (indexed, position + normal + uv; 1000×1000
// segments: 1,998,000 triangles), both builds of the core (scalar and
// SIMD128, two instances of index.js), rounds alternating between the
// contenders, medians of the rounds after one warm-up, with each call's
// time split (the functions' own `timings`: validate = the JavaScript
// argument checks; the core's checks are inside `core`). The no-copy paths
// beside the copying ones: `into:` a framesBuffer (results computed in
// WebAssembly memory, handed back as views: no copy out) and a meshBuffer
// (the inputs uploaded once, before the rounds: no copy in either), and
// that meshBuffer's vertexFrames (views of results it keeps in
// WebAssembly memory, reused by its next call: no copy either way).
//
//   npm run build && node bench/three.mjs [SEGMENTS] [ROUNDS]
import { sphereFromArgs } from './sphere.mjs';

const { geometry: g, positions, uvs, indices, T, rounds } = sphereFromArgs(5);

const S = await import('../index.js?backend=scalar');
const V = await import('../index.js?backend=simd128');
await S.init({ backend: 'scalar' });
await V.init({ backend: 'simd128' });

const frames = new Float32Array(9 * T);
const status = new Uint8Array(T);
const uploads = {}; // meshBuffer's one upload per build, ms
const contenders = {
  'three.js computeTangents()': () => {
    g.computeTangents();
  },
};
for (const [name, m] of [
  ['scalar', S],
  ['simd128', V],
]) {
  contenders[`computeFrames ${name}`] = (timings) => m.computeFrames(positions, uvs, indices, { timings });
  contenders[`computeFrames ${name}, out: arrays`] = (timings) => m.computeFrames(positions, uvs, indices, { timings, out: { frames, status } });
  const fb = m.framesBuffer(T);
  contenders[`computeFrames ${name}, into: framesBuffer`] = (timings) => m.computeFrames(positions, uvs, indices, { timings, into: fb });
  const u0 = performance.now();
  const mesh = m.meshBuffer(positions, uvs, indices);
  uploads[name] = performance.now() - u0;
  contenders[`meshBuffer ${name}: computeFrames() (inputs resident, views out)`] = (timings) => mesh.computeFrames({ timings });
  contenders[`vertexFrames ${name}`] = (timings) => m.vertexFrames(positions, uvs, indices, { timings });
  contenders[`meshBuffer ${name}: vertexFrames() (inputs resident, views out)`] = (timings) => mesh.vertexFrames({ timings });
}

const cold = {}; // the warm-up round: each call's first, on fresh memory (page faults) and before V8's optimising tier
const runs = Object.fromEntries(Object.keys(contenders).map((k) => [k, []]));
for (let r = 0; r <= rounds; r++) {
  for (const [name, f] of Object.entries(contenders)) {
    const timings = {};
    const t0 = performance.now();
    f(timings);
    timings.total = performance.now() - t0;
    if (r > 0) runs[name].push(timings);
    else cold[name] = timings.total;
  }
}
const med = (list, k) => {
  const a = list.map((x) => x[k] ?? 0).sort((x, y) => x - y);
  return a[a.length >> 1];
};
const three = med(runs['three.js computeTangents()'], 'total');
console.log(`median of ${rounds} rounds (after one warm-up), ns per triangle; ratio = three.js time / this time`);
for (const [name, list] of Object.entries(runs)) {
  const total = med(list, 'total');
  const ns = (ms) => ((ms * 1e6) / T).toFixed(1);
  const parts = name.startsWith('three') ? '' : ` = validate ${ns(med(list, 'validate'))} + copy in ${ns(med(list, 'copyIn'))} + core ${ns(med(list, 'core'))} + copy out ${ns(med(list, 'copyOut'))}`;
  const spread = list.map((x) => ns(x.total)).join(', ');
  console.log(`${name}: ${ns(total)} ns${parts}  (${(three / total).toFixed(1)}×; rounds ${spread}; first call ${ns(cold[name])})`);
}
for (const [name, ms] of Object.entries(uploads)) console.log(`meshBuffer ${name} upload (once, before the rounds): ${((ms * 1e6) / T).toFixed(1)} ns`);
