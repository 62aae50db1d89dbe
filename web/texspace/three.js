// texspace/three: texture frames as attributes of a three.js BufferGeometry.
//
// setFrameAttributes(geometry, opts) computes the frames (per vertex by the
// core's vertexFrames, or per triangle expanded to its corners) and writes
//   * `tangent` (vec4), three.js's and glTF's convention: xyz the unit
//     tangent along +s (∂p/∂s made perpendicular to the vertex normal), w
//     the handedness ±1 with bitangent = cross(normal, tangent.xyz)·w
//     pointing along +t — as BufferGeometry.computeTangents() writes it;
//   * `texspaceRow0..2` (vec3): the rows of M (∂p/∂s, ∂p/∂t, (b/a)·n̂), so a
//     shader gets L'' = M·L as vec3(dot(row0, L), dot(row1, L), dot(row2, L)).
// Rows, not a matrix: M is row-major everywhere in texspace, and
// THREE.Matrix3.fromArray reads column-major (it would give Mᵀ).
//
// The geometry is re-indexed in place so that every vertex has one frame:
// per vertex, vertices where triangles of opposite uv winding meet are split
// (every attribute and morph attribute is copied for the new vertices, the
// index rewritten); per triangle, the geometry becomes non-indexed (every
// attribute expanded to the corners). Groups keep their ranges.

import { BufferAttribute } from 'three';
import { computeFrames, vertexFrames } from './index.js';

function plainArray(attr, name) {
  if (!attr) throw new TypeError(`setFrameAttributes: the geometry has no "${name}" attribute`);
  const n = attr.count * attr.itemSize;
  if (!attr.isInterleavedBufferAttribute && !attr.normalized && attr.array instanceof Float32Array && attr.array.length === n) return attr.array;
  const out = new Float32Array(n);
  for (let i = 0; i < attr.count; i++) for (let k = 0; k < attr.itemSize; k++) out[i * attr.itemSize + k] = attr.getComponent(i, k);
  return out;
}

/** A copy of `attr` with element i taken from source element `from(i)`, for `count` elements. */
function gather(attr, count, from) {
  const s = attr.itemSize;
  if (!attr.isInterleavedBufferAttribute) {
    // The raw array, so that normalised integer attributes keep their encoding.
    const src = attr.array;
    const out = new src.constructor(count * s);
    for (let i = 0; i < count; i++) {
      const j = from(i) * s;
      for (let k = 0; k < s; k++) out[i * s + k] = src[j + k];
    }
    const a = new BufferAttribute(out, s, attr.normalized);
    a.name = attr.name;
    a.usage = attr.usage;
    return a;
  }
  const out = new Float32Array(count * s);
  for (let i = 0; i < count; i++) for (let k = 0; k < s; k++) out[i * s + k] = attr.getComponent(from(i), k);
  return new BufferAttribute(out, s);
}

function regather(geometry, count, from) {
  for (const name of Object.keys(geometry.attributes)) geometry.setAttribute(name, gather(geometry.attributes[name], count, from));
  for (const name of Object.keys(geometry.morphAttributes)) geometry.morphAttributes[name] = geometry.morphAttributes[name].map((a) => gather(a, count, from));
}

/**
 * The tangent (vec4) of one vertex from its frame rows and normal: ∂p/∂s
 * made perpendicular to n (Gram–Schmidt), w = sign((n × t)·∂p/∂t).
 */
function tangentOf(r0, r1, n, out, o) {
  const d = n[0] * r0[0] + n[1] * r0[1] + n[2] * r0[2];
  let tx = r0[0] - d * n[0];
  let ty = r0[1] - d * n[1];
  let tz = r0[2] - d * n[2];
  let l = Math.hypot(tx, ty, tz);
  if (!(l > 0)) {
    // ∂p/∂s along the normal or zero (a degenerate frame): any unit vector ⟂ n.
    [tx, ty, tz] = Math.abs(n[0]) < 0.9 ? [0, -n[2], n[1]] : [n[2], 0, -n[0]];
    l = Math.hypot(tx, ty, tz) || 1;
  }
  tx /= l;
  ty /= l;
  tz /= l;
  const bx = n[1] * tz - n[2] * ty;
  const by = n[2] * tx - n[0] * tz;
  const bz = n[0] * ty - n[1] * tx;
  out[o] = tx;
  out[o + 1] = ty;
  out[o + 2] = tz;
  out[o + 3] = bx * r1[0] + by * r1[1] + bz * r1[2] < 0 ? -1 : 1;
}

/**
 * Set `tangent` and `texspaceRow0..2` on a three.js BufferGeometry (see the
 * module comment). `opts`: `smooth` (default true: per-vertex frames; false:
 * per-triangle frames on a non-indexed geometry), `uv` (the uv attribute,
 * default "uv"), `rule`, `depth` (mode is always "direction").
 * Returns {status (per triangle), vertexStatus and remap (per output
 * vertex: its input vertex; smooth only), triangles, vertices}.
 */
export function setFrameAttributes(geometry, opts = {}) {
  if (!geometry?.isBufferGeometry) throw new TypeError('setFrameAttributes: expected a THREE.BufferGeometry');
  const { smooth = true, uv = 'uv', ...frameOpts } = opts;
  if (frameOpts.mode !== undefined && frameOpts.mode !== 'direction') throw new RangeError('setFrameAttributes: the rows are those of M: mode must be "direction"');
  const positions = plainArray(geometry.attributes.position, 'position');
  const uvs = plainArray(geometry.attributes[uv], uv);
  const index = geometry.index ? geometry.index.array : null;
  let rows;
  let status;
  let vertexStatus;
  let remap;
  if (smooth) {
    const r = vertexFrames(positions, uvs, index, { ...frameOpts, triangles: true });
    regather(geometry, r.vertices, (i) => r.remap[i]);
    geometry.setIndex(new BufferAttribute(r.vertices > 65535 ? r.indices : Uint16Array.from(r.indices), 1));
    rows = r.frames;
    status = r.status;
    vertexStatus = r.vertexStatus;
    remap = r.remap;
  } else {
    const r = computeFrames(positions, uvs, index, frameOpts);
    const t = r.triangles;
    regather(geometry, 3 * t, index ? (c) => index[c] : (c) => c);
    geometry.setIndex(null);
    // Per corner: the triangle's frame.
    rows = new Float32Array(27 * t);
    for (let c = 0; c < 3 * t; c++) rows.set(r.frames.subarray(9 * ((c / 3) | 0), 9 * ((c / 3) | 0) + 9), 9 * c);
    status = r.status;
  }
  const n = rows.length / 9;
  const R = [0, 1, 2].map(() => new Float32Array(3 * n));
  for (let i = 0; i < n; i++) for (let r = 0; r < 3; r++) for (let k = 0; k < 3; k++) R[r][3 * i + k] = rows[9 * i + 3 * r + k];
  R.forEach((a, r) => geometry.setAttribute(`texspaceRow${r}`, new BufferAttribute(a, 3)));
  // Tangents against the geometry's normals when it has them (what three's
  // shaders use), else against the frame's normal row.
  const normal = geometry.attributes.normal;
  const tangent = new Float32Array(4 * n);
  const nv = [0, 0, 0];
  for (let i = 0; i < n; i++) {
    const r0 = R[0].subarray(3 * i, 3 * i + 3);
    const r1 = R[1].subarray(3 * i, 3 * i + 3);
    if (normal) [nv[0], nv[1], nv[2]] = [normal.getX(i), normal.getY(i), normal.getZ(i)];
    else [nv[0], nv[1], nv[2]] = R[2].subarray(3 * i, 3 * i + 3);
    const l = Math.hypot(nv[0], nv[1], nv[2]) || 1;
    nv[0] /= l;
    nv[1] /= l;
    nv[2] /= l;
    tangentOf(r0, r1, nv, tangent, 4 * i);
  }
  geometry.setAttribute('tangent', new BufferAttribute(tangent, 4));
  return { status, vertexStatus, remap, triangles: status.length, vertices: n };
}
