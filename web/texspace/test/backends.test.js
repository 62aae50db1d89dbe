// The package's two builds of the core, scalar and SIMD128, loaded side by
// side (two instances of index.js, told apart by a query string) and
// compared bit for bit on seeded random meshes whose sizes sit around the
// lane widths and chunk sizes (soup and indexed, every rule and mode,
// degenerate and mirrored triangles): frames, status, light directions,
// per-vertex frames and the per-vertex rescaler.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

import { scalarBase64, simd128Base64 } from '../generated/texspace_wasm.js';
import { sameBits, randomMesh, SIZES, RULE_CHOICES } from './meshes.js';

const S = await import('../index.js?backend=scalar');
const V = await import('../index.js?backend=simd128');
await S.init({ backend: 'scalar' });
const simdSupported = WebAssembly.validate(Buffer.from(simd128Base64, 'base64'));
const skip = !simdSupported && 'this engine does not validate the SIMD128 build';
if (simdSupported) await V.init({ backend: 'simd128' });

test('two builds are shipped and the loader picks SIMD128 where the engine validates it', () => {
  assert.notEqual(scalarBase64, simd128Base64, 'the SIMD128 build differs from the scalar one (built with +simd128)');
  assert.equal(S.backend(), 'scalar');
  if (simdSupported) assert.equal(V.backend(), 'simd128');
  // The environment variable forces the scalar build in a fresh process;
  // without it Node 20 gets SIMD128.
  const index = fileURLToPath(new URL('../index.js', import.meta.url));
  const probe = `import(${JSON.stringify(index)}).then(async (m) => { await m.init(); console.log(m.backend()); })`;
  const run = (env) => spawnSync(process.execPath, ['-e', probe], { env: { ...process.env, ...env }, encoding: 'utf8' });
  assert.equal(run({ TEXSPACE_BACKEND: 'scalar' }).stdout.trim(), 'scalar');
  if (simdSupported) assert.equal(run({ TEXSPACE_BACKEND: '' }).stdout.trim(), 'simd128');
  assert.match(run({ TEXSPACE_BACKEND: 'avx' }).stderr, /unknown backend "avx"/);
});

test('init({ backend }) after another build is loaded is refused, naming both', async () => {
  await assert.rejects(S.init({ backend: 'simd128' }), /the scalar build is already loaded; init\(\{ backend: "simd128" \}\)/);
  await S.init({ backend: 'scalar' });
  await S.init();
});

test('scalar and SIMD128 builds: frames, status and lights bit for bit (soup and indexed, sizes around chunk boundaries)', { skip }, () => {
  let n = 0;
  for (const [si, t] of SIZES.entries()) {
    for (const indexed of [false, true]) {
      const { p, c, ix } = randomMesh(t, indexed, 1000 + 2 * si + indexed);
      for (let k = 0; k < 2; k++) {
        const rule = RULE_CHOICES[(si + k + (indexed ? 3 : 0)) % RULE_CHOICES.length];
        const mode = k ? 'vector' : 'direction';
        const depth = [1, 2.5, 0.3][(si + k) % 3];
        const o = { rule, mode, depth };
        const a = S.computeFrames(p, c, ix, o);
        const b = V.computeFrames(p, c, ix, o);
        sameBits(a.frames, b.frames, `T=${t} ${indexed ? 'indexed' : 'soup'} ${rule}/${mode}: frames`);
        assert.deepEqual(a.status, b.status);
        const nl = 1 + ((si + k) % 5);
        const lights = new Float32Array(3 * nl).map((_, i) => [0.3, -0.7, 0.9, 0.1, 0.5][i % 5] * (1 + i));
        const point = (si + k) % 2 === 1;
        const la = S.transformLights(p, c, ix, lights, { ...o, point });
        const lb = V.transformLights(p, c, ix, lights, { ...o, point });
        sameBits(la.directions, lb.directions, `T=${t} ${indexed ? 'indexed' : 'soup'} ${rule}/${mode}, ${nl} ${point ? 'point' : 'directional'} lights`);
        assert.deepEqual(la.status, lb.status);
        n += t;
      }
    }
  }
  assert.ok(n > 50000);
});

test('scalar and SIMD128 builds: the default options (estimate, depth 1, direction: the lanes\' own loop) bit for bit at every size', { skip }, () => {
  // The generic tile driver runs the default options in a loop of their
  // own (no dispatch on rule, depth or mode), so they are checked at every
  // size, soup and indexed, beside the mixed options above.
  for (const [si, t] of SIZES.entries()) {
    for (const indexed of [false, true]) {
      const { p, c, ix } = randomMesh(t, indexed, 3000 + 2 * si + indexed);
      const a = S.computeFrames(p, c, ix);
      const b = V.computeFrames(p, c, ix);
      sameBits(a.frames, b.frames, `T=${t} ${indexed ? 'indexed' : 'soup'}, default options: frames`);
      assert.deepEqual(a.status, b.status);
    }
  }
});

test('scalar and SIMD128 builds: vertexFrames and the rescaler bit for bit', { skip }, () => {
  for (const [si, t] of SIZES.entries()) {
    for (const indexed of [false, true]) {
      const { p, c, ix } = randomMesh(t, indexed, 2000 + 2 * si + indexed);
      const o = { rule: RULE_CHOICES[si % RULE_CHOICES.length], depth: 1.5, triangles: si % 2 === 0 };
      const a = S.vertexFrames(p, c, ix, o);
      const b = V.vertexFrames(p, c, ix, o);
      const what = `T=${t} ${indexed ? 'indexed' : 'soup'}`;
      sameBits(a.frames, b.frames, `${what}: vertex frames`);
      assert.deepEqual(a.vertexStatus, b.vertexStatus);
      assert.deepEqual(a.remap, b.remap);
      assert.deepEqual(a.indices, b.indices);
      if (o.triangles) sameBits(a.triangleFrames, b.triangleFrames, `${what}: triangle frames`);
      const ra = S.vertexRescaler(p, c, ix, a);
      const rb = V.vertexRescaler(p, c, ix, b);
      for (const rule of RULE_CHOICES) sameBits(ra.normalScales({ rule, depth: 1.5 }), rb.normalScales({ rule, depth: 1.5 }), `${what}: normal scales (${rule})`);
    }
  }
});
