// Built-in meshes and the glTF/OBJ loaders. Every mesh comes out as an
// indexed (or soup) BufferGeometry with `position` and `uv`, uv in the
// texture orientation of ptm.js (t up the image): OBJ already is; glTF's
// V-down texture coordinates are flipped (t = 1 − v) on load.

import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { mergeGeometries, mergeVertices } from 'three/examples/jsm/utils/BufferGeometryUtils.js';

/**
 * A vase (surface of revolution) whose uv wraps the square texture once
 * around and once up: the binding is anisotropic everywhere (the
 * circumference 2πr against the height 2), by a factor that follows the
 * profile — about 1.3 at the neck, 2.5 at the belly.
 */
export function vase(around = 128, up = 64) {
  const profile = (t) => 0.42 + 0.3 * Math.sin(Math.PI * (t * 1.15 - 0.05)) ** 2 * (1 - 0.35 * t) + 0.06 * Math.cos(6 * t);
  const pos = [];
  const uv = [];
  const idx = [];
  for (let j = 0; j <= up; j++) {
    const t = j / up;
    const y = -1 + 2 * t;
    const r = profile(t);
    for (let i = 0; i <= around; i++) {
      const s = i / around;
      const a = 2 * Math.PI * (s - 0.5); // s = 0.5 faces +z
      pos.push(r * Math.sin(a), y, r * Math.cos(a));
      uv.push(s, t);
    }
  }
  const row = around + 1;
  for (let j = 0; j < up; j++) {
    for (let i = 0; i < around; i++) {
      const a = j * row + i;
      idx.push(a, a + 1, a + row, a + 1, a + row + 1, a + row);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  g.setAttribute('uv', new THREE.Float32BufferAttribute(uv, 2));
  g.setIndex(idx);
  return g;
}

/**
 * A flat quad, 2 × 1.2, facing +z, whose uv map is one sheared, stretched
 * affine map (anisotropy ≈ 2.4): per-triangle and per-pixel frames must
 * agree on it (the browser test's comparison scene).
 */
export function quad() {
  const P = [
    [-1, -0.6, 0],
    [1, -0.6, 0],
    [1, 0.6, 0],
    [-1, 0.6, 0],
  ];
  // (s, t) = A·(x, y) + c with a shear.
  const uvOf = ([x, y]) => [0.5 + 0.42 * x + 0.12 * y, 0.5 + 0.05 * x + 0.8 * y];
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(P.flat(), 3));
  g.setAttribute('uv', new THREE.Float32BufferAttribute(P.map(uvOf).flat(), 2));
  g.setIndex([0, 1, 2, 0, 2, 3]);
  return g;
}

/**
 * The flat quad of \`texspace relight quad\`: the texture's aspect ratio,
 * height 1, in the z = 0 plane facing +z, uv (0, 0)–(1, 1) from the bottom
 * left: the scene in which the viewer's picture and texspace's software
 * renderer's can be compared (browser test).
 */
export function plane(texture) {
  const a = texture?.width && texture?.height ? texture.width / texture.height : 1;
  const x = a / 2;
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute([-x, -0.5, 0, x, -0.5, 0, x, 0.5, 0, -x, 0.5, 0], 3));
  g.setAttribute('uv', new THREE.Float32BufferAttribute([0, 0, 1, 0, 1, 1, 0, 1], 2));
  g.setIndex([0, 1, 2, 0, 2, 3]);
  return g;
}

export const BUILT_IN = { vase: () => vase(), quad: () => quad(), plane };

/** Centre and scale a geometry to fit a radius-1 sphere. */
export function normalise(geometry) {
  geometry.computeBoundingSphere();
  const { center, radius } = geometry.boundingSphere;
  geometry.translate(-center.x, -center.y, -center.z);
  if (radius > 0) geometry.scale(1 / radius, 1 / radius, 1 / radius);
  return geometry;
}

function collect(root, flipV, name) {
  const parts = [];
  // Why nothing was found, for the message.
  const seen = { meshes: 0, uv1Only: 0, linesWithUv: 0 };
  root.updateMatrixWorld(true);
  root.traverse((o) => {
    if ((o.isLine || o.isPoints) && o.geometry?.attributes?.uv) seen.linesWithUv++;
    if (!o.isMesh || !o.geometry?.attributes?.position) return;
    seen.meshes++;
    if (!o.geometry.attributes.uv) {
      if (o.geometry.attributes.uv1) seen.uv1Only++;
      return;
    }
    const g = o.geometry.clone();
    g.applyMatrix4(o.matrixWorld);
    // Keep position and uv only, as plain Float32 attributes.
    const out = new THREE.BufferGeometry();
    for (const attr of ['position', 'uv']) {
      const a = g.attributes[attr];
      const arr = new Float32Array(a.count * a.itemSize);
      for (let i = 0; i < a.count; i++) {
        arr[i * a.itemSize] = a.getX(i);
        arr[i * a.itemSize + 1] = a.getY(i);
        if (a.itemSize > 2) arr[i * a.itemSize + 2] = a.getZ(i);
      }
      if (attr === 'uv' && flipV) for (let i = 1; i < arr.length; i += 2) arr[i] = 1 - arr[i];
      out.setAttribute(attr, new THREE.BufferAttribute(arr, a.itemSize));
    }
    if (g.index) out.setIndex(new THREE.BufferAttribute(Uint32Array.from(g.index.array), 1));
    else out.setIndex([...Array(out.attributes.position.count).keys()]);
    parts.push(out);
  });
  if (!parts.length) {
    const why = [];
    if (seen.uv1Only) why.push(`${seen.uv1Only} triangle mesh(es) have texture coordinates only in TEXCOORD_1; the viewer reads TEXCOORD_0`);
    if (seen.linesWithUv) why.push(`${seen.linesWithUv} lines or points primitive(s) have texture coordinates, but only triangles can be relit`);
    if (!seen.meshes && !seen.linesWithUv) why.push('it has no triangle mesh');
    else if (!why.length) why.push(`none of its ${seen.meshes} triangle mesh(es) has texture coordinates (TEXCOORD_0 / vt)`);
    throw new Error(`${name}: nothing to relight: ${why.join('; ')}`);
  }
  return normalise(parts.length === 1 ? parts[0] : mergeGeometries(parts, false));
}

/**
 * Check an OBJ's face lines before three's OBJLoader reads them (it turns an
 * index past the end into NaN coordinates without a word): every position
 * and texture-coordinate index of every face must name an existing entry
 * (1-based, or negative relative to the entries so far).
 */
export function checkObj(text, name) {
  let v = 0;
  let vt = 0;
  let line = 0;
  for (const raw of text.split('\n')) {
    line++;
    const l = raw.trim();
    if (l.startsWith('v ')) v++;
    else if (l.startsWith('vt ')) vt++;
    else if (l.startsWith('f ')) {
      for (const corner of l.slice(2).trim().split(/\s+/)) {
        const [pi, ti] = corner.split('/');
        for (const [s, count, what] of [
          [pi, v, 'vertex'],
          [ti, vt, 'texture coordinate'],
        ]) {
          if (s === undefined || s === '') continue;
          const k = Number(s);
          const at = k < 0 ? count + k + 1 : k;
          if (!Number.isInteger(k) || k === 0 || at < 1 || at > count) {
            throw new Error(`${name} line ${line}: face corner "${corner}" names ${what} ${s}, but the file has ${count} ${what === 'vertex' ? 'vertices' : 'texture coordinates'} before that line`);
          }
        }
      }
    }
  }
}

/**
 * Check a .glb's container (glTF 2.0 binary: 12-byte header, a JSON chunk,
 * an optional BIN chunk) before three's loader parses it, so that a corrupt
 * or truncated file gets a message that says which, not a JSON SyntaxError
 * full of binary (or nothing).
 */
export function checkGlb(buffer, name) {
  const n = buffer.byteLength;
  if (n < 20) throw new Error(`${name}: truncated: ${n} bytes, a .glb needs at least a 12-byte header and a chunk header`);
  const d = new DataView(buffer);
  const magic = String.fromCharCode(d.getUint8(0), d.getUint8(1), d.getUint8(2), d.getUint8(3));
  if (magic !== 'glTF') throw new Error(`${name}: not a binary glTF file (it does not start with "glTF")`);
  const version = d.getUint32(4, true);
  if (version !== 2) throw new Error(`${name}: glTF version ${version}; only version 2 is read`);
  const length = d.getUint32(8, true);
  if (length > n) throw new Error(`${name}: truncated: the header says ${length} bytes, the file has ${n}`);
  let pos = 12;
  let chunk = 0;
  while (pos < length) {
    if (pos + 8 > length) throw new Error(`${name}: corrupt: chunk ${chunk} header at byte ${pos} runs past the end (${length} bytes)`);
    const len = d.getUint32(pos, true);
    const type = d.getUint32(pos + 4, true);
    if (pos + 8 + len > length) throw new Error(`${name}: ${length < n ? 'corrupt' : 'truncated'}: chunk ${chunk} (${len} bytes at byte ${pos + 8}) runs past the end of the file (${length} bytes)`);
    if (chunk === 0) {
      if (type !== 0x4e4f534a) throw new Error(`${name}: corrupt: the first chunk is not JSON (type 0x${type.toString(16)})`);
      const text = new TextDecoder().decode(new Uint8Array(buffer, pos + 8, len));
      try {
        JSON.parse(text);
      } catch (e) {
        throw new Error(`${name}: corrupt: the JSON chunk (${len} bytes) is not valid JSON (${String(e.message).slice(0, 80).replace(/[^\x20-\x7e]/g, '?')})`);
      }
    }
    pos += 8 + len;
    chunk++;
  }
}

/**
 * Load a mesh from files (a .glb, a .gltf with its .bin/images, or an .obj)
 * or a URL. Returns a BufferGeometry with position and uv.
 */
export async function loadMesh(source) {
  const manager = new THREE.LoadingManager();
  let bytes;
  let name;
  if (typeof source === 'string') {
    name = source.split('/').pop();
    const r = await fetch(source);
    if (!r.ok) throw new Error(`${name}: HTTP ${r.status}`);
    bytes = await r.arrayBuffer();
    const base = source.slice(0, source.length - name.length);
    manager.setURLModifier((u) => (/^(blob:|data:|[a-z]+:\/\/|\/)/i.test(u) ? u : base + u));
  } else {
    const files = [...source];
    const main = files.find((f) => /\.(glb|gltf|obj)$/i.test(f.name));
    if (!main) throw new Error(`choose a .glb, .gltf or .obj file (got ${files.map((f) => f.name).join(', ')})`);
    const blobs = new Map(files.map((f) => [f.name, URL.createObjectURL(f)]));
    manager.setURLModifier((u) => blobs.get(decodeURIComponent(u.split('/').pop())) ?? u);
    name = main.name;
    bytes = await main.arrayBuffer();
  }
  const ext = name.split('.').pop().toLowerCase();
  if (ext === 'obj') {
    const text = new TextDecoder().decode(bytes);
    checkObj(text, name);
    const root = new OBJLoader(manager).parse(text);
    const g = collect(root, false, name);
    // OBJ loads as a soup; weld equal (position, uv) corners so that smooth
    // frames can average.
    g.deleteAttribute('normal');
    return { geometry: mergeVertices(g, 1e-6), name };
  }
  if (ext === 'glb' || ext === 'gltf') {
    let data = bytes;
    if (ext === 'glb') checkGlb(bytes, name);
    else {
      data = new TextDecoder().decode(bytes);
      try {
        JSON.parse(data);
      } catch (e) {
        throw new Error(`${name}: not valid JSON (${String(e.message).slice(0, 80).replace(/[^\x20-\x7e]/g, '?')})`);
      }
    }
    let gltf;
    try {
      gltf = await new GLTFLoader(manager).parseAsync(data, '');
    } catch (e) {
      throw new Error(`${name}: ${e?.message ?? e}`);
    }
    return { geometry: collect(gltf.scene, true, name), name };
  }
  throw new Error(`${name}: not a .glb, .gltf or .obj file`);
}
