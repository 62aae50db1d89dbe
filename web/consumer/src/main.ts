// A new user's first file: three.js geometries straight into texspace, in
// strict TypeScript, bundled by Vite with its default settings.
import * as THREE from 'three';
import { init, framesFromGeometry, computeFrames, vertexFrames, framesBuffer, meshBuffer, STATUS, type FrameOptions, type FramesResult, type FramesBuffer } from 'texspace';
import { setFrameAttributes } from 'texspace/three';

function summary(name: string, r: FramesResult): string {
  const bad = r.status.filter((s) => s !== STATUS.OK).length;
  return `${name}: ${r.triangles} triangles, ${bad} not OK, M[0] row ${Array.from(r.frames.subarray(0, 3), (x) => x.toFixed(3)).join(' ')}`;
}

// Rules and modes are unions: a misspelt one does not type-check.
// @ts-expect-error 'uper' is not a rule name
const misspelt: FrameOptions = { rule: 'uper' };
// @ts-expect-error 'vectors' is not a mode
const misspeltMode: FrameOptions = { mode: 'vectors' };
void misspelt;
void misspeltMode;

init().then(() => {
  const lines: string[] = [];
  // Indexed (Uint16 index), non-indexed, and interleaved geometries.
  lines.push(summary('sphere', framesFromGeometry(new THREE.SphereGeometry(), { rule: 'upper' })));
  lines.push(summary('box', framesFromGeometry(new THREE.BoxGeometry(1, 2, 3), { rule: 0.5, depth: 2 })));
  const soup = new THREE.TorusKnotGeometry().toNonIndexed();
  lines.push(summary('torus knot soup', framesFromGeometry(soup, { mode: 'vector' })));
  const plane = new THREE.PlaneGeometry(2, 1);
  const pos = plane.getAttribute('position');
  const uv = plane.getAttribute('uv');
  const data = new Float32Array(pos.count * 5);
  for (let i = 0; i < pos.count; i++) data.set([pos.getX(i), pos.getY(i), pos.getZ(i), uv.getX(i), uv.getY(i)], 5 * i);
  const ib = new THREE.InterleavedBuffer(data, 5);
  const interleaved = new THREE.BufferGeometry();
  interleaved.setAttribute('position', new THREE.InterleavedBufferAttribute(ib, 3, 0));
  interleaved.setAttribute('uv', new THREE.InterleavedBufferAttribute(ib, 2, 3));
  interleaved.setIndex(plane.getIndex());
  const smooth = framesFromGeometry(interleaved, { smooth: true });
  lines.push(summary('interleaved plane', smooth));
  lines.push(`per-vertex: ${smooth.vertexFrames?.vertices ?? 0} vertices`);
  // The typed-array API, writing into a BufferAttribute's array.
  const g = new THREE.SphereGeometry(1, 8, 4);
  const index = g.getIndex();
  const t = (index ? index.count : g.getAttribute('position').count) / 3;
  const frames = new THREE.BufferAttribute(new Float32Array(9 * t), 9);
  const positions = g.getAttribute('position').array as Float32Array;
  const uvs = g.getAttribute('uv').array as Float32Array;
  const indices = index ? new Uint32Array(index.array) : null;
  computeFrames(positions, uvs, indices, { rule: 'geometric', out: { frames: frames.array as Float32Array } });
  const v = vertexFrames(positions, uvs, indices);
  lines.push(`out: ${frames.count} frames; vertexFrames: ${v.vertices} vertices`);
  // No copy out: frames computed into WebAssembly memory; one per-triangle
  // row of M as an instanced attribute over the live view.
  const fb: FramesBuffer = framesBuffer(t);
  computeFrames(positions, uvs, indices, { into: fb });
  const rows = new THREE.InterleavedBuffer(fb.frames, 9);
  const row0 = new THREE.InterleavedBufferAttribute(rows, 3, 0);
  // A mesh uploaded once: the rule changes, nothing is copied in.
  const resident = meshBuffer(positions, uvs, indices);
  const upper = resident.computeFrames({ rule: 'upper' });
  resident.positions.set(positions); // positions written in place (animation)
  lines.push(`framesBuffer: ${row0.count} rows; meshBuffer: ${upper.triangles} triangles, ${resident.computeFrames({ rule: 'lower', into: fb }).frames.length / 9} into`);
  // Its per-vertex frames: views of buffers it keeps (a depth control re-runs it).
  const residentSmooth = resident.vertexFrames({ depth: 2 });
  const vertexNormalRows = new THREE.BufferAttribute(residentSmooth.frames, 9);
  lines.push(`meshBuffer.vertexFrames: ${residentSmooth.vertices} vertices, ${vertexNormalRows.count} rows, ${residentSmooth.indices.length / 3} triangles`);
  resident.free();
  fb.free();
  // The three.js helper: tangent (vec4) and the rows of M as attributes.
  const knot = new THREE.TorusKnotGeometry();
  const fa = setFrameAttributes(knot, { rule: 'estimate' });
  const tangent = knot.getAttribute('tangent');
  lines.push(`setFrameAttributes: ${fa.vertices} vertices, tangent itemSize ${tangent.itemSize}`);
  const out = document.getElementById('out');
  if (out) out.textContent = lines.join('\n');
  document.body.dataset.ok = '1';
});
