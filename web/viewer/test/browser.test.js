// Browser tests: the built viewer (dist/) served on 127.0.0.1, driven by
// playwright-core in Debian's headless Chromium (software GL and WebGPU
// through SwiftShader). Run with `npm test` (it builds first). Skips with a
// message when no Chromium is found (set CHROMIUM to its path).
//
// Writes viewer-default.png and viewer-moved.png to a temporary folder, or to
// docs/ at the repository root with TEXSPACE_UPDATE_DOCS=1.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, mkdtempSync, readFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { computeFrames } from 'texspace';
import { launch, pixels as readBack, stats, meanAbsDiff, skip, repoDir, shared } from './common.js';

// Screenshots go to docs/ only when asked (TEXSPACE_UPDATE_DOCS=1), so that a
// test run does not rewrite committed files; otherwise to a temporary folder.
const docsDir = process.env.TEXSPACE_UPDATE_DOCS ? path.join(repoDir, 'docs') : mkdtempSync(path.join(tmpdir(), 'texspace-viewer-'));

let server;
let browser;
let page;
const problems = [];

before(async () => {
  if (skip) return;
  const l = await launch(problems);
  server = l.server;
  browser = l.browser;
  page = await l.newPage();
});

after(async () => {
  await browser?.close();
  await server?.close();
});

const pixels = () => readBack(page);

/** Max and mean absolute difference (0..255) over the central box of the canvas. */
function centreDiff(a, b, frac) {
  const { width: w, height: h } = a;
  let max = 0;
  let sum = 0;
  let n = 0;
  for (let y = Math.round(h * (0.5 - frac / 2)); y < h * (0.5 + frac / 2); y++) {
    for (let x = Math.round(w * (0.5 - frac / 2)); x < w * (0.5 + frac / 2); x++) {
      const i = 4 * (y * w + x);
      for (let c = 0; c < 3; c++) {
        const d = Math.abs(a.data[i + c] - b.data[i + c]);
        max = Math.max(max, d);
        sum += d;
        n++;
      }
    }
  }
  return { max, mean: sum / n };
}

test('the default scene renders, relights when the light moves, and is screenshotted', { skip }, async (t) => {
  mkdirSync(docsDir, { recursive: true });
  const s0 = await page.evaluate(() => window.texspaceViewer.state());
  assert.equal(s0.error, '');
  assert.match(s0.summary, /built-in vase: 16,384 triangles, 16,384 ok/);
  const a = await pixels();
  const sa = stats(a);
  assert.ok(sa.lit > 0.15, `the mesh covers ${(100 * sa.lit).toFixed(1)}% of the canvas`);
  assert.ok(sa.sd > 10, `the picture has structure (sd ${sa.sd.toFixed(1)})`);
  await page.screenshot({ path: path.join(docsDir, 'viewer-default.png') });

  // Drag the light across the picture with the mouse, as a user would.
  const box = await page.locator('#view canvas').boundingBox();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.72, box.y + box.height * 0.62, { steps: 5 });
  await page.mouse.up();
  const s1 = await page.evaluate(() => window.texspaceViewer.state());
  assert.ok(s1.light[0] > 0.3 && s1.light[1] < 0, `the light moved to the lower right: ${s1.light}`);
  const b = await pixels();
  const d = meanAbsDiff(a, b);
  t.diagnostic(`default: lit ${(100 * sa.lit).toFixed(1)}%, sd ${sa.sd.toFixed(1)}; moved light: mean |Δ| ${d.toFixed(2)}`);
  assert.ok(d > 4, `moving the light changes the picture (mean |Δ| ${d.toFixed(2)})`);
  assert.ok(stats(b).sd > 10);
  await page.screenshot({ path: path.join(docsDir, 'viewer-moved.png') });
});

test('per-pixel and per-triangle frames agree on a flat quad (pixels read back)', { skip }, async (t) => {
  for (const [rule, depth] of [
    ['estimate', 1],
    ['upper', 1],
    ['geometric', 2],
    [0.7, 1],
  ]) {
    await page.evaluate((o) => window.texspaceViewer.set(o), { scene: 'quad', mode: 'flat', rule, depth, overlay: false, light: [0.6, 0.35] });
    const flat = await pixels();
    await page.evaluate(() => window.texspaceViewer.set({ mode: 'pixel' }));
    const pixel = await pixels();
    await page.evaluate(() => window.texspaceViewer.set({ mode: 'smooth' }));
    const smooth = await pixels();
    const st = stats(flat);
    assert.ok(st.sd > 5, `the quad is not blank (sd ${st.sd.toFixed(1)})`);
    const dp = centreDiff(flat, pixel, 0.4);
    assert.ok(dp.max <= 3 && dp.mean <= 0.25, `${rule}: per pixel vs per triangle: max ${dp.max}, mean ${dp.mean.toFixed(3)}`);
    const ds = centreDiff(flat, smooth, 0.4);
    t.diagnostic(`${rule}: sd ${st.sd.toFixed(1)}; pixel vs flat max ${dp.max} mean ${dp.mean.toFixed(3)}; smooth vs flat max ${ds.max} mean ${ds.mean.toFixed(3)}`);
    assert.ok(ds.max <= 3 && ds.mean <= 0.25, `${rule}: per vertex vs per triangle on one affine map: max ${ds.max}, mean ${ds.mean.toFixed(3)}`);
  }
  // The comparison is not vacuous: a different rule does change the quad.
  await page.evaluate(() => window.texspaceViewer.set({ mode: 'pixel', rule: 'lower', depth: 1 }));
  const lower = await pixels();
  await page.evaluate(() => window.texspaceViewer.set({ mode: 'pixel', rule: 'upper', depth: 1 }));
  const upper = await pixels();
  const lu = centreDiff(lower, upper, 0.4);
  t.diagnostic(`lower vs upper: max ${lu.max} mean ${lu.mean.toFixed(2)}`);
  assert.ok(lu.mean > 0.5, 'lower and upper b/a give different pictures');
});

test('the anisotropy overlay, the rule and the depth change the vase; flat differs from smooth', { skip }, async (t) => {
  await page.evaluate(() => window.texspaceViewer.set({ scene: 'vase', mode: 'flat', rule: 'estimate', depth: 1, overlay: false, light: [-0.5, 0.4] }));
  const flat = await pixels();
  await page.evaluate(() => window.texspaceViewer.set({ overlay: true }));
  const over = await pixels();
  assert.ok(meanAbsDiff(flat, over) > 5, 'overlay');
  await page.evaluate(() => window.texspaceViewer.set({ overlay: false, depth: 4 }));
  assert.ok(meanAbsDiff(flat, await pixels()) > 0.3, 'depth');
  await page.evaluate(() => window.texspaceViewer.set({ depth: 1, mode: 'smooth' }));
  const smooth = await pixels();
  t.diagnostic(`vase: overlay ${meanAbsDiff(flat, over).toFixed(2)}, flat vs smooth ${meanAbsDiff(flat, smooth).toFixed(3)}`);
  assert.ok(meanAbsDiff(flat, smooth) > 0.05, 'smooth vs flat on a curved mesh');
  await page.evaluate(() => window.texspaceViewer.set({ mode: 'pixel' }));
  const pixel = await pixels();
  assert.ok(meanAbsDiff(flat, pixel) < meanAbsDiff(flat, smooth), 'per pixel is closer to flat than smooth is (both are per triangle)');
  // Back to the default for anyone looking.
  await page.evaluate(() => window.texspaceViewer.set({ mode: 'smooth' }));
});

test('rule, depth and frame-mode changes update only what changed, and equal a full rebuild (panel controls)', { skip }, async (t) => {
  // The frames come from a worker: the last change once it has been applied.
  const last = () => page.evaluate(async () => (await window.texspaceViewer.settled(), window.texspaceViewer.state().lastChange));
  const rebuild = async () => {
    // Choosing the scene again makes a new mesh: everything is rebuilt.
    await page.selectOption('#scene', 'quad');
    await page.selectOption('#scene', 'vase');
    assert.equal((await last()).what, 'rebuilt');
    return pixels();
  };
  const same = (a, b, what) => {
    let max = 0;
    for (let i = 0; i < a.data.length; i++) max = Math.max(max, Math.abs(a.data[i] - b.data[i]));
    t.diagnostic(`${what}: max |Δ| ${max} against a rebuild`);
    assert.ok(max <= 2, `${what}: max |Δ| ${max}`);
  };
  await page.selectOption('#scene', 'vase');
  for (const mode of ['flat', 'smooth']) {
    await page.selectOption('#mode', mode);
    await page.selectOption('#rule', 'estimate');
    await rebuild();
    await page.selectOption('#rule', 'upper');
    // Flat: b/a from rows 0 and 1 in the shader; smooth: the core's frames.
    assert.equal((await last()).what, mode === 'flat' ? 'uniforms only' : 'third row recomputed', `${mode}: rule`);
    same(await pixels(), await rebuild(), `${mode}, rule upper`);
    // Depth 2^0.5 with the keyboard (10 steps of 0.05 in log2).
    await page.focus('#depth');
    for (let i = 0; i < 10; i++) await page.keyboard.press('ArrowRight');
    // Depth: a uniform for every mode (the attributes hold row 2 at depth 1).
    assert.equal((await last()).what, 'uniforms only', `${mode}: depth`);
    assert.ok(Math.abs((await page.evaluate(() => window.texspaceViewer.state())).depth - Math.SQRT2) < 1e-9);
    same(await pixels(), await rebuild(), `${mode}, depth √2`);
    // Per pixel and back: no CPU frames at all.
    const before = await pixels();
    await page.selectOption('#mode', 'pixel');
    assert.equal((await last()).what, 'uniforms only', `${mode} → pixel`);
    await page.selectOption('#mode', mode);
    assert.equal((await last()).what, 'uniforms only', `pixel → ${mode}`);
    same(await pixels(), before, `${mode} → pixel → ${mode}`);
    await page.selectOption('#mode', 'pixel');
    await page.selectOption('#rule', 'arithmetic');
    assert.equal((await last()).what, 'uniforms only', 'a rule change in per-pixel mode');
    await page.selectOption('#mode', mode);
    assert.equal((await last()).what, mode === 'flat' ? 'uniforms only' : 'third row recomputed', `pixel → ${mode} after a rule change`);
    same(await pixels(), await rebuild(), `${mode} → pixel, arithmetic → ${mode}`);
    if (mode === 'flat') {
      // Isotropic needs the triangle's edges: the core's frames, row 2 written.
      await page.selectOption('#rule', 'isotropic');
      assert.equal((await last()).what, 'third row recomputed', 'flat: isotropic');
      same(await pixels(), await rebuild(), 'flat, isotropic');
    }
    await page.focus('#depth');
    for (let i = 0; i < 10; i++) await page.keyboard.press('ArrowLeft');
  }
  await page.selectOption('#rule', 'estimate');
  await page.selectOption('#mode', 'smooth');
});

test('frames are computed off the main thread, and a control changed meanwhile is applied when they return', { skip }, async () => {
  await page.selectOption('#mode', 'smooth');
  const r = await page.evaluate(async () => {
    const v = window.texspaceViewer;
    const change = (id, value) => {
      const el = document.getElementById(id);
      el.value = value;
      el.dispatchEvent(new Event('change'));
    };
    change('scene', 'quad');
    // The change handler has returned: frames computed on this thread would be done by now.
    const busyAfterScene = v.busy();
    change('mode', 'flat');
    const busyAfterMode = v.busy();
    await v.settled();
    return { busyAfterScene, busyAfterMode, busyAfter: v.busy(), last: v.state().lastChange, summary: v.state().summary };
  });
  assert.equal(r.busyAfterScene, true, 'the rebuild runs in the worker');
  assert.equal(r.busyAfterMode, true);
  assert.equal(r.busyAfter, false);
  assert.equal(r.last.what, 'rebuilt');
  assert.match(r.summary, /built-in quad: 2 triangles/);
  assert.doesNotMatch(r.summary, /per vertex/, 'the mode chosen while the worker was busy is the one built');
  await page.selectOption('#scene', 'vase');
  await page.selectOption('#mode', 'smooth');
});

test('WGSL: texspaceFrameFromDerivatives equals the wasm frames (WebGPU compute)', { skip }, async (t) => {
  const hasGpu = await page.evaluate(async () => !!(navigator.gpu && (await navigator.gpu.requestAdapter())));
  if (!hasGpu) {
    t.skip('no WebGPU adapter in this Chromium');
    return;
  }
  const wgsl = readFileSync(path.resolve(repoDir, 'web', 'texspace', 'shaders', 'texspace.wgsl'), 'utf8');
  // Random triangles; their frames from the wasm; screen derivatives built
  // from the frame rows and a random uv Jacobian J: p_x = ps·J00 + pt·J10 …
  let seed = 12345;
  const rnd = () => ((seed = (seed * 1103515245 + 12345) >>> 0) / 4294967296) * 2 - 1;
  const T = 200;
  const pos = new Float32Array(9 * T).map(rnd);
  const uv = new Float32Array(6 * T).map(rnd);
  const cases = [];
  const inputs = [];
  for (const mode of ['direction', 'vector']) {
    for (const [code, rule] of [[1, 'lower'], [2, 'upper'], [3, 'arithmetic'], [4, 'geometric'], [5, 'harmonic'], [6, 'estimate'], [7, 0.8]]) {
      const dir = computeFrames(pos, uv, null, { rule, depth: 1.5 }).frames;
      const want = computeFrames(pos, uv, null, { rule, depth: 1.5, mode }).frames;
      for (let i = 0; i < T; i++) {
        const m = dir.subarray(9 * i, 9 * i + 9);
        const J = [rnd(), rnd(), rnd(), rnd()]; // [[sx, sy], [tx, ty]]
        const px = [0, 1, 2].map((k) => m[k] * J[0] + m[3 + k] * J[2]);
        const py = [0, 1, 2].map((k) => m[k] * J[1] + m[3 + k] * J[3]);
        const c = [px[1] * py[2] - px[2] * py[1], px[2] * py[0] - px[0] * py[2], px[0] * py[1] - px[1] * py[0]];
        const toward = c[0] * m[6] + c[1] * m[7] + c[2] * m[8] > 0 ? 1 : 0;
        inputs.push(...px, mode === 'vector' ? 1 : 0, ...py, 0, J[0], J[2], J[1], J[3], toward, code, 0.8, 1.5);
        cases.push({ want: Array.from(want.subarray(9 * i, 9 * i + 9)), what: `${rule}/${mode} triangle ${i}` });
      }
    }
  }
  const out = await page.evaluate(
    async ({ wgsl, inputs }) => {
      const adapter = await navigator.gpu.requestAdapter();
      const device = await adapter.requestDevice();
      const code = `${wgsl}
struct In { px: vec4<f32>, py: vec4<f32>, uv: vec4<f32>, flags: vec4<f32> }
@group(0) @binding(0) var<storage, read> inp: array<In>;
@group(0) @binding(1) var<storage, read_write> outp: array<vec4<f32>>;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3<u32>) {
  let i = id.x;
  if (i >= arrayLength(&inp)) { return; }
  let d = inp[i];
  let f = texspaceFrameFromDerivatives(d.px.xyz, d.py.xyz, d.uv.xy, d.uv.zw, d.flags.x > 0.5, u32(d.flags.y), d.flags.z, d.flags.w, u32(d.px.w));
  outp[3u * i] = vec4<f32>(f.row0, f32(f.status));
  outp[3u * i + 1u] = vec4<f32>(f.row1, 0.0);
  outp[3u * i + 2u] = vec4<f32>(f.row2, 0.0);
}`;
      const module = device.createShaderModule({ code });
      const info = await module.getCompilationInfo();
      const errors = info.messages.filter((m) => m.type === 'error').map((m) => `${m.lineNum}:${m.linePos} ${m.message}`);
      if (errors.length) return { errors };
      const n = inputs.length / 16;
      const inBuf = device.createBuffer({ size: inputs.length * 4, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
      device.queue.writeBuffer(inBuf, 0, new Float32Array(inputs));
      const outBuf = device.createBuffer({ size: n * 48, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
      const readBuf = device.createBuffer({ size: n * 48, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
      const pipeline = device.createComputePipeline({ layout: 'auto', compute: { module, entryPoint: 'main' } });
      const bind = device.createBindGroup({
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          { binding: 0, resource: { buffer: inBuf } },
          { binding: 1, resource: { buffer: outBuf } },
        ],
      });
      const enc = device.createCommandEncoder();
      const pass = enc.beginComputePass();
      pass.setPipeline(pipeline);
      pass.setBindGroup(0, bind);
      pass.dispatchWorkgroups(Math.ceil(n / 64));
      pass.end();
      enc.copyBufferToBuffer(outBuf, 0, readBuf, 0, n * 48);
      device.queue.submit([enc.finish()]);
      await readBuf.mapAsync(GPUMapMode.READ);
      return { out: Array.from(new Float32Array(readBuf.getMappedRange())) };
    },
    { wgsl, inputs },
  );
  assert.deepEqual(out.errors ?? [], [], 'texspace.wgsl compiles');
  let worst = 0;
  let worstWhat = '';
  let checked = 0;
  cases.forEach(({ want, what }, i) => {
    const status = out.out[12 * i + 3];
    if (status !== 0) return; // a random J or triangle too close to degenerate
    checked++;
    for (let r = 0; r < 3; r++) {
      const g = out.out.slice(12 * i + 4 * r, 12 * i + 4 * r + 3);
      const w = want.slice(3 * r, 3 * r + 3);
      const scale = Math.hypot(...w) || 1;
      const e = Math.hypot(g[0] - w[0], g[1] - w[1], g[2] - w[2]) / scale;
      if (e > worst) {
        worst = e;
        worstWhat = `${what} row ${r}: ${g} vs ${w}`;
      }
    }
  });
  t.diagnostic(`WGSL: ${checked} frames checked, worst relative row error ${worst.toExponential(2)}`);
  assert.ok(checked > 0.95 * cases.length, `${checked} of ${cases.length} checked`);
  // Random triangles and Jacobians include ill-conditioned ones: f32 through
  // a 2×2 inverse loses a few digits there.
  assert.ok(worst < 2e-3, `worst relative row error ${worst}: ${worstWhat}`);
});

test('a relight-layout PTM from ../shared/data loads and relights', { skip: skip || (!existsSync(path.join(shared, 'relight-ptm-rgb', 'info.json')) && 'no ../shared/data/ptm') }, async () => {
  for (const dir of ['relight-ptm-rgb', 'relight-ptm-lrgb', 'relight-hsh']) {
    await page.goto(`${server.url}?scene=quad&mode=pixel&ptm=/extra/${dir}/`);
    await page.waitForSelector('body[data-ready="1"]');
    await page.waitForFunction(() => /texture: \/extra\//.test(document.getElementById('info').textContent) || document.getElementById('error').textContent, null, { timeout: 30_000 });
    const st = await page.evaluate(() => window.texspaceViewer.state());
    assert.equal(st.error, '', dir);
    const a = await pixels();
    assert.ok(stats(a).sd > 5, `${dir}: not blank`);
    await page.evaluate(() => window.texspaceViewer.set({ light: [0.7, -0.3] }));
    assert.ok(meanAbsDiff(a, await pixels()) > 1, `${dir}: relights`);
  }
});

test('no page errors', { skip }, () => {
  assert.deepEqual(problems, []);
});
