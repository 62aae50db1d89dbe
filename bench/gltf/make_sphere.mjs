// A normal-mapped UV sphere for the whole-file benchmarks, written as a
// `.glb` (POSITION, NORMAL, TEXCOORD_0, u32 indices, a material whose
// normalTexture is an embedded 4×4 PNG), a binary little-endian `.ply` and
// an `.obj` of the same triangles. Generated, never committed.
//
//   node bench/gltf/make_sphere.mjs OUT_DIR [STACKS]
//
// STACKS s (default 700) gives s stacks × 2s segments: 4s² − 4s triangles
// (one per quad in the two polar rows, so none is degenerate), (s+1)(2s+1)
// vertices; s = 700 is 1,957,200 triangles and 982,101 vertices, about the
// 1.96M-triangle, 55 MB sphere of issue 12. `s` runs 0 → 1 over one half of
// the sphere and back over the other, so half the triangles are mirrored
// and the vertices on the two mirror meridians are split by any tangent
// generator (as real assets with mirrored UVs are). Positions carry a
// seeded ±0.02 % radial jitter (a few % of an edge at s = 700, so neighbouring
// faces stay within a few degrees); NORMAL is the unjittered sphere normal.
import { writeFileSync, mkdirSync } from "node:fs";
import { deflateSync } from "node:zlib";
import { join } from "node:path";

const [outDir = "bench/out/gltf", stacksArg = "700"] = process.argv.slice(2);
const s = Number.parseInt(stacksArg, 10);
if (!(s >= 2)) throw new Error(`STACKS must be an integer >= 2, got ${stacksArg}`);
const segs = 2 * s;
mkdirSync(outDir, { recursive: true });

const nv = (s + 1) * (segs + 1);
const pos = new Float32Array(3 * nv);
const nrm = new Float32Array(3 * nv);
const uv = new Float32Array(2 * nv);
let seed = 12345;
const rand = () => {
  // xorshift32, seeded: the same file every run.
  seed ^= seed << 13; seed >>>= 0;
  seed ^= seed >>> 17;
  seed ^= seed << 5; seed >>>= 0;
  return seed / 4294967296;
};
for (let j = 0, v = 0; j <= s; j++) {
  const theta = (Math.PI * j) / s;
  const st = j === 0 || j === s ? 0 : Math.sin(theta);
  const ct = j === 0 ? 1 : j === s ? -1 : Math.cos(theta);
  for (let i = 0; i <= segs; i++, v++) {
    const phi = (2 * Math.PI * i) / segs;
    const n = [st * Math.cos(phi), st * Math.sin(phi), ct];
    const r = 1 + 0.0002 * (2 * rand() - 1);
    for (let k = 0; k < 3; k++) {
      pos[3 * v + k] = r * n[k];
      nrm[3 * v + k] = n[k];
    }
    const f = i / segs;
    uv[2 * v] = f <= 0.5 ? 2 * f : 2 - 2 * f;
    uv[2 * v + 1] = j / s; // glTF: V down (t = 0 at the north pole, the top of the image)
  }
}
const w = segs + 1;
const nt = 4 * s * s - 4 * s;
const idx = new Uint32Array(3 * nt);
let t = 0;
for (let j = 0; j < s; j++) {
  for (let i = 0; i < segs; i++) {
    const a = j * w + i;
    if (j !== 0) { idx.set([a, a + w + 1, a + 1], 3 * t); t++; }
    if (j !== s - 1) { idx.set([a, a + w, a + w + 1], 3 * t); t++; }
  }
}
if (t !== nt) throw new Error(`internal: ${t} triangles, expected ${nt}`);

// A 4×4 RGB PNG of flat normals (128, 128, 255).
function crc32(buf) {
  let c = ~0;
  for (const b of buf) {
    c ^= b;
    for (let k = 0; k < 8; k++) c = (c >>> 1) ^ (0xedb88320 & -(c & 1));
  }
  return ~c >>> 0;
}
function chunk(type, data) {
  const head = Buffer.alloc(8);
  head.writeUInt32BE(data.length, 0);
  head.write(type, 4, "ascii");
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(Buffer.concat([head.subarray(4), data])), 0);
  return Buffer.concat([head, data, crc]);
}
const ihdr = Buffer.alloc(13);
ihdr.writeUInt32BE(4, 0);
ihdr.writeUInt32BE(4, 4);
ihdr.set([8, 2, 0, 0, 0], 8);
const raw = Buffer.alloc(4 * (1 + 4 * 3));
for (let y = 0; y < 4; y++) for (let x = 0; x < 4; x++) raw.set([128, 128, 255], y * 13 + 1 + 3 * x);
const png = Buffer.concat([
  Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]),
  chunk("IHDR", ihdr),
  chunk("IDAT", deflateSync(raw)),
  chunk("IEND", Buffer.alloc(0)),
]);

// The .glb.
const parts = [];
let off = 0;
const views = [];
function addView(bytes, target) {
  const pad = (4 - (off % 4)) % 4;
  if (pad) { parts.push(Buffer.alloc(pad)); off += pad; }
  views.push({ buffer: 0, byteOffset: off, byteLength: bytes.byteLength, ...(target ? { target } : {}) });
  parts.push(Buffer.from(bytes.buffer, bytes.byteOffset, bytes.byteLength));
  off += bytes.byteLength;
  return views.length - 1;
}
const bounds = (a, n) => {
  const min = Array(n).fill(Infinity), max = Array(n).fill(-Infinity);
  for (let i = 0; i < a.length; i++) {
    const k = i % n;
    if (a[i] < min[k]) min[k] = a[i];
    if (a[i] > max[k]) max[k] = a[i];
  }
  return { min, max };
};
const vPos = addView(pos, 34962), vNrm = addView(nrm, 34962), vUv = addView(uv, 34962);
const vIdx = addView(idx, 34963);
const vPng = addView(png);
const doc = {
  asset: { version: "2.0", generator: "texspace bench/gltf/make_sphere.mjs" },
  scene: 0,
  scenes: [{ nodes: [0] }],
  nodes: [{ mesh: 0, name: "sphere" }],
  meshes: [{ name: "sphere", primitives: [{ attributes: { POSITION: 0, NORMAL: 1, TEXCOORD_0: 2 }, indices: 3, material: 0 }] }],
  materials: [{ name: "normal-mapped", normalTexture: { index: 0 }, pbrMetallicRoughness: { metallicFactor: 0, roughnessFactor: 0.5 } }],
  textures: [{ source: 0, sampler: 0 }],
  samplers: [{ magFilter: 9729, minFilter: 9987 }],
  images: [{ bufferView: vPng, mimeType: "image/png" }],
  accessors: [
    { bufferView: vPos, componentType: 5126, count: nv, type: "VEC3", ...bounds(pos, 3) },
    { bufferView: vNrm, componentType: 5126, count: nv, type: "VEC3" },
    { bufferView: vUv, componentType: 5126, count: nv, type: "VEC2" },
    { bufferView: vIdx, componentType: 5125, count: 3 * nt, type: "SCALAR" },
  ],
  bufferViews: views,
  buffers: [{ byteLength: off }],
};
let bin = Buffer.concat(parts);
if (bin.length % 4) bin = Buffer.concat([bin, Buffer.alloc(4 - (bin.length % 4))]);
doc.buffers[0].byteLength = bin.length;
let json = Buffer.from(JSON.stringify(doc));
if (json.length % 4) json = Buffer.concat([json, Buffer.alloc(4 - (json.length % 4), 0x20)]);
const header = Buffer.alloc(12);
header.write("glTF", 0, "ascii");
header.writeUInt32LE(2, 4);
header.writeUInt32LE(12 + 8 + json.length + 8 + bin.length, 8);
const chunkHead = (len, type) => {
  const b = Buffer.alloc(8);
  b.writeUInt32LE(len, 0);
  b.write(type, 4, "ascii");
  return b;
};
const glbPath = join(outDir, "sphere.glb");
writeFileSync(glbPath, Buffer.concat([header, chunkHead(json.length, "JSON"), json, chunkHead(bin.length, "BIN\0"), bin]));

// Binary PLY (V up: v = 1 − t) with normals.
const plyHead = Buffer.from(
  `ply\nformat binary_little_endian 1.0\nelement vertex ${nv}\n` +
    "property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n" +
    `property float s\nproperty float t\nelement face ${nt}\nproperty list uchar uint vertex_indices\nend_header\n`,
);
const vb = Buffer.alloc(32 * nv);
for (let v = 0; v < nv; v++) {
  for (let k = 0; k < 3; k++) vb.writeFloatLE(pos[3 * v + k], 32 * v + 4 * k);
  for (let k = 0; k < 3; k++) vb.writeFloatLE(nrm[3 * v + k], 32 * v + 12 + 4 * k);
  vb.writeFloatLE(uv[2 * v], 32 * v + 24);
  vb.writeFloatLE(1 - uv[2 * v + 1], 32 * v + 28);
}
const fb = Buffer.alloc(13 * nt);
for (let f = 0; f < nt; f++) {
  fb[13 * f] = 3;
  for (let k = 0; k < 3; k++) fb.writeUInt32LE(idx[3 * f + k], 13 * f + 1 + 4 * k);
}
writeFileSync(join(outDir, "sphere.ply"), Buffer.concat([plyHead, vb, fb]));

// OBJ (V up), v/vt/vn sharing one index.
const lines = [];
const num = (x) => (Math.abs(x) < 5e-7 ? "0" : x.toPrecision(7));
for (let v = 0; v < nv; v++) lines.push(`v ${num(pos[3 * v])} ${num(pos[3 * v + 1])} ${num(pos[3 * v + 2])}`);
for (let v = 0; v < nv; v++) lines.push(`vt ${num(uv[2 * v])} ${num(1 - uv[2 * v + 1])}`);
for (let v = 0; v < nv; v++) lines.push(`vn ${num(nrm[3 * v])} ${num(nrm[3 * v + 1])} ${num(nrm[3 * v + 2])}`);
for (let f = 0; f < nt; f++) {
  const c = [0, 1, 2].map((k) => idx[3 * f + k] + 1);
  lines.push(`f ${c[0]}/${c[0]}/${c[0]} ${c[1]}/${c[1]}/${c[1]} ${c[2]}/${c[2]}/${c[2]}`);
}
writeFileSync(join(outDir, "sphere.obj"), lines.join("\n") + "\n");
console.log(`${outDir}: sphere.glb, sphere.ply, sphere.obj: ${nt} triangles, ${nv} vertices`);
