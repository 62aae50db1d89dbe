// Frames a range at a time (chunked.js): computeFrames with new arrays or
// `out:` arrays, and meshBuffer.computeFrames with `out:`, go through the
// core CHUNK triangles per call, and computeFrames copies u32 indices in a
// range at a time (also with `into:`). Checked bit for bit against the
// one-call path (a meshBuffer's own views) on meshes around multiples of
// CHUNK, on both builds; and a bad triangle in a later range is still
// named by its number in the whole mesh.
import { test } from 'node:test';
import assert from 'node:assert/strict';

import { sameBits, randomMesh } from './meshes.js';
import { CHUNK } from '../chunked.js';

const S = await import('../index.js?instance=chunked-scalar');
const A = await import('../index.js?instance=chunked-auto');
await S.init({ backend: 'scalar' });
await A.init();

const SIZES = [CHUNK - 1, CHUNK, CHUNK + 1, 2 * CHUNK + 7];

test('chunked copies out: bit for bit the one-call results (new arrays, out: arrays, meshBuffer out:), soup and indexed, both builds', () => {
  for (const [name, m] of [['scalar', S], [A.backend(), A]]) {
    for (const [si, t] of SIZES.entries()) {
      for (const indexed of [false, true]) {
        const { p, c, ix } = randomMesh(t, indexed, 4000 + 2 * si + indexed);
        const what = `${name} T=${t} ${indexed ? 'indexed' : 'soup'}`;
        for (const o of [{}, { rule: 'harmonic', mode: 'vector', depth: 2 }]) {
          const fb = m.framesBuffer(t);
          m.computeFrames(p, c, ix, { ...o, into: fb });
          // (Copied: the calls below allocate, which may grow the memory and detach views.)
          const one = { frames: fb.frames.slice(), status: fb.status.slice() };
          const fresh = m.computeFrames(p, c, ix, o);
          sameBits(fresh.frames, one.frames, `${what}: new arrays`, ['chunked', 'one call']);
          assert.deepEqual(fresh.status, one.status);
          const out = { frames: new Float32Array(9 * t).fill(7), status: new Uint8Array(t).fill(99) };
          const given = m.computeFrames(p, c, ix, { ...o, out });
          assert.equal(given.frames, out.frames);
          sameBits(out.frames, one.frames, `${what}: out: arrays`, ['chunked', 'one call']);
          assert.deepEqual(out.status, one.status);
          const mesh = m.meshBuffer(p, c, ix);
          const r = mesh.computeFrames(o); // its own whole-mesh views, one call
          const resident = { frames: r.frames.slice(), status: r.status.slice() };
          const meshOut = { frames: new Float32Array(9 * t), status: new Uint8Array(t) };
          mesh.computeFrames({ ...o, out: meshOut });
          sameBits(meshOut.frames, resident.frames, `${what}: meshBuffer out:`, ['chunked', 'one call']);
          assert.deepEqual(meshOut.status, resident.status);
          sameBits(meshOut.frames, one.frames, `${what}: meshBuffer out: against computeFrames`, ['chunked', 'one call']);
          mesh.free();
          fb.free();
        }
      }
    }
  }
});

test('chunked copies out: a bad index or a non-finite corner in a later range is named by its triangle in the whole mesh', () => {
  const t = 2 * CHUNK + 100;
  const bad = CHUNK + 4321; // in the second range
  for (const m of [S, A]) {
    const { p, c, ix } = randomMesh(t, true, 77);
    const v = p.length / 3;
    const wrong = ix.slice();
    wrong[3 * bad + 1] = v + 5;
    const message = new RegExp(`triangle ${bad}, corner 1: vertex index ${v + 5} is out of range \\(there are ${v} vertices\\)`);
    assert.throws(() => m.computeFrames(p, c, wrong), message);
    assert.throws(() => m.computeFrames(p, c, wrong, { out: { frames: new Float32Array(9 * t) } }), message);
    const fb = m.framesBuffer(t);
    assert.throws(() => m.computeFrames(p, c, wrong, { into: fb }), message);
    fb.free();
    const mesh = m.meshBuffer(p, c, wrong);
    assert.throws(() => mesh.computeFrames({ out: {} }), message);
    mesh.free();
    // A vertex of its own for triangle `bad` (the last one), made non-finite.
    const p2 = new Float32Array(p.length + 3);
    p2.set(p);
    p2[p.length + 2] = NaN;
    const c2 = new Float32Array(c.length + 2);
    c2.set(c);
    const ix2 = ix.slice();
    ix2[3 * bad + 2] = v;
    assert.throws(() => m.computeFrames(p2, c2, ix2, { out: {} }), new RegExp(`positions: vertex ${v} has a non-finite coordinate \\(z = NaN\\), used by triangle ${bad}`));
  }
});

test('chunked copies in: indices that are a view of the module\'s own memory (a meshBuffer\'s) give the same frames', () => {
  const t = CHUNK + 300;
  for (const m of [S, A]) {
    const { p, c, ix } = randomMesh(t, true, 91);
    const want = m.computeFrames(p, c, ix);
    const mb = m.meshBuffer(p, c, ix);
    // Its views may be detached by the allocations of the call: the package copies such an input first.
    const got = m.computeFrames(mb.positions, mb.uvs, mb.indices);
    sameBits(got.frames, want.frames, 'views of wasm memory as inputs', ['views', 'arrays']);
    assert.deepEqual(got.status, want.status);
    mb.free();
  }
});
