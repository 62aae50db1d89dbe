// The no-copy API (resident.js): framesBuffer (results computed straight
// into WebAssembly memory) and meshBuffer (inputs uploaded once) against
// the copying functions, bit for bit, on both builds; the views' lifetime
// when the memory grows; the argument errors.
import { test } from 'node:test';
import assert from 'node:assert/strict';

import { sameBits, randomMesh, SIZES, RULE_CHOICES } from './meshes.js';

// Two instances of the package (two WebAssembly memories): the scalar
// build and the engine's choice.
const S = await import('../index.js?instance=resident-scalar');
const A = await import('../index.js?instance=resident-auto');
await S.init({ backend: 'scalar' });
await A.init();
const INSTANCES = [
  ['scalar', S],
  [A.backend(), A],
];

const INDEX_TYPES = [Uint32Array, Uint16Array, Uint8Array, Int32Array];

/** The mesh with its indices as another integer type (where they fit). */
function withIndexType(ix, T) {
  if (!ix) return null;
  const max = ix.reduce((m, x) => Math.max(m, x), 0);
  if ((T === Uint16Array && max > 0xffff) || (T === Uint8Array && max > 0xff)) return new Uint32Array(ix);
  return new T(ix);
}

test('framesBuffer and meshBuffer: frames and lights bit for bit equal to computeFrames / transformLights (soup and indexed, sizes around chunk boundaries, every index type)', () => {
  let n = 0;
  for (const [name, M] of INSTANCES) {
    for (const [si, t] of SIZES.entries()) {
      for (const indexed of [false, true]) {
        const mesh = randomMesh(t, indexed, 3000 + 2 * si + indexed);
        const ix = withIndexType(mesh.ix, INDEX_TYPES[si % INDEX_TYPES.length]);
        const { p, c } = mesh;
        const what = `${name} T=${t} ${indexed ? `indexed (${ix.constructor.name})` : 'soup'}`;
        const fb = M.framesBuffer(t);
        const mb = M.meshBuffer(p, c, ix);
        assert.equal(mb.triangles, t);
        assert.equal(mb.vertices, p.length / 3);
        for (let k = 0; k < 2; k++) {
          const o = { rule: RULE_CHOICES[(si + k) % RULE_CHOICES.length], mode: k ? 'vector' : 'direction', depth: [1, 2.5, 0.3][(si + k) % 3] };
          const ref = M.computeFrames(p, c, ix, o);
          const into = M.computeFrames(p, c, ix, { ...o, into: fb });
          sameBits(ref.frames, into.frames, `${what} ${o.rule}/${o.mode}: computeFrames into`, ['copied', 'into']);
          assert.deepEqual(into.status, ref.status);
          assert.equal(into.triangles, t);
          const res = mb.computeFrames(o);
          sameBits(ref.frames, res.frames, `${what} ${o.rule}/${o.mode}: meshBuffer views`, ['copied', 'resident']);
          assert.deepEqual(res.status, ref.status);
          fb.frames.fill(NaN);
          const resInto = mb.computeFrames({ ...o, into: fb });
          sameBits(ref.frames, resInto.frames, `${what}: meshBuffer into`, ['copied', 'resident']);
          const out = { frames: new Float32Array(9 * t), status: new Uint8Array(t) };
          const resOut = mb.computeFrames({ ...o, out });
          assert.equal(resOut.frames, out.frames);
          sameBits(ref.frames, out.frames, `${what}: meshBuffer out`, ['copied', 'resident']);
          assert.deepEqual(out.status, ref.status);

          const nl = 1 + ((si + k) % 4);
          const lights = new Float32Array(3 * nl).map((_, i) => [0.3, -0.7, 0.9, 0.1, 0.5][i % 5] * (1 + i));
          const point = (si + k) % 2 === 1;
          const lref = M.transformLights(p, c, ix, lights, { ...o, point });
          const lres = mb.transformLights(lights, { ...o, point });
          sameBits(lref.directions, lres.directions, `${what}: ${nl} ${point ? 'point' : 'directional'} lights`, ['copied', 'resident']);
          assert.deepEqual(lres.status, lref.status);
          assert.equal(lres.lights, nl);
          n += t;
        }
        mb.free();
        fb.free();
      }
    }
  }
  assert.ok(n > 100000);
});

test('meshBuffer: after the first call, computeFrames allocates nothing (the views it returned stay attached) and overwrites its results', () => {
  for (const [name, M] of INSTANCES) {
    const { p, c, ix } = randomMesh(5000, true, 77);
    const mb = M.meshBuffer(p, c, new Uint16Array(ix));
    const a = mb.computeFrames({ rule: 'upper' });
    const keep = a.frames.slice();
    const b = mb.computeFrames({ rule: 'lower' });
    assert.equal(b.frames, a.frames, `${name}: the same view, no allocation in between`);
    assert.equal(a.frames.length, 9 * 5000, `${name}: still attached`);
    sameBits(b.frames, M.computeFrames(p, c, ix, { rule: 'lower' }).frames, `${name}: second call`, ['resident', 'copied']);
    assert.notDeepEqual(b.frames, keep, 'the second call overwrote the first results (documented)');
    const l1 = mb.transformLights(new Float32Array([0, 0, 1]));
    const l2 = mb.transformLights(new Float32Array([1, 0, 0]));
    assert.equal(l2.directions, l1.directions, `${name}: same light count, same view`);
    mb.free();
  }
});

test('meshBuffer.vertexFrames: bit for bit vertexFrames (sizes, index types, rules), views that stay attached across its own calls', () => {
  for (const [name, M] of INSTANCES) {
    for (const [si, t] of SIZES.entries()) {
      if (t > 5000) continue;
      const indexed = si % 3 !== 0;
      const { p, c, ix } = randomMesh(t, indexed, 500 + si);
      const mb = M.meshBuffer(p, c, withIndexType(ix, INDEX_TYPES[si % INDEX_TYPES.length]));
      let first = null;
      for (const [k, rule] of [RULE_CHOICES[si % RULE_CHOICES.length], 'estimate', 'harmonic'].entries()) {
        const o = { rule, depth: [1, 2.5, 0.4][k] };
        const want = M.vertexFrames(p, c, ix, o);
        const got = mb.vertexFrames(o);
        const what = `${name} T=${t} ${indexed ? 'indexed' : 'soup'} ${rule}`;
        sameBits(got.frames, want.frames, `${what}: frames`, ['resident', 'copied']);
        assert.deepEqual([...got.vertexStatus], [...want.vertexStatus]);
        assert.deepEqual([...got.remap], [...want.remap]);
        assert.deepEqual([...got.indices], [...want.indices]);
        assert.equal(got.vertices, want.vertices);
        if (first === null) {
          first = got;
        } else if (t > 0) {
          // The same buffers, overwritten: no allocation in between (the view of the first call is still attached).
          assert.equal(first.frames.length, 9 * got.vertices, `${what}: first view still attached`);
          assert.equal(first.frames.byteOffset, got.frames.byteOffset);
        }
      }
      assert.throws(() => mb.vertexFrames({ mode: 'vector' }), /meshBuffer\.vertexFrames: .*mode must be "direction"/);
      assert.throws(() => mb.vertexFrames({ triangles: true }), /meshBuffer\.vertexFrames: the per-triangle frames are mesh\.computeFrames\(\)'s/);
      mb.free();
      assert.throws(() => mb.vertexFrames(), /meshBuffer: vertexFrames of a freed mesh/);
    }
  }
});

test('meshBuffer: positions written in place (an animated mesh) are used by the next call, and checked by the core', () => {
  const { p, c, ix } = randomMesh(300, true, 5);
  const mb = A.meshBuffer(p, c, ix);
  const moved = p.map((x, i) => x * (1 + 0.01 * (i % 7)));
  mb.positions.set(moved);
  sameBits(mb.computeFrames().frames, A.computeFrames(moved, c, ix).frames, 'after writing positions', ['resident', 'copied']);
  // A resident array given to the copying functions (a view of the same memory) works.
  sameBits(A.computeFrames(mb.positions, mb.uvs, mb.indices).frames, A.computeFrames(moved, c, ix).frames, 'resident views as inputs', ['views', 'arrays']);
  const v = ix[3 * 7 + 1];
  mb.positions[3 * v + 2] = NaN;
  assert.throws(() => mb.computeFrames(), { name: 'RangeError', message: new RegExp(`meshBuffer.computeFrames: positions: vertex ${v} has a non-finite coordinate \\(z = NaN\\), used by triangle \\d+`) });
  mb.positions[3 * v + 2] = 0;
  mb.indices[4] = 1e6;
  assert.throws(() => mb.computeFrames(), { name: 'RangeError', message: /meshBuffer.computeFrames: triangle 1, corner 1: vertex index 1000000 is out of range \(there are \d+ vertices\)/ });
  mb.free();
});

test('views after the WebAssembly memory grows: held views are detached (read as empty, refused by texspace), the getters give live views of the same data', () => {
  for (const [name, M] of INSTANCES) {
    const { p, c, ix } = randomMesh(2000, true, 11);
    const fb = M.framesBuffer(2000);
    const mb = M.meshBuffer(p, c, ix);
    const r = M.computeFrames(p, c, ix, { into: fb });
    const heldFrames = r.frames;
    const heldPositions = mb.positions;
    const expected = heldFrames.slice();
    const before = heldFrames.buffer.byteLength;
    // A buffer larger than the whole memory must grow it.
    const big = M.framesBuffer(Math.ceil(before / 36) + 1);
    assert.equal(heldFrames.length, 0, `${name}: the old view is detached and reads as empty, not as other data`);
    assert.equal(heldPositions.length, 0);
    assert.ok(fb.frames.buffer.byteLength > before, 'the memory grew');
    sameBits(fb.frames, expected, `${name}: fb.frames after growth`, ['live', 'before']);
    sameBits(mb.positions, p, `${name}: mb.positions after growth`, ['live', 'input']);
    sameBits(mb.computeFrames().frames, expected, `${name}: the mesh still computes`, ['resident', 'before']);
    // A stale view given back to texspace is refused, naming it.
    assert.throws(() => M.anisotropy(heldFrames), { name: 'TypeError', message: /anisotropy: frames is a view of a detached ArrayBuffer/ });
    assert.throws(() => M.computeFrames(heldPositions, c, ix), { name: 'TypeError', message: /computeFrames: positions is a view of a detached ArrayBuffer/ });
    assert.throws(() => M.meshBuffer(heldPositions, c, ix), { name: 'TypeError', message: /meshBuffer: positions is a view of a detached ArrayBuffer/ });
    assert.throws(() => M.computeFrames(p, c, ix, { out: { frames: heldFrames } }), { name: 'TypeError', message: /computeFrames: out.frames is a view of a detached ArrayBuffer/ });
    // An empty array that is not detached is still an ordinary (empty) input.
    assert.equal(M.computeFrames(new Float32Array(0), new Float32Array(0)).triangles, 0);
    big.free();
    fb.free();
    mb.free();
  }
});

test('framesBuffer and meshBuffer: bad arguments refused with errors naming them', () => {
  const { p, c, ix } = randomMesh(10, true, 3);
  for (const bad of [-1, 1.5, NaN, '3', undefined]) {
    assert.throws(() => A.framesBuffer(bad), { name: 'RangeError', message: /framesBuffer: triangles must be a non-negative integer/ });
  }
  // Too large for wasm32: refused before anything is allocated.
  assert.throws(() => A.framesBuffer(2 ** 28), { name: 'RangeError', message: /framesBuffer: the frames \(36 bytes per triangle\) needs 9,663,676,416 bytes, more than one WebAssembly \(wasm32\) allocation can hold/ });
  const fb = A.framesBuffer(9);
  assert.throws(() => A.computeFrames(p, c, ix, { into: fb }), { name: 'RangeError', message: 'computeFrames: into holds 9 triangles, but the mesh has 10' });
  assert.throws(() => A.computeFrames(p, c, ix, { into: { frames: new Float32Array(90), status: new Uint8Array(10), triangles: 10 } }), {
    name: 'TypeError',
    message: /computeFrames: into must be a framesBuffer\(\) of this instance of texspace .*got Object/,
  });
  const other = S.framesBuffer(10);
  assert.throws(() => A.computeFrames(p, c, ix, { into: other }), { name: 'TypeError', message: /into must be a framesBuffer\(\) of this instance/ });
  const fb10 = A.framesBuffer(10);
  assert.throws(() => A.computeFrames(p, c, ix, { into: fb10, out: { frames: new Float32Array(90) } }), { name: 'TypeError', message: /computeFrames: give out .* or into .*, not both/ });
  fb10.free();
  assert.equal(fb10.freed, true);
  fb10.free(); // idempotent
  assert.throws(() => A.computeFrames(p, c, ix, { into: fb10 }), { message: 'computeFrames: into was freed' });
  assert.throws(() => fb10.frames, { message: /framesBuffer: frames of a freed buffer/ });
  const mb = A.meshBuffer(p, c, ix);
  assert.throws(() => mb.computeFrames({ into: fb }), { name: 'RangeError', message: 'meshBuffer.computeFrames: into holds 9 triangles, but the mesh has 10' });
  assert.throws(() => mb.computeFrames({ rule: 'uper' }), { name: 'RangeError', message: /meshBuffer.computeFrames: unknown normal-scale rule "uper"/ });
  assert.throws(() => mb.computeFrames({ out: { frames: new Float32Array(89) } }), { name: 'RangeError', message: 'meshBuffer.computeFrames: out.frames has length 89, needs 90' });
  assert.throws(() => mb.transformLights(new Float32Array([0, 0, 0])), { name: 'RangeError', message: /meshBuffer.transformLights: lights: light 0 is zero/ });
  assert.throws(() => mb.transformLights([0, 0, 1]), { name: 'TypeError', message: /meshBuffer.transformLights: lights must be a Float32Array, got Array/ });
  mb.free();
  assert.throws(() => mb.computeFrames(), { message: /meshBuffer: computeFrames of a freed mesh/ });
  assert.throws(() => mb.positions, { message: /meshBuffer: positions of a freed mesh/ });
  // The mesh checks of computeFrames, under the name meshBuffer.
  assert.throws(() => A.meshBuffer(p, c.subarray(2), ix), { name: 'RangeError', message: /meshBuffer: positions has \d+ vertices but uvs has \d+/ });
  assert.throws(() => A.meshBuffer(p, c, new Float32Array(3)), { name: 'TypeError', message: /meshBuffer: indices must be a Uint32Array/ });
  const neg = new Int32Array(ix);
  neg[7] = -2;
  assert.throws(() => A.meshBuffer(p, c, neg), { name: 'RangeError', message: 'meshBuffer: triangle 2, corner 1: vertex index -2 is out of range (there are ' + p.length / 3 + ' vertices)' });
  // The same message as the copying function, which the core writes.
  assert.throws(() => A.computeFrames(p, c, neg), { message: 'computeFrames: triangle 2, corner 1: vertex index -2 is out of range (there are ' + p.length / 3 + ' vertices)' });
  fb.free();
  other.free();
});

test('every output is checked against what one wasm32 allocation can hold before anything is allocated or copied', () => {
  // Three vertices and 120 million 8-bit indices (virtual memory: never
  // touched): 4.32 GB of frames, refused before the indices are copied in.
  // (The size used to wrap to 32 bits, and the core trapped, "unreachable".)
  const p = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]);
  const c = new Float32Array([0, 0, 1, 0, 0, 1]);
  const many = new Uint8Array(3 * 120_000_000);
  assert.throws(() => A.computeFrames(p, c, many), { name: 'RangeError', message: 'computeFrames: the frames (36 bytes per triangle) needs 4,320,000,000 bytes, more than one WebAssembly (wasm32) allocation can hold (2,147,483,640)' });
  assert.throws(() => A.framesBuffer(120_000_000), { name: 'RangeError', message: /framesBuffer: the frames \(36 bytes per triangle\) needs 4,320,000,000 bytes/ });
  // 12 bytes per triangle and light: a million triangles, 200 lights.
  const lights = new Float32Array(600).fill(1);
  assert.throws(() => A.transformLights(p, c, many.subarray(0, 3_000_000), lights), { name: 'RangeError', message: /transformLights: the directions \(12 bytes per triangle and light\) needs 2,400,000,000 bytes/ });
  const mb = A.meshBuffer(p, c, many.subarray(0, 3_000_000));
  assert.throws(() => mb.transformLights(lights), { name: 'RangeError', message: /meshBuffer.transformLights: the directions \(12 bytes per triangle and light\) needs 2,400,000,000 bytes/ });
  mb.free();
});
