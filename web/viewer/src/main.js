// texspace viewer: a relightable texture on a mesh, the light carried into
// texture space per triangle (flat), per vertex (smooth) or per pixel.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { init, RULES, STATUS } from 'texspace';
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

// ------------------------------------------------ frames (in a worker)

// The wasm frames and the render geometry's arrays are computed in
// frames.worker.js and transferred here, so the page stays responsive
// while a large mesh is rebuilt. One request is in flight at a time; a
// control changed meanwhile is brought up to date when it returns.
const worker = new Worker(new URL('./frames.worker.js', import.meta.url), { type: 'module' });
const jobs = new Map();
let jobSeq = 0;
worker.onmessage = ({ data }) => {
  const j = jobs.get(data.job);
  jobs.delete(data.job);
  if (data.error) j?.reject(new Error(data.error));
  else j?.resolve(data);
};
worker.onerror = (e) => {
  e.preventDefault?.();
  for (const j of jobs.values()) j.reject(new Error(`the frames worker failed: ${e.message ?? e}`));
  jobs.clear();
};
function ask(msg) {
  const job = ++jobSeq;
  return new Promise((resolve, reject) => {
    jobs.set(job, { resolve, reject });
    worker.postMessage({ ...msg, job });
  });
}

let sourceSeq = 0;
let workerSource = null; // the source the worker holds

/** What the attribute frames were built from: {source, mode, rule, allOk}. */
let built = null;

/** The mode the attribute frames are wanted in (per pixel keeps what is built). */
function attrMode() {
  return state.mode === 'pixel' ? (built && built.source === state.source ? built.mode : 'flat') : state.mode;
}

/**
 * Flat frames of a mesh without degenerate triangles: the shader takes b/a
 * from rows 0 and 1 for every rule but isotropic (which needs the
 * triangle's edges); row 2's direction is all it uses of the attribute.
 */
function shaderRule() {
  return state.mode === 'flat' && built?.mode === 'flat' && built.allOk && ruleValue() !== 'isotropic';
}

/**
 * What the frames need, with the least work: a new mesh or a change
 * between flat and smooth rebuilds them; a new rule recomputes only the
 * third row ((b/a)·n̂: rows 0 and 1 do not depend on the rule; per vertex
 * from the core's rescaler, without new fans); a depth change is a uniform
 * (the attributes hold depth 1 and the shader multiplies row 2); per-pixel
 * frames need no CPU frames (the attributes stay as they are and are
 * brought up to date when an attribute mode comes back). Null: uniforms only.
 */
function planFrames() {
  const mode = attrMode();
  if (!built || built.source !== state.source || built.mode !== mode) return { what: 'rebuilt', mode };
  if (state.mode === 'pixel' || shaderRule() || built.rule === ruleValue()) return null;
  return { what: 'third row recomputed' };
}

function sourceMessage(src) {
  if (workerSource === src) return { id: src.id };
  const g = src.geometry;
  // Copies (structured clone): the page keeps its geometry.
  return { id: src.id, positions: g.attributes.position.array, uvs: g.attributes.uv.array, index: g.index ? g.index.array : null };
}

/** The panel's summary from the worker's counts. */
function summaryText(src, s, mode, frameMs) {
  const ok = s.counts[0] ?? 0;
  const bad = Object.entries(s.counts).filter(([c]) => c !== '0').map(([c, n]) => `${n.toLocaleString()} ${statusWords(Number(c))}`).join(', ');
  return (
    `${src.name}: ${s.triangles.toLocaleString()} triangles, ${ok.toLocaleString()} ok` +
    `${bad ? ` (${bad})` : ''}, ${s.mirrored} mirrored\n` +
    `anisotropy median ${s.anMedian.toFixed(2)}, max ${s.anMax === null ? '–' : s.anMax.toFixed(2)}\n` +
    `frames: ${frameMs.toFixed(1)} ms (wasm${mode === 'smooth' ? ', per vertex' : ''}, in a worker)`
  );
}

function applyBuild(res, src, mode, rule) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(res.P, 3));
  g.setAttribute('uv', new THREE.BufferAttribute(res.U, 2));
  res.F.forEach((f, r) => g.setAttribute(`frame${r}`, new THREE.BufferAttribute(f, 3)));
  if (res.index) g.setIndex(new THREE.BufferAttribute(res.index, 1));
  g.boundingSphere = new THREE.Sphere(new THREE.Vector3(...res.sphere.center), res.sphere.radius);
  mesh.geometry.dispose();
  mesh.geometry = g;
  state.frameMs = res.frameMs;
  state.summary = summaryText(src, res.summary, mode, res.frameMs);
  built = { source: src, mode, rule, allOk: (res.summary.counts[0] ?? 0) === res.summary.triangles };
}

function applyRow2(res, rule) {
  const a = mesh.geometry.attributes.frame2;
  a.array = res.F2;
  a.needsUpdate = true;
  built.rule = rule;
}

let inFlight = null;
let dirty = false;
let settleWaiters = [];

/** Resolves when no frames are being computed and none are due. */
function settled() {
  return inFlight || dirty ? new Promise((r) => settleWaiters.push(r)) : Promise.resolve();
}

/** Ask the worker for what `plan` needs; apply it; go again if a control changed meanwhile. */
async function runFrames(plan, t0) {
  const src = state.source;
  const rule = ruleValue();
  const mode = plan.mode ?? built.mode;
  let mainMs = 0;
  let m = performance.now();
  if (plan.what === 'rebuilt') {
    inFlight = ask({ op: 'build', source: sourceMessage(src), mode, rule });
    workerSource = src;
  } else {
    inFlight = ask({ op: 'rule', rule });
  }
  mainMs += performance.now() - m;
  try {
    const res = await inFlight;
    m = performance.now();
    if (plan.what === 'rebuilt') applyBuild(res, src, mode, rule);
    else applyRow2(res, rule);
    updateUniforms();
    mainMs += performance.now() - m;
    state.lastChange = { what: plan.what, ms: performance.now() - t0, mainMs, timings: { worker: res.frameMs } };
    showError(null);
  } catch (e) {
    if (plan.what === 'rebuilt' && src !== built?.source) {
      // A mesh that cannot be computed: keep the previous one.
      workerSource = null;
      state.source = built?.source ?? null;
      showError(e, 'mesh not loaded: ');
    } else {
      showError(e);
    }
  }
  inFlight = null;
  showInfo();
  requestRender();
  if (dirty) {
    dirty = false;
    refresh();
  }
  if (!inFlight && !dirty) {
    const w = settleWaiters;
    settleWaiters = [];
    w.forEach((f) => f());
  }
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
  u.uShaderRule.value = shaderRule();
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

function showInfo() {
  const l = state.lastChange;
  $('info').textContent = `${state.summary}\ntexture: ${texture?.label ?? '–'}` + (l ? `\nlast change: ${l.what}, ${l.ms.toFixed(0)} ms (main thread ${l.mainMs.toFixed(0)} ms)` : '');
}

/** Bring frames and uniforms up to date with the state (frames asynchronously, in the worker). */
function refresh() {
  const t0 = performance.now();
  updateUniforms();
  if (!state.source) return requestRender();
  if (inFlight) {
    dirty = true;
    return requestRender();
  }
  const plan = planFrames();
  if (plan) {
    runFrames(plan, t0);
  } else {
    const ms = performance.now() - t0;
    state.lastChange = { what: 'uniforms only', ms, mainMs: ms };
    showInfo();
    showError(null);
  }
  requestRender();
}

// ?vase=AROUNDxUP: a finer vase (2·around·up triangles; the benchmark's
// 1.8M-triangle mesh is 1200x750).
const vaseSize = /^(\d{1,4})x(\d{1,4})$/.exec(params.get('vase') ?? '');

function useScene(name) {
  state.scene = name;
  const g = name === 'vase' && vaseSize ? vase(Number(vaseSize[1]), Number(vaseSize[2])) : BUILT_IN[name](texture);
  state.source = { geometry: g, name: `built-in ${name}`, id: ++sourceSeq };
  $('scene').value = name;
  setCamera(name);
  refresh();
}

async function useMeshFiles(files) {
  try {
    const { geometry, name } = await loadMesh(files);
    const src = { geometry, name, id: ++sourceSeq };
    state.source = src;
    state.scene = 'file';
    setCamera('file');
    refresh();
    await settled();
    // Counted once its frames are on screen (an error says why otherwise).
    if (built?.source === src) state.meshLoads++;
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
    await settled();
    await nextFrame();
    return this.state();
  },
  /** Resolves when the frames are up to date with the controls (the worker is idle). */
  settled,
  /** Whether frames are being computed (in the worker) or due. */
  busy: () => !!inFlight || dirty,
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
  /** Once the frames are up to date, render and read the canvas back: {width, height, data (base64 RGBA, bottom row first)}. */
  async readPixels() {
    await settled();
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
let meshSrc = null;
if (meshR.value) {
  meshSrc = { geometry: meshR.value.geometry, name: meshR.value.name, id: ++sourceSeq };
  state.source = meshSrc;
  state.scene = 'file';
  setCamera('file');
  refresh();
}
if (texR.value) useTextureObject(texR.value);
const failed = [meshR.status === 'rejected' && `mesh not loaded: ${meshR.reason?.message ?? meshR.reason}`, texR.status === 'rejected' && `texture not loaded: ${texR.reason?.message ?? texR.reason}`].filter(Boolean);
// Ready once the page's own files are in (or have failed, with a message)
// and their frames are on screen; the message is shown after the frames,
// whose arrival clears earlier messages.
settled()
  .then(() => {
    if (meshSrc && built?.source === meshSrc) state.meshLoads++;
    if (failed.length) showError(new Error(failed.join('\n')));
  })
  .then(nextFrame)
  .then(() => (document.body.dataset.ready = '1'));
