// node --test: the named cases the Rust and Python suites also run, the
// bit-for-bit comparison with the native core on shared vectors, and the
// argument checks.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

import { computeFrames, transformLights, framesFromGeometry, vertexFrames, vertexRescaler, anisotropy, RULES, STATUS } from '../index.js';

const f32 = (a) => new Float32Array(a);
const det3 = (m) =>
  m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);

// SPEC §9.
const P = f32([0, 0, 0, 2, 0, 0, 0, 1, 0]);
const C = f32([0, 0, 1, 0, 0, 1]);

test('worked_example', () => {
  const expect = {
    lower: 1,
    upper: 2,
    arithmetic: 1.5,
    geometric: Math.SQRT2,
    harmonic: 4 / 3,
    estimate: Math.sqrt(2.5),
    isotropic: 2,
  };
  for (const [rule, ba] of Object.entries(expect)) {
    const { frames, status } = computeFrames(P, C, null, { rule });
    assert.deepEqual([...status], [0]);
    assert.deepEqual([...frames.subarray(0, 8)].map((x) => x + 0), [2, 0, 0, 0, 1, 0, 0, 0]);
    assert.equal(frames[8], Math.fround(ba), rule);
  }
  assert.equal(computeFrames(P, C).frames[8].toFixed(4), '1.5811'); // the default rule is estimate
  assert.equal(computeFrames(P, C, { rule: 0.75 }).frames[8], 0.75);
  assert.equal(computeFrames(P, C, { rule: 'upper', depth: 3 }).frames[8], 6);
  // Vector mode: B = M⁻ᵀ = diag(1/2, 1, a/b).
  const b = computeFrames(P, C, { rule: 'upper', mode: 'vector' }).frames;
  assert.deepEqual([b[0], b[4], b[8]], [0.5, 1, 0.5]);
  // A light along x: M·L = (2, 0, 0) → +s.
  const l = transformLights(P, C, null, f32([1, 0, 0])).directions;
  assert.deepEqual([...l].map((x) => x + 0), [1, 0, 0]);
  // The normal maps to +u.
  assert.deepEqual([...transformLights(P, C, null, f32([0, 0, 5])).directions], [0, 0, 1]);
  // Anisotropy of the worked example: sqrt(l0/l1) = 2.
  assert.equal(anisotropy(computeFrames(P, C).frames)[0], 2);
});

test('mirrored_uvs', () => {
  // The worked example with t mirrored: Δ < 0.
  const cm = f32([0, 0, 1, 0, 0, -1]);
  for (const rule of RULES) {
    for (const mode of ['direction', 'vector']) {
      const { frames, status } = computeFrames(P, cm, { rule, mode });
      assert.equal(status[0], STATUS.OK);
      assert.ok(det3(frames) < 0, `${rule}/${mode}: det ${det3(frames)}`);
      assert.ok(frames[8] > 0, 'the normal (0,0,1) maps to +u');
    }
  }
  const n = transformLights(P, cm, null, f32([0, 0, 1])).directions;
  assert.deepEqual([...n].map((x) => x + 0), [0, 0, 1]);
  // ∂p/∂t now points along −y.
  assert.equal(computeFrames(P, cm).frames[4], -1);
});

test('degenerate_triangles', () => {
  const tri = (p, c) => computeFrames(f32(p), f32(c));
  // Collinear positions: status 1, identity.
  let r = tri([0, 0, 0, 1, 1, 1, 2, 2, 2], [0, 0, 1, 0, 0, 1]);
  assert.equal(r.status[0], STATUS.DEGENERATE_POSITIONS);
  assert.deepEqual([...r.frames], [1, 0, 0, 0, 1, 0, 0, 0, 1]);
  // Coincident positions.
  r = tri([1, 2, 3, 1, 2, 3, 1, 2, 3], [0, 0, 1, 0, 0, 1]);
  assert.equal(r.status[0], 1);
  // Collinear uvs: status 2, the orthonormal frame q̂0, n̂×q̂0, n̂.
  r = tri([0, 0, 0, 2, 0, 0, 0, 1, 0], [0, 0, 0.5, 0.5, 1, 1]);
  assert.equal(r.status[0], STATUS.DEGENERATE_UVS);
  assert.deepEqual([...r.frames].map((x) => x + 0), [1, 0, 0, 0, 1, 0, 0, 0, 1]);
  // Both: 3, identity.
  r = tri([0, 0, 0, 1, 0, 0, 2, 0, 0], [0, 0, 0, 0, 0, 0]);
  assert.equal(r.status[0], 3);
  // No NaN anywhere, for frames and lights, in every rule and mode.
  const p = f32([0, 0, 0, 1, 1, 1, 2, 2, 2, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 2, 0, 0]);
  const c = f32([0, 0, 1, 0, 0, 1, 0, 0, 0.5, 0.5, 1, 1, 0, 0, 0, 0, 0, 0]);
  for (const rule of [...RULES, 2]) {
    for (const mode of ['direction', 'vector']) {
      const f = computeFrames(p, c, { rule, mode });
      assert.deepEqual([...f.status], [1, 2, 3]);
      assert.ok(f.frames.every(Number.isFinite));
      const l = transformLights(p, c, null, f32([0.3, 0.2, 1, -1, 0, 0.1, 0, 0, 1]), { rule, mode });
      assert.ok(l.directions.every(Number.isFinite));
      assert.deepEqual([...l.status], [1, 2, 3]);
    }
  }
});

// ------------------------------------------------- bit for bit with Rust

const vectorsPath = path.join(path.dirname(fileURLToPath(import.meta.url)), 'generated', 'vectors.json');
const fromBits = (a) => new Float32Array(Uint32Array.from(a).buffer);
const bitsOf = (a) => new Uint32Array(a.buffer, a.byteOffset, a.length);

function firstDifference(got, want) {
  const g = bitsOf(got);
  const w = Uint32Array.from(want);
  if (g.length !== w.length) return `length ${g.length} vs ${w.length}`;
  for (let i = 0; i < g.length; i++) {
    if (g[i] !== w[i]) return `element ${i}: ${got[i]} (0x${g[i].toString(16)}) vs ${fromBits([w[i]])[0]} (0x${w[i].toString(16)})`;
  }
  return null;
}

test('shared_vectors: frames, status and lights equal the native Rust core bit for bit (f32)', { skip: !existsSync(vectorsPath) && 'run `npm test` (its pretest writes test/generated/vectors.json)' }, () => {
  const { cases } = JSON.parse(readFileSync(vectorsPath, 'utf8'));
  assert.ok(cases.length >= 16);
  let triangles = 0;
  const seen = new Set();
  for (const k of cases) {
    const positions = fromBits(k.positions);
    const uvs = fromBits(k.uvs);
    const indices = k.indices ? Uint32Array.from(k.indices) : null;
    const opts = { rule: k.rule, depth: k.depth, mode: k.mode };
    const f = computeFrames(positions, uvs, indices, opts);
    assert.equal(firstDifference(f.frames, k.frames), null, `${k.name}: frames`);
    assert.deepEqual([...f.status], k.status, `${k.name}: status`);
    const l = transformLights(positions, uvs, indices, fromBits(k.lights), { ...opts, point: k.point });
    assert.equal(firstDifference(l.directions, k.lightDirections), null, `${k.name}: light directions`);
    assert.deepEqual([...l.status], k.status);
    triangles += f.triangles;
    k.status.forEach((s) => seen.add(s));
  }
  // The vectors exercise OK and both degenerate cases.
  assert.ok(seen.has(0) && seen.has(1) && seen.has(2), [...seen].join(','));
  assert.ok(triangles > 1000);
});

// ------------------------------------------------- argument checks

test('errors name what is wrong', () => {
  const ex = (fn, re) => assert.throws(fn, re);
  ex(() => computeFrames([0, 0, 0], C), /positions must be a Float32Array, got Array/);
  ex(() => computeFrames(new Float64Array(9), C), /TypeError|positions must be a Float32Array, got Float64Array/);
  ex(() => computeFrames(new Float64Array(9), C), { name: 'TypeError' });
  ex(() => computeFrames(f32(10), C), /positions has length 10, not a multiple of 3/);
  ex(() => computeFrames(P, f32(5)), /uvs has length 5, not a multiple of 2/);
  ex(() => computeFrames(P, f32(8)), /positions has 3 vertices but uvs has 4/);
  ex(() => computeFrames(f32(12), f32(8)), /consecutive triples, but there are 4/);
  ex(() => computeFrames(P, C, Uint32Array.of(0, 1, 2, 0, 2, 3)), /triangle 1, corner 2: vertex index 3 is out of range \(there are 3 vertices\)/);
  ex(() => computeFrames(P, C, Int32Array.of(0, -1, 2)), /triangle 0, corner 1: vertex index -1/);
  ex(() => computeFrames(P, C, Uint16Array.of(0, 1, 2, 3, 1, 2)), /triangle 1, corner 0: vertex index 3 is out of range/);
  ex(() => computeFrames(P, C, Uint8Array.of(0, 1, 200)), /triangle 0, corner 2: vertex index 200 is out of range/);
  ex(() => vertexFrames(P, C, Uint32Array.of(0, 1, 5)), /vertexFrames: triangle 0, corner 2: vertex index 5/);
  ex(() => computeFrames(P, C, Uint32Array.of(0, 1)), /indices has length 2, not a multiple of 3/);
  ex(() => computeFrames(P, C, [0, 1, 2]), /indices must be a Uint32Array/);
  ex(() => computeFrames(f32([0, 0, 0, 2, 0, 0, 0, NaN, 0]), C), /positions: vertex 2 has a non-finite coordinate \(y = NaN\)/);
  ex(() => computeFrames(P, f32([0, 0, Infinity, 0, 0, 1])), /uvs: vertex 1 has a non-finite coordinate \(s = Infinity\)/);
  ex(() => vertexFrames(P, f32([0, 0, 1, 0, 0, -Infinity])), /vertexFrames: uvs: vertex 2 has a non-finite coordinate \(t = -Infinity\), used by triangle 0/);
  ex(() => transformLights(P, f32([0, 0, 1, 0, NaN, 1]), null, f32([0, 0, 1])), /transformLights: uvs: vertex 2 has a non-finite coordinate \(s = NaN\)/);
  // The core checks the vertices the triangles use: one that none uses may hold anything.
  assert.deepEqual([...computeFrames(f32([...P, NaN, 0, 0]), f32([...C, 0, Infinity]), Uint32Array.of(0, 1, 2)).status], [0]);
  ex(() => computeFrames(P, C, { rule: 'median' }), /unknown normal-scale rule "median"/);
  ex(() => computeFrames(P, C, { rule: -1 }), /positive finite/);
  ex(() => computeFrames(P, C, { depth: 0 }), /depth must be a positive finite number, got 0/);
  ex(() => computeFrames(P, C, { mode: 'normal' }), /unknown mode "normal"/);
  ex(() => transformLights(P, C, null, f32([0, 0, 0])), /light 0 is zero/);
  ex(() => transformLights(P, C, null, f32([0, 0, 1, 0, NaN, 1])), /lights: light 1 has a non-finite coordinate \(y = NaN\)/);
  ex(() => transformLights(P, C, null, f32([0, 0])), /lights has length 2, not a multiple of 3/);
  // Point lights may sit at the origin.
  assert.equal(transformLights(P, C, null, f32([0, 0, 0]), { point: true }).status[0], 0);
});

test('indexed equals soup; Uint16 indices; empty meshes', () => {
  const p = f32([0, 0, 0, 2, 0, 0, 0, 1, 0, 2, 1, 0.5]);
  const c = f32([0, 0, 1, 0, 0, 1, 1, 1]);
  const ix = Uint16Array.of(0, 1, 2, 1, 3, 2);
  const a = computeFrames(p, c, ix, { rule: 'geometric' });
  const sp = new Float32Array(18);
  const sc = new Float32Array(12);
  ix.forEach((v, i) => {
    sp.set(p.subarray(3 * v, 3 * v + 3), 3 * i);
    sc.set(c.subarray(2 * v, 2 * v + 2), 2 * i);
  });
  const b = computeFrames(sp, sc, { rule: 'geometric' });
  assert.deepEqual(bitsOf(a.frames), bitsOf(b.frames));
  const e = computeFrames(f32(0), f32(0));
  assert.equal(e.frames.length, 0);
  assert.equal(transformLights(f32(0), f32(0), null, f32([0, 0, 1])).directions.length, 0);
  assert.equal(transformLights(P, C, null, f32(0)).directions.length, 0);
});

test('framesFromGeometry reads a BufferGeometry-like object (plain and interleaved)', () => {
  const attr = (array, itemSize) => ({
    array,
    itemSize,
    count: array.length / itemSize,
    getX: (i) => array[i * itemSize],
    getY: (i) => array[i * itemSize + 1],
    getZ: (i) => array[i * itemSize + 2],
  });
  const g = { attributes: { position: attr(P, 3), uv: attr(C, 2) }, index: { array: Uint16Array.of(0, 1, 2) } };
  const r = framesFromGeometry(g, { rule: 'upper' });
  assert.deepEqual([...r.frames].map((x) => x + 0), [2, 0, 0, 0, 1, 0, 0, 0, 2]);
  // Interleaved: position xyz + uv st in one buffer of stride 5.
  const inter = new Float32Array(15);
  for (let i = 0; i < 3; i++) {
    inter.set(P.subarray(3 * i, 3 * i + 3), 5 * i);
    inter.set(C.subarray(2 * i, 2 * i + 2), 5 * i + 3);
  }
  const ia = (off, itemSize) => ({
    array: inter,
    itemSize,
    count: 3,
    isInterleavedBufferAttribute: true,
    getX: (i) => inter[5 * i + off],
    getY: (i) => inter[5 * i + off + 1],
    getZ: (i) => inter[5 * i + off + 2],
  });
  const r2 = framesFromGeometry({ attributes: { position: ia(0, 3), uv: ia(3, 2) }, index: null }, { rule: 'upper', smooth: true });
  assert.deepEqual(bitsOf(r2.frames), bitsOf(r.frames));
  assert.equal(r2.vertexFrames.frames.length, 27);
  assert.throws(() => framesFromGeometry({ attributes: { position: attr(P, 3) }, index: null }), /no "uv" attribute/);
  assert.throws(() => framesFromGeometry(null), /expected a THREE.BufferGeometry/);
});

test('vertexFrames: the core angle-weighted frames, re-indexed at mirror boundaries', () => {
  // Two triangles of one affine map: every vertex frame equals both triangle frames.
  const p = f32([0, 0, 0, 2, 0, 0, 0, 1, 0, 2, 1, 0]);
  const c = f32([0, 0, 1, 0, 0, 1, 1, 1]);
  const r = vertexFrames(p, c, Uint32Array.of(0, 1, 2, 1, 3, 2), { rule: 'upper', triangles: true });
  assert.equal(r.vertices, 4);
  assert.deepEqual([...r.remap], [0, 1, 2, 3]);
  assert.deepEqual([...r.indices], [0, 1, 2, 1, 3, 2]);
  assert.deepEqual([...r.vertexStatus], [0, 0, 0, 0]);
  for (let v = 0; v < 4; v++) {
    for (let j = 0; j < 9; j++) assert.ok(Math.abs(r.frames[9 * v + j] - r.triangleFrames[j]) < 1e-6);
  }
  // A mirror boundary: the second triangle's uvs are reflected (Δ < 0), so
  // the shared vertices 1 and 2 are split in two.
  const cm = f32([0, 0, 1, 0, 0, 1, -1, 1]);
  const m = vertexFrames(p, cm, Uint32Array.of(0, 1, 2, 1, 3, 2));
  assert.equal(m.vertices, 6);
  assert.deepEqual([...m.remap], [0, 1, 1, 2, 2, 3]);
  assert.ok(m.vertexStatus.some((s) => s & 4), 'split flag');
  // Degenerate triangles contribute nothing; frames stay finite.
  const d = vertexFrames(f32([0, 0, 0, 1, 1, 1, 2, 2, 2]), f32([0, 0, 1, 0, 0, 1]));
  assert.ok(d.frames.every(Number.isFinite));
  assert.throws(() => vertexFrames(p, c, Uint32Array.of(0, 1, 2), { mode: 'vector' }), /mode must be "direction"/);
});

test('init() and no top-level await: require() loads the package (Node ≥ 20.19), out: arrays are filled', async () => {
  const { createRequire } = await import('node:module');
  const req = createRequire(import.meta.url);
  const [major, minor] = process.versions.node.split('.').map(Number);
  if (major > 20 || (major === 20 && minor >= 19)) {
    // A module with a top-level await cannot be require()d (ERR_REQUIRE_ASYNC_MODULE).
    const cjs = req('../index.js');
    assert.equal(typeof cjs.init, 'function');
    assert.equal(cjs.computeFrames(P, C, { rule: 'upper' }).frames[8], 2);
  }
  const { init, ready } = await import('../index.js');
  assert.ok(init() instanceof Promise);
  assert.equal(init(), init(), 'one promise');
  await ready;
  await init();
  // out: the caller's arrays receive the results (and are what is returned).
  const frames = new Float32Array(9);
  const status = new Uint8Array(1).fill(7);
  const r = computeFrames(P, C, null, { rule: 'upper', out: { frames, status } });
  assert.equal(r.frames, frames);
  assert.equal(r.status, status);
  assert.deepEqual([...frames], [...computeFrames(P, C, { rule: 'upper' }).frames]);
  assert.deepEqual([...status], [0]);
  const dirs = new Float32Array(3);
  assert.equal(transformLights(P, C, null, f32([0, 0, 1]), { out: { directions: dirs } }).directions, dirs);
  assert.ok(Math.abs(Math.hypot(...dirs) - 1) < 1e-6);
  assert.throws(() => computeFrames(P, C, null, { out: { frames: new Float32Array(8) } }), /computeFrames: out\.frames has length 8, needs 9/);
  // timings: every phase measured (non-negative milliseconds).
  for (const call of [(timings) => computeFrames(P, C, { timings }), (timings) => vertexFrames(P, C, { timings }), (timings) => transformLights(P, C, null, f32([0, 0, 1]), { timings })]) {
    const timings = {};
    call(timings);
    assert.deepEqual(Object.keys(timings).sort(), ['copyIn', 'copyOut', 'core', 'validate']);
    assert.ok(Object.values(timings).every((ms) => ms >= 0));
  }
  assert.throws(() => computeFrames(P, C, null, { out: { frames: new Float64Array(9) } }), /out\.frames must be a Float32Array, got Float64Array/);
});

test('vertexRescaler: per-vertex b/a under a new rule equals vertexFrames at that rule', () => {
  // A wavy indexed grid with stretched, sheared uvs: b/a varies per triangle.
  const n = 24;
  const p = new Float32Array(3 * (n + 1) ** 2);
  const c = new Float32Array(2 * (n + 1) ** 2);
  for (let j = 0, k = 0; j <= n; j++) {
    for (let i = 0; i <= n; i++, k++) {
      const [x, y] = [i / n, j / n];
      p.set([x, y, 0.2 * Math.sin(7 * x) * Math.cos(5 * y)], 3 * k);
      c.set([x * (1 + 2 * y) + 0.3 * y * y, y * (0.5 + x)], 2 * k);
    }
  }
  const ix = new Uint32Array(6 * n * n);
  for (let j = 0, q = 0; j < n; j++) for (let i = 0; i < n; i++, q++) {
    const a = j * (n + 1) + i;
    ix.set([a, a + 1, a + n + 2, a, a + n + 2, a + n + 1], 6 * q);
  }
  const vf = vertexFrames(p, c, ix, { rule: 'estimate' });
  const r = vertexRescaler(p, c, ix, vf);
  let worst = 0;
  let change = 0;
  for (const [rule, depth] of [['upper', 1], ['lower', 2], ['isotropic', 1], [0.6, 1], ['geometric', 0.5]]) {
    const want = vertexFrames(p, c, ix, { rule, depth });
    assert.deepEqual(want.indices, vf.indices, 'the fans do not depend on the rule');
    const ba = r.normalScales({ rule, depth });
    for (let v = 0; v < vf.vertices; v++) {
      const w = Math.hypot(want.frames[9 * v + 6], want.frames[9 * v + 7], want.frames[9 * v + 8]);
      const old = Math.hypot(vf.frames[9 * v + 6], vf.frames[9 * v + 7], vf.frames[9 * v + 8]);
      worst = Math.max(worst, Math.abs(ba[v] - w) / w);
      change = Math.max(change, Math.abs(w - old) / old);
    }
  }
  assert.ok(worst < 1e-6, `relative difference ${worst}`);
  // By hand: the worked example (upper b/a = 2) beside a collinear triangle
  // on vertices of its own (no OK triangle: b/a 1 whatever the rule and depth).
  const p2 = f32([...P, 0, 0, 1, 1, 1, 1, 2, 2, 1]);
  const c2 = f32([...C, ...C]);
  const ix2 = Uint32Array.of(0, 1, 2, 3, 4, 5);
  const vf2 = vertexFrames(p2, c2, ix2);
  const s2 = vertexRescaler(p2, c2, ix2, vf2).normalScales({ rule: 'upper', depth: 3 });
  assert.deepEqual([...s2], [6, 6, 6, 1, 1, 1]);
  assert.equal(vertexFrames(p2, c2, ix2, { rule: 'upper', depth: 3 }).frames[8], 6);
  assert.deepEqual([...vertexRescaler(p2, c2, ix2, vf2).normalScales({ rule: 0.25 })], [0.25, 0.25, 0.25, 1, 1, 1]);
  assert.ok(change > 0.1, `the rules give different b/a (${change})`);
  assert.throws(() => vertexRescaler(p, c, ix, { indices: new Uint32Array(3), vertices: 1 }), /must be the vertexFrames result of this mesh/);
});
