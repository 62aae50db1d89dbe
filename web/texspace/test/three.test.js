// texspace/three against three.js itself: tangents equal
// BufferGeometry.computeTangents() where both are defined the same way
// (a plane: one affine map; a sphere: the same handedness everywhere and
// directions within a few degrees — three weights per-corner tangents by
// area, the core by angle), every attribute follows the re-indexing, and
// per-triangle frames on a non-indexed geometry equal computeFrames; a
// framesBuffer read through three.js InterleavedBuffer attributes.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { computeFrames } from '../index.js';
import { setFrameAttributes } from '../three.js';

const attr = (g, name) => g.getAttribute(name);

test('plane: tangent equals three.js computeTangents(); rows are the core frames', () => {
  const g = new THREE.PlaneGeometry(2, 1, 3, 2);
  const ref = g.clone();
  ref.computeTangents();
  const r = setFrameAttributes(g, { rule: 'upper' });
  assert.equal(r.vertices, g.getAttribute('position').count);
  const a = attr(g, 'tangent');
  const b = attr(ref, 'tangent');
  assert.equal(a.count, b.count);
  for (let i = 0; i < a.count; i++) for (let k = 0; k < 4; k++) assert.ok(Math.abs(a.getComponent(i, k) - b.getComponent(i, k)) < 1e-6, `vertex ${i} component ${k}: ${a.getComponent(i, k)} vs ${b.getComponent(i, k)}`);
  // Row 0 = ∂p/∂s: the plane is 2 wide for s in 0..1.
  assert.ok(Math.abs(attr(g, 'texspaceRow0').getX(0) - 2) < 1e-6);
  assert.ok(Math.abs(attr(g, 'texspaceRow1').getY(0) - 1) < 1e-6);
  assert.ok(Math.abs(attr(g, 'texspaceRow2').getZ(0) - 2) < 1e-6, 'b/a = upper = 2, along +z');
});

test('sphere: handedness as three.js everywhere, directions within 3°', () => {
  const g = new THREE.SphereGeometry(1, 48, 24);
  const ref = g.clone();
  ref.computeTangents();
  const { remap } = setFrameAttributes(g);
  // Output vertex i copies input vertex remap[i] (a few pole vertices split).
  assert.equal(remap.length, attr(g, 'tangent').count);
  let worst = 0;
  let checked = 0;
  const a = attr(g, 'tangent');
  const b = attr(ref, 'tangent');
  const p = attr(g, 'position');
  for (let i = 0; i < a.count; i++) {
    if (Math.abs(p.getY(i)) > 0.99) continue; // the poles: degenerate triangles
    checked++;
    const j = remap[i];
    assert.equal(a.getW(i), b.getW(j), `vertex ${i} handedness`);
    const dot = a.getX(i) * b.getX(j) + a.getY(i) * b.getY(j) + a.getZ(i) * b.getZ(j);
    worst = Math.max(worst, Math.acos(Math.min(1, dot)) * (180 / Math.PI));
  }
  assert.ok(checked > 1000);
  assert.ok(worst < 3, `worst angle ${worst}°`);
});

test('mirrored uvs: vertices split, every attribute re-indexed with them, w = −1 on the mirrored half', () => {
  // A strip of 4 quads along x; s runs 0→1→0 (mirrored at x = 0): the
  // middle column of vertices is shared by both windings.
  const pos = [];
  const uv = [];
  const color = [];
  for (let j = 0; j <= 1; j++) {
    for (let i = 0; i <= 4; i++) {
      const x = i - 2;
      pos.push(x, j, 0);
      uv.push(1 - Math.abs(x) / 2, j);
      color.push(0.1 * i, 0.5 * j, 0.25);
    }
  }
  const idx = [];
  for (let i = 0; i < 4; i++) idx.push(i, i + 1, i + 6, i, i + 6, i + 5);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  g.setAttribute('uv', new THREE.Float32BufferAttribute(uv, 2));
  g.setAttribute('color', new THREE.Uint8BufferAttribute(color.map((c) => Math.round(c * 255)), 3, true));
  g.morphAttributes.position = [new THREE.Float32BufferAttribute(pos.map((v) => 2 * v), 3)];
  g.setIndex(idx);
  g.computeVertexNormals();
  const r = setFrameAttributes(g);
  const P = attr(g, 'position');
  assert.equal(r.vertices, 12, 'the two middle vertices are split');
  assert.equal(P.count, 12);
  const C = attr(g, 'color');
  assert.ok(C.array instanceof Uint8Array && C.normalized, 'colour keeps its encoding');
  const M = g.morphAttributes.position[0];
  for (let i = 0; i < P.count; i++) {
    const col = Math.round(P.getX(i) + 2);
    assert.ok(Math.abs(C.getX(i) - 0.1 * col) < 1 / 255 + 1e-6, `vertex ${i}: colour follows its position`);
    assert.equal(M.getX(i), 2 * P.getX(i), `vertex ${i}: the morph target follows`);
  }
  const T = attr(g, 'tangent');
  const index = g.index.array;
  for (let c = 0; c < index.length; c++) {
    const v = index[c];
    const tri = (c / 3) | 0;
    // Triangles 0..3 lie at x ≤ 0 (s grows with x), 4..7 at x ≥ 0 (mirrored).
    assert.equal(T.getW(v), tri < 4 ? 1 : -1, `corner ${c}`);
    assert.equal(Math.sign(T.getX(v)), tri < 4 ? 1 : -1, 'tangent along +s');
  }
});

test('flat: a non-indexed geometry with each triangle frame on its three corners', () => {
  const g = new THREE.TorusGeometry(1, 0.3, 8, 12);
  const pos = Float32Array.from(g.getAttribute('position').array);
  const uv = Float32Array.from(g.getAttribute('uv').array);
  const want = computeFrames(pos, uv, new Uint32Array(g.index.array), { rule: 'geometric' }).frames;
  const corners = g.index.count;
  setFrameAttributes(g, { smooth: false, rule: 'geometric' });
  assert.equal(g.index, null);
  assert.equal(attr(g, 'position').count, corners);
  for (let c = 0; c < corners; c++) {
    const t = (c / 3) | 0;
    for (let r = 0; r < 3; r++) for (let k = 0; k < 3; k++) assert.equal(attr(g, `texspaceRow${r}`).getComponent(c, k), want[9 * t + 3 * r + k]);
  }
});

test('framesBuffer as three.js data: an InterleavedBuffer over the live view reads the frames of computeFrames; after the memory grows the attribute is given the new view', async () => {
  const { framesBuffer, meshBuffer } = await import('../index.js');
  const g = new THREE.TorusKnotGeometry(1, 0.3, 64, 8);
  const positions = g.getAttribute('position').array;
  const uvs = g.getAttribute('uv').array;
  const indices = g.getIndex().array;
  const t = indices.length / 3;
  const ref = computeFrames(positions, uvs, indices, { rule: 'geometric' });
  const fb = framesBuffer(t);
  computeFrames(positions, uvs, indices, { rule: 'geometric', into: fb });
  // Per-triangle rows of M (e.g. instanced attributes, one instance a triangle).
  const rows = new THREE.InterleavedBuffer(fb.frames, 9);
  const row = [0, 3, 6].map((offset) => new THREE.InterleavedBufferAttribute(rows, 3, offset));
  assert.equal(row[0].count, t);
  for (const i of [0, 1, t >> 1, t - 1]) {
    for (let r = 0; r < 3; r++) {
      assert.deepEqual([row[r].getX(i), row[r].getY(i), row[r].getZ(i)], Array.from(ref.frames.subarray(9 * i + 3 * r, 9 * i + 3 * r + 3)), `triangle ${i}, row ${r}`);
    }
  }
  // Another texspace call grows the memory: the held array detaches (three.js
  // would read nothing); the documented remedy is the getter's live view.
  const big = framesBuffer(Math.ceil(fb.frames.buffer.byteLength / 36) + 1);
  assert.equal(rows.array.length, 0, 'the view three.js holds is detached, not other data');
  rows.array = fb.frames;
  assert.deepEqual([row[2].getX(t - 1), row[2].getY(t - 1), row[2].getZ(t - 1)], Array.from(ref.frames.subarray(9 * t - 3)));
  big.free();
  // A mesh uploaded once: a rule control recomputes without copying in.
  const mesh = meshBuffer(positions, uvs, indices);
  assert.deepEqual(mesh.computeFrames({ rule: 'upper' }).frames, computeFrames(positions, uvs, indices, { rule: 'upper' }).frames);
  mesh.free();
  fb.free();
});
