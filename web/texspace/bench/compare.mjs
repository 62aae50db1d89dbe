// Another build of this package (OTHER: its web/texspace folder, built;
// e.g. from an older commit, at the repository root: `mkdir -p /tmp/old &&
// git archive REV crates Cargo.toml Cargo.lock web/texspace | tar -x -C
// /tmp/old`, `ln -s "$PWD/web/texspace/node_modules"
// /tmp/old/web/texspace/node_modules`, `(cd /tmp/old/web/texspace && node
// scripts/build.mjs)`) against this one, both
// SIMD128, in one Node process: computeFrames (new arrays, out:, into:, a
// meshBuffer), vertexFrames and a meshBuffer's vertexFrames where the build
// has it, and three.js computeTangents(), the contenders interleaved round
// by round; median of the rounds after one warm-up, ns/triangle and
// three.js time ÷ this time in the same run. For before → after figures on
// a machine whose load moves the absolute times.
//
//   node bench/compare.mjs OTHER [SEGMENTS] [ROUNDS]
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const other = process.argv[2];
if (!other) throw new Error('usage: node bench/compare.mjs OTHER_WEB_TEXSPACE_DIR [SEGMENTS] [ROUNDS]');
process.argv.splice(2, 1);
const { sphereFromArgs } = await import('./sphere.mjs');
const { geometry: g, positions, uvs, indices, T, rounds } = sphereFromArgs(7);
const pk = {
  other: await import(`${pathToFileURL(path.resolve(other, 'index.js')).href}?backend=simd128`),
  this: await import('../index.js?backend=simd128'),
};
for (const m of Object.values(pk)) await m.init({ backend: 'simd128' });
const frames = new Float32Array(9 * T);
const status = new Uint8Array(T);
const c = { 'three.js computeTangents()': () => g.computeTangents() };
for (const [k, m] of Object.entries(pk)) {
  const fb = m.framesBuffer(T);
  const mesh = m.meshBuffer(positions, uvs, indices);
  c[`${k}: computeFrames, new arrays`] = () => m.computeFrames(positions, uvs, indices);
  c[`${k}: computeFrames, out: arrays`] = () => m.computeFrames(positions, uvs, indices, { out: { frames, status } });
  c[`${k}: computeFrames, into: framesBuffer`] = () => m.computeFrames(positions, uvs, indices, { into: fb });
  c[`${k}: meshBuffer computeFrames()`] = () => mesh.computeFrames();
  c[`${k}: vertexFrames`] = () => m.vertexFrames(positions, uvs, indices);
  if (mesh.vertexFrames) c[`${k}: meshBuffer vertexFrames()`] = () => mesh.vertexFrames();
}
const runs = Object.fromEntries(Object.keys(c).map((k) => [k, []]));
for (let r = 0; r <= rounds; r++) {
  for (const [k, f] of Object.entries(c)) {
    const t0 = performance.now();
    f();
    if (r > 0) runs[k].push(((performance.now() - t0) * 1e6) / T);
  }
}
const med = (a) => [...a].sort((x, y) => x - y)[a.length >> 1];
const three = med(runs['three.js computeTangents()']);
console.log(`median of ${rounds} rounds (after one warm-up), ns per triangle; ratio = three.js time / this time; other = ${other}`);
for (const [k, a] of Object.entries(runs)) {
  console.log(`${k}: ${med(a).toFixed(1)} ns (${(three / med(a)).toFixed(1)}×; rounds ${a.map((x) => x.toFixed(1)).join(', ')})`);
}
