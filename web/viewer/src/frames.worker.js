// The viewer's frames, off the main thread: the wasm core (texspace) and
// the arrays the render geometry is made of, built here and transferred
// (not copied) to the page.
//
// Messages (each answered with {job, ...} or {job, error}):
//   {op: 'build', source: {id, positions, uvs, index}, mode, rule}
//     `source` carries its arrays when the worker does not hold it yet.
//     flat: a soup, each triangle's frame on its corners; smooth: the core's
//     per-vertex frames on an indexed geometry over its output vertices.
//     Answer: {P, U, F: [row0, row1, row2], index, sphere, summary, frameMs}.
//   {op: 'rule', rule}
//     The third row under another rule for what was built last (rows 0 and
//     1 and the normals do not depend on the rule). Smooth: the per-vertex
//     b/a from texspace's vertexRescaler (its table of every rule, made
//     once per build while the page is idle; no new fans) times the vertex
//     normal, one pass over the vertices; flat: the core's per-triangle
//     frames again (only row 2 kept). Answer: {F2, frameMs}.
// Every third row is built with depth 1: the depth is a shader uniform.

import { init, computeFrames, vertexFrames, vertexRescaler, anisotropy } from 'texspace';

const ready = init();
let src = null; // {id, positions, uvs, index}
let built = null; // {mode, normals (smooth: unit n̂ per output vertex), vf, rescaler}

function dropBuilt() {
  built = null;
}

/** Counts for the panel's summary: per status, mirrored OK triangles, anisotropy median and max. */
function summarize(frames, status) {
  const counts = {};
  for (let t = 0; t < status.length; t++) counts[status[t]] = (counts[status[t]] ?? 0) + 1;
  let mirrored = 0;
  for (let t = 0; t < status.length; t++) {
    if (status[t] !== 0) continue;
    const o = 9 * t;
    const m = frames;
    const det = m[o] * (m[o + 4] * m[o + 8] - m[o + 5] * m[o + 7]) - m[o + 1] * (m[o + 3] * m[o + 8] - m[o + 5] * m[o + 6]) + m[o + 2] * (m[o + 3] * m[o + 7] - m[o + 4] * m[o + 6]);
    if (det < 0) mirrored++;
  }
  const all = anisotropy(frames);
  const ok = new Float32Array(counts[0] ?? 0);
  for (let t = 0, k = 0; t < status.length; t++) if (status[t] === 0) ok[k++] = all[t];
  ok.sort();
  return { triangles: status.length, counts, mirrored, anMedian: ok.length ? ok[ok.length >> 1] : 1, anMax: ok.length ? ok[ok.length - 1] : null };
}

/** three.js's bounding sphere of a position array: the box's centre, the farthest point's distance. */
function boundingSphere(P) {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < P.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      if (P[i + k] < lo[k]) lo[k] = P[i + k];
      if (P[i + k] > hi[k]) hi[k] = P[i + k];
    }
  }
  const c = [0, 1, 2].map((k) => (P.length ? (lo[k] + hi[k]) / 2 : 0));
  let r2 = 0;
  for (let i = 0; i < P.length; i += 3) r2 = Math.max(r2, (P[i] - c[0]) ** 2 + (P[i + 1] - c[1]) ** 2 + (P[i + 2] - c[2]) ** 2);
  return { center: c, radius: Math.sqrt(r2) };
}

function build({ source, mode, rule }) {
  if (source.positions) {
    dropBuilt();
    src = source;
  } else if (src?.id !== source.id) {
    throw new Error(`frames worker: mesh ${source.id} is not held`);
  }
  dropBuilt();
  const { positions: pos, uvs: uv, index } = src;
  const t0 = performance.now();
  if (mode === 'flat') {
    const r = computeFrames(pos, uv, index, { rule });
    const frameMs = performance.now() - t0;
    const n = 3 * r.triangles;
    const P = new Float32Array(3 * n);
    const U = new Float32Array(2 * n);
    const F = [0, 1, 2].map(() => new Float32Array(3 * n));
    const f = r.frames;
    for (let c = 0; c < n; c++) {
      const v = index ? index[c] : c;
      const o = 9 * ((c / 3) | 0);
      for (let k = 0; k < 3; k++) {
        P[3 * c + k] = pos[3 * v + k];
        F[0][3 * c + k] = f[o + k];
        F[1][3 * c + k] = f[o + 3 + k];
        F[2][3 * c + k] = f[o + 6 + k];
      }
      U[2 * c] = uv[2 * v];
      U[2 * c + 1] = uv[2 * v + 1];
    }
    built = { mode };
    const res = { P, U, F, index: null, sphere: boundingSphere(P), summary: summarize(f, r.status), frameMs };
    return [res, [P.buffer, U.buffer, ...F.map((a) => a.buffer)]];
  }
  const vf = vertexFrames(pos, uv, index, { rule, triangles: true });
  const frameMs = performance.now() - t0;
  const n = vf.vertices;
  const P = new Float32Array(3 * n);
  const U = new Float32Array(2 * n);
  const F = [0, 1, 2].map(() => new Float32Array(3 * n));
  const normals = new Float32Array(3 * n);
  const f = vf.frames;
  for (let v = 0; v < n; v++) {
    const w = vf.remap[v];
    for (let k = 0; k < 3; k++) {
      P[3 * v + k] = pos[3 * w + k];
      F[0][3 * v + k] = f[9 * v + k];
      F[1][3 * v + k] = f[9 * v + 3 + k];
      F[2][3 * v + k] = f[9 * v + 6 + k];
    }
    U[2 * v] = uv[2 * w];
    U[2 * v + 1] = uv[2 * w + 1];
    const l = Math.hypot(f[9 * v + 6], f[9 * v + 7], f[9 * v + 8]);
    for (let k = 0; k < 3; k++) normals[3 * v + k] = l > 0 ? f[9 * v + 6 + k] / l : k === 2 ? 1 : 0;
  }
  built = { mode, normals, vf: { indices: vf.indices, vertices: n }, rescaler: null };
  const res = { P, U, F, index: vf.indices.slice(), sphere: boundingSphere(P), summary: summarize(vf.triangleFrames, vf.status), frameMs };
  return [res, [P.buffer, U.buffer, ...F.map((a) => a.buffer), res.index.buffer]];
}

function rule({ rule }) {
  if (!built) throw new Error('frames worker: nothing built');
  const { positions: pos, uvs: uv, index } = src;
  const t0 = performance.now();
  let F2;
  if (built.mode === 'smooth') {
    built.rescaler ??= vertexRescaler(pos, uv, index, built.vf);
    const ba = built.rescaler.normalScales({ rule });
    const nrm = built.normals;
    F2 = new Float32Array(nrm.length);
    for (let v = 0; v < ba.length; v++) {
      F2[3 * v] = nrm[3 * v] * ba[v];
      F2[3 * v + 1] = nrm[3 * v + 1] * ba[v];
      F2[3 * v + 2] = nrm[3 * v + 2] * ba[v];
    }
  } else {
    const f = computeFrames(pos, uv, index, { rule }).frames;
    const t = f.length / 9;
    F2 = new Float32Array(9 * t);
    for (let i = 0; i < t; i++) {
      for (let c = 0; c < 3; c++) {
        F2[9 * i + 3 * c] = f[9 * i + 6];
        F2[9 * i + 3 * c + 1] = f[9 * i + 7];
        F2[9 * i + 3 * c + 2] = f[9 * i + 8];
      }
    }
  }
  return [{ F2, frameMs: performance.now() - t0 }, [F2.buffer]];
}

/** After a smooth build: the rescaler's corner weights while the page is idle, so the first rule change does not pay for them. */
function prepare() {
  try {
    if (built?.mode === 'smooth' && !built.rescaler) built.rescaler = vertexRescaler(src.positions, src.uvs, src.index, built.vf);
  } catch {
    // rule() makes it again and reports what is wrong.
  }
}

self.onmessage = async ({ data }) => {
  try {
    await ready;
    if (data.op !== 'build' && data.op !== 'rule') throw new Error(`frames worker: unknown request ${JSON.stringify(data.op)}`);
    const [res, transfer] = data.op === 'build' ? build(data) : rule(data);
    self.postMessage({ job: data.job, ...res }, transfer);
    if (data.op === 'build') setTimeout(prepare, 0);
  } catch (e) {
    self.postMessage({ job: data.job, error: String(e?.message ?? e) });
  }
};
