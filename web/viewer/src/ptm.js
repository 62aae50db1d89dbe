// Relightable textures for the viewer, all in one representation: up to
// sixteen RGB images of 8-bit coefficient planes with a per-plane affine
// dequantisation, value = byte/255 · mul[p] + add[p], plane p being channel
// p % 3 of image p / 3 (the relight/OpenLIME web layout's planes, whose
// (byte/255 − bias)·scale is mul = scale, add = −bias·scale).
//
//  * PTM RGB: image j holds basis coefficient j of R, G, B; relight's basis
//    order is 1, lu, lv, lu², lu·lv, lv² (HP's a5, a3, a4, a0, a2, a1).
//  * PTM LRGB: image 0 the base colour (raw bytes), images 1–2 the six
//    luminance coefficients; colour = luminance × base colour.
//  * HSH RGB: order² images (4, 9, 16), hemispherical harmonics of order
//    2, 3, 4 (relight's layout holds order 3).
//
// Sources: the relight layout (info.json + plane_N.jpg, decoded by the
// browser), and HP .ptm files (all four variants, JPEG-compressed ones
// included) and RTIViewer's HSH .rti files, decoded by texspace-rti's own
// readers compiled to WebAssembly (crates/texspace-wasm/src/textures.rs,
// fetched the first time such a file is opened).
//
// Texture orientation: lu along +s (right), lv along +t (up the image), as
// the project's texspace-rti crate; images are uploaded with flipY so that
// the top row is at t = 1.

import * as THREE from 'three';
import texturesWasmUrl from './generated/texspace_textures.wasm?url';

/** Colour models and bases, as the shader's uniforms spell them. */
export const BASIS = { ptm: 0, hsh: 1 };
export const COLOR = { rgb: 0, lrgb: 1 };
/** Most images a texture has (HSH order 4: sixteen terms). */
export const MAX_IMAGES = 16;

function planeTexture(image, { flipY }) {
  const tex = image instanceof THREE.Texture ? image : new THREE.Texture(image);
  tex.flipY = flipY;
  tex.colorSpace = THREE.NoColorSpace; // coefficients, not colours
  tex.wrapS = THREE.RepeatWrapping;
  tex.wrapT = THREE.ClampToEdgeWrapping;
  tex.magFilter = THREE.LinearFilter;
  tex.minFilter = THREE.LinearMipmapLinearFilter;
  tex.generateMipmaps = true;
  tex.anisotropy = 8;
  tex.needsUpdate = true;
  return tex;
}

/** Check and normalise a parsed info.json; returns {width, height, basis, color, nplanes, scale, bias}. */
export function parseInfo(info, name = 'info.json') {
  const fail = (m) => {
    throw new Error(`${name}: ${m}`);
  };
  if (!info || typeof info !== 'object') fail('not a JSON object');
  const type = String(info.type ?? '').toLowerCase();
  const colorspace = String(info.colorspace ?? '').toLowerCase();
  if (!(type in BASIS)) fail(`type ${JSON.stringify(info.type)} is not supported (expected "ptm" or "hsh")`);
  if (!(colorspace in COLOR)) fail(`colorspace ${JSON.stringify(info.colorspace)} is not supported (expected "rgb" or "lrgb")`);
  if (type === 'hsh' && colorspace !== 'rgb') fail('hsh is supported with colorspace "rgb" only');
  const nb = type === 'ptm' ? 6 : 9;
  const nplanes = colorspace === 'rgb' ? 3 * nb : 3 + nb;
  if (info.nplanes !== undefined && info.nplanes !== nplanes) fail(`nplanes is ${info.nplanes}, ${type}/${colorspace} needs ${nplanes}`);
  const mat = info.materials?.[0];
  if (!mat || !Array.isArray(mat.scale) || !Array.isArray(mat.bias)) fail('materials[0].scale and .bias are missing');
  if (mat.scale.length < nplanes || mat.bias.length < nplanes) fail(`materials[0] has ${mat.scale.length} scales and ${mat.bias.length} biases for ${nplanes} planes`);
  return {
    width: info.width,
    height: info.height,
    basis: BASIS[type],
    color: COLOR[colorspace],
    nplanes,
    scale: mat.scale.slice(0, nplanes).map(Number),
    bias: mat.bias.slice(0, nplanes).map(Number),
    type,
    colorspace,
  };
}

/**
 * Uniform values for a texture: per image a vec3 of `mul` and of `add`
 * (value = byte/255 · mul + add). `meta` gives either `mul`/`add` per plane,
 * or relight's `scale`/`bias` ((byte/255 − bias)·scale).
 */
function finish(meta, textures, label) {
  const nimg = Math.ceil(meta.nplanes / 3);
  const mul = [];
  const add = [];
  for (let j = 0; j < MAX_IMAGES; j++) {
    const m = new THREE.Vector3(1, 1, 1);
    const a = new THREE.Vector3(0, 0, 0);
    for (let c = 0; c < 3; c++) {
      const p = 3 * j + c;
      // LRGB base colour: the raw byte (as relight's renderer and texspace-rti).
      if (p >= meta.nplanes || (meta.color === COLOR.lrgb && p < 3)) continue;
      if (meta.mul) {
        m.setComponent(c, meta.mul[p]);
        a.setComponent(c, meta.add[p]);
      } else {
        m.setComponent(c, meta.scale[p]);
        a.setComponent(c, -meta.bias[p] * meta.scale[p]);
      }
    }
    mul.push(m);
    add.push(a);
  }
  const terms = meta.terms ?? (meta.basis === BASIS.ptm ? 6 : 9);
  return { ...meta, terms, nimg, textures, mul, add, label };
}

function loadImage(url) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error(`cannot decode ${url}`));
    img.src = url;
  });
}

/**
 * Load the relight/OpenLIME layout. `source`: a base URL (ending in "/") or a
 * list of File objects holding info.json and plane_N.jpg.
 */
export async function loadRelight(source) {
  let readInfo;
  let planeURL;
  let label;
  if (typeof source === 'string') {
    const base = source.endsWith('/') ? source : `${source}/`;
    readInfo = async () => {
      const r = await fetch(`${base}info.json`);
      if (!r.ok) throw new Error(`${base}info.json: HTTP ${r.status}`);
      return r.json();
    };
    planeURL = (j) => `${base}plane_${j}.jpg`;
    label = base;
  } else {
    const files = new Map([...source].map((f) => [f.name.toLowerCase(), f]));
    const info = files.get('info.json');
    if (!info) throw new Error('choose info.json together with its plane_N.jpg files');
    readInfo = async () => JSON.parse(await info.text());
    planeURL = (j) => {
      const f = files.get(`plane_${j}.jpg`);
      if (!f) throw new Error(`plane_${j}.jpg is missing (choose it together with info.json)`);
      return URL.createObjectURL(f);
    };
    label = 'info.json';
  }
  const meta = parseInfo(await readInfo());
  const nimg = Math.ceil(meta.nplanes / 3);
  const images = await Promise.all(Array.from({ length: nimg }, (_, j) => loadImage(planeURL(j))));
  images.forEach((img, j) => {
    if (img.naturalWidth !== meta.width || img.naturalHeight !== meta.height) {
      throw new Error(`plane_${j}.jpg is ${img.naturalWidth}×${img.naturalHeight}, info.json says ${meta.width}×${meta.height}`);
    }
  });
  return finish(meta, images.map((img) => planeTexture(img, { flipY: true })), `${label} (${meta.type} ${meta.colorspace}, ${meta.width}×${meta.height})`);
}

let texturesWasm = null;

/** texspace-rti's decoders (crates/texspace-wasm, feature `textures`), fetched once. */
function texturesModule() {
  // fetch + instantiate from bytes: any static server works, whatever
  // content type it gives .wasm files.
  texturesWasm ??= fetch(texturesWasmUrl)
    .then((r) => {
      if (!r.ok) throw new Error(`the texture decoders (${texturesWasmUrl}): HTTP ${r.status}`);
      return r.arrayBuffer();
    })
    .then((b) => WebAssembly.instantiate(b, {}))
    .then(({ instance }) => instance.exports)
    .catch((e) => {
      texturesWasm = null;
      throw e;
    });
  return texturesWasm;
}

/**
 * Decode an HP .ptm (PTM_FORMAT_RGB, _LRGB, _JPEG_RGB, _JPEG_LRGB) or an
 * RTIViewer HSH .rti (orders 2, 3, 4) with texspace-rti's readers in wasm.
 * `buffer`: the file's bytes; `name`: what errors call it. Anything else is
 * refused with a message naming the file.
 */
export async function decodeTextureFile(buffer, name) {
  const W = await texturesModule();
  const bytes = new Uint8Array(buffer);
  const nameBytes = new TextEncoder().encode(name);
  const p = W.ts_alloc(bytes.length);
  const q = W.ts_alloc(nameBytes.length);
  let meta;
  let planes;
  try {
    new Uint8Array(W.memory.buffer, p, bytes.length).set(bytes);
    new Uint8Array(W.memory.buffer, q, nameBytes.length).set(nameBytes);
    if (W.ts_texture_decode(p, bytes.length, q, nameBytes.length) !== 0) {
      throw new Error(new TextDecoder().decode(new Uint8Array(W.memory.buffer, W.ts_error_ptr(), W.ts_error_len())));
    }
    meta = JSON.parse(new TextDecoder().decode(new Uint8Array(W.memory.buffer, W.ts_texture_meta_ptr(), W.ts_texture_meta_len())));
    planes = new Uint8Array(W.memory.buffer, W.ts_texture_planes_ptr(), W.ts_texture_planes_len()).slice();
  } finally {
    W.ts_texture_release();
    W.ts_free(p, bytes.length);
    W.ts_free(q, nameBytes.length);
  }
  const { width: w, height: h } = meta;
  const n = 4 * w * h;
  // Rows are bottom first (texture order): no flip.
  const textures = Array.from({ length: meta.images }, (_, j) => planeTexture(new THREE.DataTexture(planes.subarray(j * n, (j + 1) * n), w, h, THREE.RGBAFormat), { flipY: false }));
  const m = {
    width: w,
    height: h,
    basis: BASIS[meta.basis],
    color: COLOR[meta.color],
    terms: meta.terms,
    nplanes: 3 * meta.images,
    mul: meta.mul,
    add: meta.add,
    type: meta.basis,
    colorspace: meta.color,
  };
  return finish(m, textures, `${name} (${meta.format}, ${w}×${h})`);
}

// ------------------------------------------------ the built-in texture

/** Smooth periodic value noise in [0, 1) (tileable with period `p` cells). */
function valueNoise(p, seed) {
  const lattice = new Float32Array(p * p);
  let s = seed >>> 0;
  for (let i = 0; i < lattice.length; i++) {
    s = (s * 1664525 + 1013904223) >>> 0;
    lattice[i] = s / 4294967296;
  }
  const at = (i, j) => lattice[(((j % p) + p) % p) * p + (((i % p) + p) % p)];
  const fade = (t) => t * t * (3 - 2 * t);
  return (x, y) => {
    const xi = Math.floor(x);
    const yi = Math.floor(y);
    const fx = fade(x - xi);
    const fy = fade(y - yi);
    const a = at(xi, yi) + (at(xi + 1, yi) - at(xi, yi)) * fx;
    const b = at(xi, yi + 1) + (at(xi + 1, yi + 1) - at(xi, yi + 1)) * fx;
    return a + (b - a) * fy;
  };
}

/** Text as a soft height field: white glyphs on black, rows top first. */
function textMask(w, h, text) {
  if (typeof document === 'undefined') return null;
  const c = document.createElement('canvas');
  c.width = w;
  c.height = h;
  const g = c.getContext('2d', { willReadFrequently: true });
  g.fillStyle = '#000';
  g.fillRect(0, 0, w, h);
  g.fillStyle = '#fff';
  g.textAlign = 'center';
  g.textBaseline = 'middle';
  g.font = `bold ${Math.round(h * 0.12)}px Georgia, 'DejaVu Serif', serif`;
  g.filter = `blur(${(2.5 * w) / 512}px)`;
  // Narrower than tall: the vase stretches the texture along s about 1.6×.
  g.setTransform(0.42, 0, 0, 1, 0.29 * w, 0);
  g.fillText(text, w / 2, h * 0.5);
  return g.getImageData(0, 0, w, h).data;
}

/**
 * A procedural bumpy PTM (RGB, relight layout, 8-bit planes): a band of
 * embossed lettering between rows of hemispherical studs and grooves over a
 * finely pitted glaze, Lambertian. The luminance of a texel with normal n
 * under the unit light (lu, lv, lw) is n·L with lw = sqrt(1 − lu² − lv²)
 * replaced by its least-squares quadratic on the disc, 16/15 − (4/5)(lu² + lv²),
 * so the coefficients are exact PTM terms: 1: (16/15)·nz, lu: nx, lv: ny,
 * lu² and lv²: −(4/5)·nz, lu·lv: 0 — times the albedo and a cavity term.
 */
export function proceduralPtm(size = 512) {
  const w = size;
  const h = size;
  const n = w * h;
  const height = new Float32Array(n);
  const albedo = new Float32Array(3 * n);
  const noise = valueNoise(64, 7);
  const noise2 = valueNoise(16, 11);
  const text = textMask(w, h, 'texspace');
  const cols = 12; // studs around (s wraps: keep it periodic)
  for (let y = 0; y < h; y++) {
    const t = (y + 0.5) / h; // row 0 = bottom (t = 0)
    for (let x = 0; x < w; x++) {
      const s = (x + 0.5) / w;
      let z = 0;
      // Two rows of studs above and below the lettering.
      for (const [tc, rad] of [
        [0.2, 0.05],
        [0.8, 0.05],
      ]) {
        const fx = (s * cols) % 1;
        const dx = (fx - 0.5) / cols;
        const dy = (t - tc) * 1;
        const r2 = (dx * dx + dy * dy) / (rad * rad);
        if (r2 < 1) z += 0.8 * rad * Math.sqrt(1 - r2);
      }
      // Grooves framing the band.
      for (const tc of [0.33, 0.67, 0.08, 0.92]) {
        const d = (t - tc) / 0.012;
        z -= 0.012 * Math.exp(-d * d);
      }
      // Lettering (the mask is top row first).
      const tm = text ? text[4 * ((h - 1 - y) * w + x)] / 255 : 0;
      z += 0.022 * tm;
      // Glaze: pits and ripples.
      z += 0.0012 * noise(s * 64, t * 64) + 0.003 * noise2(s * 16, t * 16);
      height[y * w + x] = z;
      // Albedo: terracotta with cream lettering and darker studs.
      const v = 0.85 + 0.3 * noise2(s * 16 + 3.1, t * 16);
      let r = 0.78 * v;
      let g = 0.42 * v;
      let b = 0.26 * v;
      r += (0.93 - r) * tm;
      g += (0.86 - g) * tm;
      b += (0.7 - b) * tm;
      albedo[3 * (y * w + x)] = r;
      albedo[3 * (y * w + x) + 1] = g;
      albedo[3 * (y * w + x) + 2] = b;
    }
  }
  // Normals (texture space s, t, u) by central differences; the height is
  // in units of the texture's width.
  const k = 1.0 * w; // slope gain
  const coef = Array.from({ length: 6 }, () => new Float32Array(3 * n));
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      const i = y * w + x;
      const hx = (height[y * w + ((x + 1) % w)] - height[y * w + ((x - 1 + w) % w)]) / (2 / w);
      const y1 = Math.min(h - 1, y + 1);
      const y0 = Math.max(0, y - 1);
      const hy = (height[y1 * w + x] - height[y0 * w + x]) / ((y1 - y0) / h);
      let nx = (-hx * k) / w;
      let ny = (-hy * k) / w;
      let nz = 1;
      const l = Math.hypot(nx, ny, nz);
      nx /= l;
      ny /= l;
      nz /= l;
      // Cavity: darker where the surface is below its neighbourhood.
      const cav = Math.min(1, Math.max(0.55, 1 + 4 * (height[i] - 0.25 * (height[y * w + ((x + 3) % w)] + height[y * w + ((x - 3 + w) % w)] + height[Math.min(h - 1, y + 3) * w + x] + height[Math.max(0, y - 3) * w + x]))));
      const terms = [(16 / 15) * nz, nx, ny, -0.8 * nz, 0, -0.8 * nz];
      for (let c = 0; c < 3; c++) {
        const a = albedo[3 * i + c] * cav;
        for (let j = 0; j < 6; j++) coef[j][3 * i + c] = a * terms[j];
      }
    }
  }
  // Quantise each plane (image j, channel c) with its own scale and bias.
  const scale = [];
  const bias = [];
  const textures = [];
  for (let j = 0; j < 6; j++) {
    const px = new Uint8Array(4 * n);
    for (let c = 0; c < 3; c++) {
      let mn = Infinity;
      let mx = -Infinity;
      for (let i = 0; i < n; i++) {
        const v = coef[j][3 * i + c];
        if (v < mn) mn = v;
        if (v > mx) mx = v;
      }
      const sc = mx > mn ? mx - mn : 1;
      scale[3 * j + c] = sc;
      bias[3 * j + c] = -mn / sc;
      for (let i = 0; i < n; i++) px[4 * i + c] = Math.round(((coef[j][3 * i + c] - mn) / sc) * 255);
    }
    for (let i = 0; i < n; i++) px[4 * i + 3] = 255;
    textures.push(planeTexture(new THREE.DataTexture(px, w, h, THREE.RGBAFormat), { flipY: false }));
  }
  const meta = { width: w, height: h, basis: BASIS.ptm, color: COLOR.rgb, nplanes: 18, scale, bias, type: 'ptm', colorspace: 'rgb' };
  return finish(meta, textures, `procedural PTM (rgb, ${w}×${h})`);
}
