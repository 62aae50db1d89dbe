// The viewer against texspace's software renderer: relightable textures
// loaded through the page's own file input and by drag-and-drop, the scene,
// frame mode, fill light and light chosen with the panel's controls and the
// light disc, and the relit flat quad compared pixel by pixel with
// `texspace relight quad` of the same file under the same light.
//
// Files: uncompressed PTM_FORMAT_RGB and PTM_FORMAT_LRGB .ptm files that the
// test makes from ../shared/data/ptm/hp-tablet/tablet1.ptm (JPEG LRGB) with
// texspace's own reader and writer — `texspace relight` renders the tablet
// under twelve lights, `texspace ptm fit --rgb/--lrgb` fits and writes the
// PTM — and the relight web layouts in ../shared/data/ptm; tablet1.ptm
// itself (JPEG-compressed) and HSH .rti files of orders 2, 3 and 4 that
// `texspace texture convert tablet1.ptm --out X.rti --order N` makes, all
// decoded in the page by texspace-rti compiled to wasm.
//
// Needs the CLI: $TEXSPACE_CLI, or target/{release,debug}/texspace (built by
// tests.d/web.sh). Skips with a message without it or without ../shared.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, writeFileSync, readdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { PNG } from 'pngjs';
import { launch, pixels, meanAbsDiff, skip as noBrowser, repoDir, shared } from './common.js';

const CLI = [process.env.TEXSPACE_CLI, ...['release', 'debug'].map((p) => path.join(repoDir, 'target', p, 'texspace'))].find((p) => p && existsSync(p));
const tablet = path.join(shared, 'hp-tablet', 'tablet1.ptm');
const skip = noBrowser || (!CLI && 'no texspace CLI (cargo build --release -p texspace-cli, or set TEXSPACE_CLI)') || (!existsSync(tablet) && `no ${tablet} (../shared/data is absent)`);

// Tolerance, in levels of 255 over the quad's interior (3% inset), after a
// 3×3 box blur of both pictures (the viewer filters with trilinear mipmaps,
// the renderer supersamples 2×2: single pixels may differ at edges):
// mean |Δ| ≤ 1.5 and the 99th percentile ≤ 6 (measured: means 0.2–0.5,
// p99 1–3; with lu or lv negated the means are 16–52).
const TOL_MEAN = 1.5;
const TOL_P99 = 6;

let server;
let browser;
let page;
let work;
const problems = [];

const run = (args) => execFileSync(CLI, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

before(async () => {
  if (skip) return;
  work = mkdtempSync(path.join(tmpdir(), 'texspace-relight-'));
  // Twelve photographs of the tablet at three elevations, then the fits.
  const size = /size: (\d+)×(\d+)/.exec(run(['ptm', 'info', tablet]));
  const [w, h] = [Number(size[1]), Number(size[2])];
  const lines = [];
  let i = 0;
  for (const el of [25, 50, 75]) {
    for (const az of [10, 100, 190, 280]) {
      const e = (el * Math.PI) / 180;
      const a = ((az + el) * Math.PI) / 180;
      const l = [Math.cos(e) * Math.cos(a), Math.cos(e) * Math.sin(a), Math.sin(e)].map((x) => x.toFixed(6));
      const img = `photo_${i++}.png`;
      run(['relight', 'quad', '--texture', tablet, '--light', l.join(','), '--size', `${w}x${h}`, '--samples', '1', '--out', path.join(work, img)]);
      lines.push(`${img} ${l.join(' ')}`);
    }
  }
  writeFileSync(path.join(work, 'tablet.lp'), `${lines.length}\n${lines.join('\n')}\n`);
  run(['ptm', 'fit', path.join(work, 'tablet.lp'), '--rgb', '--out', path.join(work, 'tablet-rgb.ptm')]);
  run(['ptm', 'fit', path.join(work, 'tablet.lp'), '--lrgb', '--out', path.join(work, 'tablet-lrgb.ptm')]);
  for (const order of [2, 3, 4]) run(['texture', 'convert', tablet, '--order', String(order), '--out', path.join(work, `tablet-hsh${order}.rti`)]);
  for (const f of ['tablet-rgb.ptm', 'tablet-lrgb.ptm']) assert.match(readFileSync(path.join(work, f)).subarray(0, 40).toString('latin1'), /^PTM_1.2\nPTM_FORMAT_L?RGB\n/, f);

  const l = await launch(problems);
  server = l.server;
  browser = l.browser;
  page = await l.newPage();
  // The scene and the frames, as a person chooses them.
  await page.selectOption('#scene', 'plane');
  await page.selectOption('#mode', 'flat');
  // No fill light (the renderer has none): Home on the slider.
  await page.focus('#fill');
  await page.keyboard.press('Home');
  const st = await page.evaluate(() => window.texspaceViewer.state());
  assert.equal(st.fill, 0, 'the fill light is off');
  assert.equal(st.scene, 'plane');
});

after(async () => {
  await browser?.close();
  await server?.close();
});

/** Drop files (read here) on the viewport, as dragging them from a file manager. */
async function dropFiles(files) {
  const payload = files.map((f) => ({ name: path.basename(f), data: readFileSync(f).toString('base64') }));
  const dt = await page.evaluateHandle((list) => {
    const dt = new DataTransfer();
    for (const { name, data } of list) {
      const bin = atob(data);
      const bytes = new Uint8Array(bin.length);
      for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
      dt.items.add(new File([bytes], name));
    }
    return dt;
  }, payload);
  await page.dispatchEvent('#view canvas', 'dragenter', { dataTransfer: dt });
  await page.dispatchEvent('#view canvas', 'dragover', { dataTransfer: dt });
  await page.dispatchEvent('#view canvas', 'drop', { dataTransfer: dt });
}

/** Wait for the next texture load after `before` loads (or an error). */
async function waitTexture(re, before) {
  await page.waitForFunction((n) => window.texspaceViewer.state().textureLoads > n || document.getElementById('error').textContent, before, { timeout: 30_000 });
  const st = await page.evaluate(() => window.texspaceViewer.state());
  assert.equal(st.error, '', 'no error');
  assert.match(st.texture, re);
}

/** Click the light disc at an azimuth (degrees, from +x towards +y) and elevation. */
async function clickLight(azDeg, elDeg) {
  const box = await page.locator('#disc').boundingBox();
  const r = box.width / 2 - 6;
  const k = Math.cos((elDeg * Math.PI) / 180);
  const a = (azDeg * Math.PI) / 180;
  await page.mouse.click(box.x + box.width / 2 + r * k * Math.cos(a), box.y + box.height / 2 - r * k * Math.sin(a));
  return (await page.evaluate(() => window.texspaceViewer.state())).light;
}

function blur3(img, w, h) {
  const out = new Float32Array(w * h * 3);
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      for (let c = 0; c < 3; c++) {
        let s = 0;
        let n = 0;
        for (let dy = -1; dy <= 1; dy++) {
          for (let dx = -1; dx <= 1; dx++) {
            const xx = x + dx;
            const yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
            s += img(xx, yy, c);
            n++;
          }
        }
        out[3 * (y * w + x) + c] = s / n;
      }
    }
  }
  return out;
}

/** The quad's box on the canvas (drawing-buffer pixels from the bottom left). */
async function quadBox(aspect) {
  const [x0, y0] = await page.evaluate((p) => window.texspaceViewer.project(p), [-aspect / 2, -0.5, 0]);
  const [x1, y1] = await page.evaluate((p) => window.texspaceViewer.project(p), [aspect / 2, 0.5, 0]);
  return { x0, y0, x1, y1, cw: Math.round(x1 - x0), ch: Math.round(y1 - y0) };
}

/** texspace relight quad of the texture under a light, at the quad's size on the canvas. */
function render(texturePath, light, { cw, ch }, name) {
  const out = path.join(work, name);
  run(['relight', 'quad', '--texture', texturePath, '--light', light.map((v) => v.toFixed(6)).join(','), '--size', `${cw}x${ch}`, '--out', out]);
  const png = PNG.sync.read(readFileSync(out));
  assert.equal(png.width, cw);
  return png;
}

/**
 * The viewer's quad (the canvas box between the projected corners) against
 * the renderer's picture resampled onto it. Returns {mean, p99} of |Δ|.
 */
function compare({ width: W, data }, png, { x0, y0, x1, y1, cw, ch }) {
  // The interior, inset 3%: canvas pixel (x, y from the bottom).
  const ix0 = Math.ceil(x0 + 0.03 * (x1 - x0));
  const iy0 = Math.ceil(y0 + 0.03 * (y1 - y0));
  const w = Math.floor(x1 - 0.03 * (x1 - x0)) - ix0;
  const h = Math.floor(y1 - 0.03 * (y1 - y0)) - iy0;
  const viewer = blur3((x, y, c) => data[4 * ((iy0 + y) * W + ix0 + x) + c], w, h);
  const sample = (x, y, c) => {
    // (s, t) of the canvas pixel centre, then the PNG (top row first), bilinear.
    const s = (ix0 + x + 0.5 - x0) / (x1 - x0);
    const t = (iy0 + y + 0.5 - y0) / (y1 - y0);
    const fx = Math.min(cw - 1, Math.max(0, s * cw - 0.5));
    const fy = Math.min(ch - 1, Math.max(0, (1 - t) * ch - 0.5));
    const xa = Math.floor(fx);
    const ya = Math.floor(fy);
    const xb = Math.min(cw - 1, xa + 1);
    const yb = Math.min(ch - 1, ya + 1);
    const at = (xx, yy) => png.data[4 * (yy * cw + xx) + c];
    const u = fx - xa;
    const v = fy - ya;
    return (at(xa, ya) * (1 - u) + at(xb, ya) * u) * (1 - v) + (at(xa, yb) * (1 - u) + at(xb, yb) * u) * v;
  };
  const ref = blur3(sample, w, h);
  const d = Array.from(viewer, (v, i) => Math.abs(v - ref[i])).sort((a, b) => a - b);
  return { mean: d.reduce((a, b) => a + b, 0) / d.length, p99: d[Math.floor(0.99 * d.length)] };
}

/**
 * For four light azimuths (45°, 135°, 225°, 315°): the viewer equals the
 * renderer within the tolerance, and is far from the renderer at the
 * mirrored azimuths — 180° − a is the light with lu negated, −a the one
 * with lv negated: what a flipped texture axis would show.
 */
async function checkFourAzimuths(t, what, texturePath, aspect) {
  const azimuths = [45, 135, 225, 315];
  const box = await quadBox(aspect);
  const shots = [];
  const refs = [];
  for (const az of azimuths) {
    const L = await clickLight(az, 35);
    const got = ((Math.atan2(L[1], L[0]) * 180) / Math.PI + 360) % 360;
    assert.ok(Math.abs(got - az) < 3, `the disc set azimuth ${az}°: ${L}`);
    shots.push(await pixels(page));
    refs.push(render(texturePath, L, box, `lit-${az}.png`));
  }
  azimuths.forEach((az, i) => {
    const same = compare(shots[i], refs[i], box);
    const fu = compare(shots[i], refs[azimuths.indexOf((540 - az) % 360)], box);
    const fv = compare(shots[i], refs[azimuths.indexOf(360 - az)], box);
    t.diagnostic(`${what} azimuth ${az}° (${box.cw}×${box.ch}): mean |Δ| ${same.mean.toFixed(2)}, p99 ${same.p99.toFixed(1)}; against lu negated ${fu.mean.toFixed(2)}, lv negated ${fv.mean.toFixed(2)}`);
    assert.ok(same.mean <= TOL_MEAN && same.p99 <= TOL_P99, `${what} azimuth ${az}°: viewer vs texspace relight: mean |Δ| ${same.mean.toFixed(2)} (≤ ${TOL_MEAN}), p99 ${same.p99.toFixed(1)} (≤ ${TOL_P99})`);
    // The comparison can fail: a mirrored light axis is well outside it.
    assert.ok(Math.min(fu.mean, fv.mean) > 4 * TOL_MEAN, `${what} azimuth ${az}°: lu/lv negated must differ (${fu.mean.toFixed(2)}, ${fv.mean.toFixed(2)})`);
  });
}

test('uncompressed RGB and LRGB .ptm (made by texspace from tablet1.ptm), chosen in the file input, relit as texspace relight quad', { skip }, async (t) => {
  for (const [name, re] of [
    ['tablet-rgb.ptm', /PTM_FORMAT_RGB/],
    ['tablet-lrgb.ptm', /PTM_FORMAT_LRGB/],
  ]) {
    const file = path.join(work, name);
    const n = (await page.evaluate(() => window.texspaceViewer.state())).textureLoads;
    await page.setInputFiles('#texFile', file);
    await waitTexture(re, n);
    const [w, h] = /(\d+)×(\d+)/.exec((await page.evaluate(() => window.texspaceViewer.state())).texture).slice(1).map(Number);
    await checkFourAzimuths(t, name, file, w / h);
  }
});

test('relight layouts from ../shared/data/ptm, dropped on the viewport, relit as texspace relight quad', { skip }, async (t) => {
  for (const dir of ['relight-ptm-rgb', 'relight-ptm-lrgb', 'relight-hsh']) {
    const d = path.join(shared, dir);
    const files = readdirSync(d).filter((f) => /^(info\.json|plane_\d+\.jpg)$/.test(f)).map((f) => path.join(d, f));
    const n = (await page.evaluate(() => window.texspaceViewer.state())).textureLoads;
    await dropFiles(files);
    await waitTexture(/info\.json/, n);
    const info = JSON.parse(readFileSync(path.join(d, 'info.json'), 'utf8'));
    await checkFourAzimuths(t, dir, d, info.width / info.height);
  }
});

test('tablet1.ptm (PTM_FORMAT_JPEG_LRGB, decoded in wasm), chosen in the file input, relit as texspace relight quad', { skip }, async (t) => {
  const n = (await page.evaluate(() => window.texspaceViewer.state())).textureLoads;
  await page.setInputFiles('#texFile', tablet);
  await waitTexture(/tablet1\.ptm \(PTM_FORMAT_JPEG_LRGB/, n);
  const [w, h] = /(\d+)×(\d+)/.exec((await page.evaluate(() => window.texspaceViewer.state())).texture).slice(1).map(Number);
  await checkFourAzimuths(t, 'tablet1.ptm', tablet, w / h);
});

// Orders 2 and 4 against the renderer (the shader's first and last term
// blocks; order 3's nine terms are the relight-hsh layout's, compared
// above), order 3 loaded and relit: the suite's time stays in bounds.
test('HSH .rti of orders 2 and 4 (texspace texture convert), dropped on the viewport, relit as texspace relight quad; order 3 loads and relights', { skip }, async (t) => {
  for (const order of [2, 4]) {
    const file = path.join(work, `tablet-hsh${order}.rti`);
    assert.match(readFileSync(file).subarray(0, 8).toString('latin1'), /^#HSH1\.2/, file);
    const n = (await page.evaluate(() => window.texspaceViewer.state())).textureLoads;
    await dropFiles([file]);
    await waitTexture(new RegExp(`tablet-hsh${order}\\.rti \\(HSH order ${order},`), n);
    const [w, h] = /(\d+)×(\d+)/.exec((await page.evaluate(() => window.texspaceViewer.state())).texture).slice(1).map(Number);
    await checkFourAzimuths(t, `order-${order} .rti`, file, w / h);
  }
  const n = (await page.evaluate(() => window.texspaceViewer.state())).textureLoads;
  await dropFiles([path.join(work, 'tablet-hsh3.rti')]);
  await waitTexture(/tablet-hsh3\.rti \(HSH order 3,/, n);
  await clickLight(30, 40);
  const a = await pixels(page);
  await clickLight(210, 40);
  const b = await pixels(page);
  const d = meanAbsDiff(a, b);
  t.diagnostic(`order-3 .rti: lit from 30° and from 210°, mean |Δ| ${d.toFixed(2)}`);
  // Over the whole canvas (the background is equal): the same picture gives 0.
  assert.ok(d > 2, `the order-3 .rti responds to the light (${d.toFixed(2)})`);
});

test('a file the viewer does not read is refused with a message naming it, and the texture stays', { skip }, async () => {
  const before = await page.evaluate(() => window.texspaceViewer.state());
  const cases = [
    ['photo.png', Buffer.from('89504e470d0a1a0a0000000d49484452', 'hex'), /photo\.png: not a texture the viewer reads/],
    ['cut.ptm', readFileSync(tablet).subarray(0, 4000), /cut\.ptm/],
    ['cut.rti', readFileSync(path.join(work, 'tablet-hsh3.rti')).subarray(0, 300), /cut\.rti/],
  ];
  for (const [name, bytes, re] of cases) {
    const f = path.join(work, name);
    writeFileSync(f, bytes);
    await page.setInputFiles('#texFile', f);
    await page.waitForFunction(() => document.getElementById('error').textContent, null, { timeout: 30_000 });
    const st = await page.evaluate(() => window.texspaceViewer.state());
    assert.match(st.error, re);
    assert.match(await page.locator('#viewError').textContent(), re, 'the banner over the picture says it too');
    assert.equal(st.texture, before.texture, 'the previous texture stays');
    assert.equal(st.textureLoads, before.textureLoads);
    // Clear the message for the next case (a texture that loads).
    await page.evaluate(() => window.texspaceViewer.set({}));
  }
});

test('no page errors (relight comparison)', { skip }, () => {
  assert.deepEqual(problems, []);
});
