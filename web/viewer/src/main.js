// texspace viewer: a relightable texture on a mesh, the light carried into
// texture space per triangle (flat), per vertex (smooth) or per pixel.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { init, computeFrames, vertexFrames, anisotropy, RULES, STATUS } from 'texspace';
import { relightMaterial, setTexture } from './material.js';
import { proceduralPtm, loadRelight, decodeTextureFile } from './ptm.js';
import { BUILT_IN, loadMesh, vase } from './meshes.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);

// ------------------------------------------------ renderer, scene, camera
const view = $('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
renderer.setClearColor(0x15171b);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(35, 1, 0.05, 100);
const controls = new OrbitControls(camera, renderer.domElement);
controls.mouseButtons = { LEFT: null, MIDDLE: THREE.MOUSE.DOLLY, RIGHT: THREE.MOUSE.ROTATE };
controls.enableDamping = false;
// Phones: one finger moves the light (as the mouse's left button), two turn
// and zoom.
controls.touches = { ONE: null, TWO: THREE.TOUCH.DOLLY_ROTATE };
controls.addEventListener('change', () => requestRender());

const material = relightMaterial();
const mesh = new THREE.Mesh(new THREE.BufferGeometry(), material);
scene.add(mesh);

// ------------------------------------------------ state
const state = {
  mode: params.get('mode') ?? 'smooth', // flat | smooth | pixel
  rule: params.get('rule') ?? 'estimate', // a RULES name or 'fixed'
  fixed: 1,
  depthLog2: 0,
  overlay: params.get('overlay') === '1',
  exposure: 1,
  fill: 0.06, // the dim fill light (a fraction of the texture lit from +u)
  scene: 'vase',
  textureLoads: 0, // textures bound so far (a reload counts)
  meshLoads: 0, // mesh files loaded so far
  // Light in camera space: (x right, y up, z towards the viewer).
  light: new THREE.Vector3(-0.5, 0.4, 0).setZ(Math.sqrt(1 - 0.5 * 0.5 - 0.4 * 0.4)),
  source: null, // { geometry (indexed, position + uv), name }
  summary: '',
  frameMs: 0,
};
let texture = null;
let frameCount = 0;

function ruleValue() {
  return state.rule === 'fixed' ? state.fixed : state.rule;
}

// ------------------------------------------------ frames → attributes

/**
 * Per-corner frame rows: \`F[r][3c..3c+3]\` = row r of corner c's frame
 * (corner c = 3t + k of triangle t). \`rows\` picks which rows to write.
 * Flat: the triangle's frame; smooth: the frame of output vertex
 * r.indices[c] (the core re-indexes: vertices split at mirror boundaries).
 */
function framesPerCorner(mode, src, opts, F, rows) {
  const pos = src.attributes.position.array;
  const uv = src.attributes.uv.array;
  const index = src.index ? src.index.array : null;
  const n = index ? index.length : pos.length / 3;
  let r;
  let vf;
  let vix = null;
  const timings = {};
  opts = { ...opts, timings };
  const t0 = performance.now();
  if (mode === 'smooth') {
    r = vertexFrames(pos, uv, index, opts);
    vf = r.frames;
    vix = r.indices;
    r = { frames: r.triangleFrames, status: r.status };
  } else {
    r = computeFrames(pos, uv, index, opts);
    vf = r.frames;
  }
  timings.wasmCall = performance.now() - t0;
  const t1 = performance.now();
  for (const row of rows) {
    const f = F[row];
    for (let c = 0; c < n; c++) {
      const o = 9 * (vix ? vix[c] : (c / 3) | 0) + 3 * row;
      f[3 * c] = vf[o];
      f[3 * c + 1] = vf[o + 1];
      f[3 * c + 2] = vf[o + 2];
    }
  }
  timings.corners = performance.now() - t1;
  state.timings = timings;
  return r;
}

/** Expand an indexed geometry to a soup and attach frame rows per corner (mode 'flat' or 'smooth'). */
function buildRenderGeometry(mode) {
  const src = state.source.geometry;
  const pos = src.attributes.position.array;
  const uv = src.attributes.uv.array;
  const index = src.index ? src.index.array : null;
  const opts = { rule: ruleValue(), depth: 2 ** state.depthLog2 };
  const t0 = performance.now();
  const tcount = index ? index.length / 3 : pos.length / 9;
  const n = 3 * tcount;
  const F = [new Float32Array(3 * n), new Float32Array(3 * n), new Float32Array(3 * n)];
  const { frames: triFrames, status } = framesPerCorner(mode, src, opts, F, [0, 1, 2]);
  state.frameMs = performance.now() - t0;
  const P = new Float32Array(3 * n);
  const U = new Float32Array(2 * n);
  for (let c = 0; c < n; c++) {
    const v = index ? index[c] : c;
    P[3 * c] = pos[3 * v];
    P[3 * c + 1] = pos[3 * v + 1];
    P[3 * c + 2] = pos[3 * v + 2];
    U[2 * c] = uv[2 * v];
    U[2 * c + 1] = uv[2 * v + 1];
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(P, 3));
  g.setAttribute('uv', new THREE.BufferAttribute(U, 2));
  F.forEach((f, r) => g.setAttribute(`frame${r}`, new THREE.BufferAttribute(f, 3)));
  g.computeBoundingSphere();
  mesh.geometry.dispose();
  mesh.geometry = g;

  // Summary for the panel.
  const counts = {};
  status.forEach((s) => (counts[s] = (counts[s] ?? 0) + 1));
  let mirrored = 0;
  for (let t = 0; t < tcount; t++) {
    if (status[t] !== 0) continue;
    const m = triFrames.subarray(9 * t, 9 * t + 9);
    const det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
    if (det < 0) mirrored++;
  }
  const an = anisotropy(triFrames).filter((_, t) => status[t] === 0).sort();
  const median = an.length ? an[an.length >> 1] : 1;
  const bad = Object.entries(counts).filter(([s]) => s !== '0').map(([s, c]) => `${c.toLocaleString()} ${statusWords(Number(s))}`).join(', ');
  state.summary =
    `${state.source.name}: ${tcount.toLocaleString()} triangles, ${(counts[0] ?? 0).toLocaleString()} ok` +
    `${bad ? ` (${bad})` : ''}, ${mirrored} mirrored\n` +
    `anisotropy median ${median.toFixed(2)}, max ${an.length ? an[an.length - 1].toFixed(2) : '–'}\n` +
    `frames: ${state.frameMs.toFixed(1)} ms (wasm${mode === 'smooth' ? ', per triangle + per vertex' : ''})`;
  built = { source: state.source, mode, rule: opts.rule, depth: opts.depth, allOk: (counts[0] ?? 0) === tcount };
}

/** What the attribute frames were built from: {source, mode, rule, depth}. */
let built = null;

/**
 * Bring the frames up to date with the least work: a new mesh or a change
 * between flat and smooth rebuilds; a new rule recomputes the frames and
 * writes only the third row ((b/a)·n̂: rows 0 and 1 do not depend on the
 * rule); a new depth multiplies the third row by the ratio; per-pixel
 * frames need no CPU frames (the attributes stay as they are and are
 * brought up to date when an attribute mode comes back).
 */
function syncFrames() {
  const attrMode = state.mode === 'pixel' ? (built && built.source === state.source ? built.mode : 'flat') : state.mode;
  const depth = 2 ** state.depthLog2;
  if (!built || built.source !== state.source || built.mode !== attrMode) {
    buildRenderGeometry(attrMode);
    state.shaderRule = state.mode === 'flat' && built.allOk && ruleValue() !== 'isotropic';
    return 'rebuilt';
  }
  // Flat frames of a mesh without degenerate triangles: the shader takes
  // b/a from rows 0 and 1 for every rule but isotropic (which needs the
  // triangle's edges); row 2's direction is all it uses of the attribute.
  state.shaderRule = state.mode === 'flat' && built.allOk && ruleValue() !== 'isotropic';
  if (state.mode === 'pixel' || state.shaderRule) return 'uniforms only';
  const F = [0, 1, 2].map((r) => mesh.geometry.attributes[`frame${r}`]);
  if (built.rule !== ruleValue()) {
    framesPerCorner(built.mode, state.source.geometry, { rule: ruleValue(), depth }, F.map((a) => a.array), [2]);
    built.rule = ruleValue();
    built.depth = depth;
    F[2].needsUpdate = true;
    return 'third row recomputed';
  }
  if (built.depth !== depth) {
    const f = F[2].array;
    const k = depth / built.depth;
    for (let i = 0; i < f.length; i++) f[i] *= k;
    built.depth = depth;
    F[2].needsUpdate = true;
    return 'third row rescaled';
  }
  return 'uniforms only';
}

/** A status code (SPEC §6, texspace's STATUS flags) in words, for the panel. */
function statusWords(code) {
  const words = [];
  if (code & STATUS.DEGENERATE_POSITIONS) words.push('zero area in space');
  if (code & STATUS.DEGENERATE_UVS) words.push('zero area in uv');
  if (code & STATUS.NON_FINITE) words.push('non-finite input');
  if (code & STATUS.OUT_OF_RANGE) words.push('frame out of float range');
  return `${words.join(' and ') || 'unknown'} (status ${code}: no frame)`;
}

function updateUniforms() {
  const u = material.uniforms;
  u.uFrameMode.value = state.mode === 'pixel' ? 1 : 0;
  u.uShaderRule.value = !!state.shaderRule;
  u.uRule.value = state.rule === 'fixed' ? 7 : RULES.indexOf(state.rule);
  u.uFixed.value = state.fixed;
  u.uDepth.value = 2 ** state.depthLog2;
  u.uOverlay.value = state.overlay;
  u.uExposure.value = state.exposure;
  u.uAmbient.value = state.fill;
}

// ------------------------------------------------ rendering

let renderQueued = false;
let renderWaiters = [];
function requestRender() {
  if (renderQueued) return;
  renderQueued = true;
  requestAnimationFrame(renderNow);
}

function resize() {
  const w = view.clientWidth;
  const h = view.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
}

function renderNow() {
  renderQueued = false;
  resize();
  camera.updateMatrixWorld();
  // The light is held in camera space; the mesh has no transform, so the
  // world direction is the object-space direction the frames need.
  material.uniforms.uLight.value.copy(state.light).applyQuaternion(camera.quaternion).normalize();
  renderer.render(scene, camera);
  frameCount++;
  document.body.dataset.frames = String(frameCount);
  drawDisc();
  const w = renderWaiters;
  renderWaiters = [];
  w.forEach((f) => f());
}

function nextFrame() {
  return new Promise((resolve) => {
    renderWaiters.push(resolve);
    requestRender();
  });
}

// ------------------------------------------------ the light

const disc = $('disc');
function drawDisc() {
  const g = disc.getContext('2d');
  const { width: w, height: h } = disc;
  const r = w / 2 - 6;
  g.clearRect(0, 0, w, h);
  const grad = g.createRadialGradient(w / 2, h / 2, 0, w / 2, h / 2, r);
  grad.addColorStop(0, '#3a4150');
  grad.addColorStop(1, '#20242b');
  g.fillStyle = grad;
  g.beginPath();
  g.arc(w / 2, h / 2, r, 0, 2 * Math.PI);
  g.fill();
  g.strokeStyle = '#4a5262';
  for (const e of [30, 60]) {
    g.beginPath();
    g.arc(w / 2, h / 2, r * Math.cos((e * Math.PI) / 180), 0, 2 * Math.PI);
    g.stroke();
  }
  const x = w / 2 + state.light.x * r;
  const y = h / 2 - state.light.y * r;
  g.fillStyle = '#ffd66b';
  g.beginPath();
  g.arc(x, y, 6, 0, 2 * Math.PI);
  g.fill();
  const elev = (Math.asin(Math.min(1, state.light.z)) * 180) / Math.PI;
  const az = (Math.atan2(state.light.y, state.light.x) * 180) / Math.PI;
  $('lightText').textContent = `elevation ${elev.toFixed(0)}°, azimuth ${az.toFixed(0)}° (view space)`;
}

function setLightXY(x, y) {
  let r = Math.hypot(x, y);
  if (r > 1) {
    x /= r;
    y /= r;
    r = 1;
  }
  state.light.set(x, y, Math.sqrt(Math.max(0, 1 - r * r)));
  requestRender();
}

function dragLight(el, toXY) {
  let active = false;
  el.addEventListener('pointerdown', (e) => {
    // A second finger starts a turn or a pinch: the light stays.
    if (!e.isPrimary) active = false;
    if (e.button !== 0 || !e.isPrimary) return;
    active = true;
    el.setPointerCapture(e.pointerId);
    setLightXY(...toXY(e));
  });
  el.addEventListener('pointermove', (e) => active && e.isPrimary && setLightXY(...toXY(e)));
  el.addEventListener('pointerup', () => (active = false));
  el.addEventListener('pointercancel', () => (active = false));
}
dragLight(renderer.domElement, (e) => {
  const r = renderer.domElement.getBoundingClientRect();
  const s = 0.5 * Math.min(r.width, r.height);
  return [(e.clientX - r.left - r.width / 2) / s, -(e.clientY - r.top - r.height / 2) / s];
});
dragLight(disc, (e) => {
  const r = disc.getBoundingClientRect();
  const s = r.width / 2 - 6;
  return [(e.clientX - r.left - r.width / 2) / s, -(e.clientY - r.top - r.height / 2) / s];
});
renderer.domElement.addEventListener('contextmenu', (e) => e.preventDefault());

// ------------------------------------------------ scenes and files

const CAMERAS = {
  vase: { pos: [0, 0.55, 4.6], target: [0, 0, 0] },
  quad: { pos: [0, 0, 3.2], target: [0, 0, 0] },
  // Straight down the plane's normal, up +y: view space is world space, as
  // for \`texspace relight quad\` (its orthographic camera looks down −z).
  plane: { pos: [0, 0, 2.6], target: [0, 0, 0] },
  file: { pos: [0, 0.3, 3.4], target: [0, 0, 0] },
};

function setCamera(name) {
  const c = CAMERAS[name];
  camera.position.set(...c.pos);
  camera.up.set(0, 1, 0);
  controls.target.set(...c.target);
  controls.update();
}

/**
 * An error shows in the panel and as a banner over the viewport (a failed
 * load must not look like success while the canvas keeps the previous
 * scene); \`null\` clears both.
 */
function showError(e, what = '') {
  const msg = e ? `${what}${String(e.message ?? e)}` : '';
  $('error').textContent = msg;
  $('viewError').textContent = msg ? `${msg}\n(the picture is the previous scene)` : '';
  $('viewError').hidden = !msg;
  if (e) console.warn(e);
}

function refresh() {
  try {
    const t0 = performance.now();
    const what = syncFrames();
    updateUniforms();
    state.lastChange = { what, ms: performance.now() - t0, timings: state.timings };
    $('info').textContent = `${state.summary}\ntexture: ${texture?.label ?? '–'}\nlast change: ${what}, ${state.lastChange.ms.toFixed(0)} ms`;
    showError(null);
  } catch (e) {
    showError(e);
  }
  requestRender();
}

// ?vase=AROUNDxUP: a finer vase (2·around·up triangles; the benchmark's
// 1.8M-triangle mesh is 1200x750).
const vaseSize = /^(\d{1,4})x(\d{1,4})$/.exec(params.get('vase') ?? '');

function useScene(name) {
  state.scene = name;
  const g = name === 'vase' && vaseSize ? vase(Number(vaseSize[1]), Number(vaseSize[2])) : BUILT_IN[name](texture);
  state.source = { geometry: g, name: `built-in ${name}` };
  $('scene').value = name;
  setCamera(name);
  refresh();
}

async function useMeshFiles(files) {
  try {
    const { geometry, name } = await loadMesh(files);
    state.source = { geometry, name };
    state.scene = 'file';
    state.meshLoads++;
    setCamera('file');
    refresh();
  } catch (e) {
    showError(e, 'mesh not loaded: ');
  }
}

/**
 * A texture from chosen or dropped files: a .ptm (any HP variant) or an HSH
 * .rti (decoded by texspace-rti in wasm), or relight's info.json with its
 * plane_N.jpg; anything else is refused, naming the files.
 */
async function useTexture(files) {
  try {
    const list = [...files];
    const file = list.find((f) => /\.(ptm|rti)$/i.test(f.name));
    let t;
    if (file) t = await decodeTextureFile(await file.arrayBuffer(), file.name);
    else if (list.some((f) => f.name.toLowerCase() === 'info.json')) t = await loadRelight(list);
    else throw new Error(`${list.map((f) => f.name).join(', ')}: not a texture the viewer reads (a .ptm, an HSH .rti, or relight's info.json with its plane_N.jpg)`);
    useTextureObject(t);
  } catch (e) {
    showError(e, 'texture not loaded: ');
  }
}

/** A texture by URL: a .ptm or .rti file, else a relight layout's folder. */
async function textureFromUrl(url) {
  if (!/\.(ptm|rti)$/i.test(url)) return loadRelight(url);
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return decodeTextureFile(await r.arrayBuffer(), url.split('/').pop());
}

/** Bind a loaded texture; the plane scene follows the texture's aspect ratio. */
function useTextureObject(t) {
  texture = t;
  state.textureLoads++;
  setTexture(material, t);
  if (state.scene === 'plane') useScene('plane');
  else refresh();
}

// ------------------------------------------------ the panel

function bindPanel() {
  $('mode').value = state.mode;
  $('rule').value = state.rule;
  $('overlay').checked = state.overlay;
  $('overlayLegend').hidden = !state.overlay;
  $('mode').onchange = (e) => {
    state.mode = e.target.value;
    refresh();
  };
  $('rule').onchange = (e) => {
    state.rule = e.target.value;
    $('fixedRow').hidden = state.rule !== 'fixed';
    refresh();
  };
  $('fixed').onchange = (e) => {
    const v = Number(e.target.value);
    if (v > 0 && Number.isFinite(v)) {
      state.fixed = v;
      refresh();
    }
  };
  $('depth').oninput = (e) => {
    state.depthLog2 = Number(e.target.value);
    $('depthText').textContent = (2 ** state.depthLog2).toFixed(2);
    refresh();
  };
  $('overlay').onchange = (e) => {
    state.overlay = e.target.checked;
    $('overlayLegend').hidden = !state.overlay;
    refresh();
  };
  $('exposure').oninput = (e) => {
    state.exposure = Number(e.target.value);
    updateUniforms();
    requestRender();
  };
  $('fill').oninput = (e) => {
    state.fill = Number(e.target.value);
    $('fillText').textContent = state.fill.toFixed(2);
    updateUniforms();
    requestRender();
  };
  $('scene').onchange = (e) => useScene(e.target.value);
  // The input is emptied after reading so that choosing the same file again
  // fires \`change\` and reloads it (an edited file, or after an error).
  const onFiles = (use) => async (e) => {
    const files = [...e.target.files];
    e.target.value = '';
    if (files.length) await use(files);
  };
  $('meshFile').onchange = onFiles(useMeshFiles);
  $('texFile').onchange = onFiles(useTexture);
  $('procedural').onclick = () => useTextureObject(proceduralPtm(512));
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', (e) => {
    e.preventDefault();
    const files = [...e.dataTransfer.files];
    if (files.some((f) => /\.(glb|gltf|obj)$/i.test(f.name))) useMeshFiles(files);
    else if (files.length) useTexture(files);
  });
  window.addEventListener('resize', requestRender);
}

// ------------------------------------------------ a handle for tests

window.texspaceViewer = {
  /** Change options ({mode, rule, depth, overlay, scene, light: [x, y]}) and resolve after the next frame. */
  async set(o = {}) {
    if (o.scene) useScene(o.scene);
    if (o.mode) state.mode = o.mode;
    if (o.rule !== undefined) state.rule = typeof o.rule === 'number' ? ((state.fixed = o.rule), 'fixed') : o.rule;
    if (o.depth !== undefined) state.depthLog2 = Math.log2(o.depth);
    if (o.overlay !== undefined) state.overlay = o.overlay;
    if (o.light) setLightXY(o.light[0], o.light[1]);
    refresh();
    await nextFrame();
    return this.state();
  },
  state() {
    return { mode: state.mode, rule: state.rule, depth: 2 ** state.depthLog2, overlay: state.overlay, fill: state.fill, light: state.light.toArray(), summary: state.summary, frames: frameCount, error: $('error').textContent, texture: texture?.label ?? '', lastChange: state.lastChange, textureLoads: state.textureLoads, meshLoads: state.meshLoads, scene: state.scene };
  },
  /** Where an object-space point lands on the canvas, in drawing-buffer pixels from the bottom left (as readPixels). */
  project(p) {
    resize();
    camera.updateMatrixWorld();
    const v = new THREE.Vector3(...p).project(camera);
    const gl = renderer.getContext();
    return [((v.x + 1) / 2) * gl.drawingBufferWidth, ((v.y + 1) / 2) * gl.drawingBufferHeight];
  },
  /** Render and read the canvas back: {width, height, data (base64 RGBA, bottom row first)}. */
  readPixels() {
    renderNow();
    const gl = renderer.getContext();
    const w = gl.drawingBufferWidth;
    const h = gl.drawingBufferHeight;
    const px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let s = '';
    for (let i = 0; i < px.length; i += 0x8000) s += String.fromCharCode.apply(null, px.subarray(i, i + 0x8000));
    return { width: w, height: h, data: btoa(s) };
  },
};

// ------------------------------------------------ start

await init(); // the wasm core (the package has no top-level await of its own)
bindPanel();
texture = proceduralPtm(512);
setTexture(material, texture);
useScene(params.get('scene') in BUILT_IN ? params.get('scene') : 'vase');
if (params.get('light')) setLightXY(...params.get('light').split(',').map(Number));

// A page written by `texspace publish`: its settings in #texspace-publish
// (the mesh and the texture, by relative URL, and a title); the picture
// fills the window, without the panel.
const published = JSON.parse(document.getElementById('texspace-publish')?.textContent || 'null');
const meshUrl = published?.mesh ?? params.get('mesh');
const textureUrl = published?.texture ?? params.get('ptm');
if (published) {
  document.body.classList.add('published');
  $('pubTitle').textContent = published.title ?? '';
  $('pubTitle').hidden = !published.title;
  $('hint').textContent = 'drag: move the light · right-drag or two fingers: turn · wheel or pinch: zoom';
}
// Both fetched at once, applied mesh first, then the texture; a failure of
// either stays on screen (refresh() clears messages).
const [meshR, texR] = await Promise.allSettled([meshUrl && loadMesh(meshUrl), textureUrl && textureFromUrl(textureUrl)]);
if (meshR.value) {
  state.source = meshR.value;
  state.scene = 'file';
  state.meshLoads++;
  setCamera('file');
  refresh();
}
if (texR.value) useTextureObject(texR.value);
const failed = [meshR.status === 'rejected' && `mesh not loaded: ${meshR.reason?.message ?? meshR.reason}`, texR.status === 'rejected' && `texture not loaded: ${texR.reason?.message ?? texR.reason}`].filter(Boolean);
if (failed.length) showError(new Error(failed.join('\n')));
// Ready once the page's own files are in (or have failed, with a message).
nextFrame().then(() => (document.body.dataset.ready = '1'));
