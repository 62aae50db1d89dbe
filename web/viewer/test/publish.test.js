// `texspace publish`: the folder it writes, served by a static file server
// on 127.0.0.1 (scripts/server.js: files only, nothing else; the folder as
// a sub-folder of the site for the desktop page, as its root for the
// phone), opened in
// Chromium: the page shows the object, and the mouse (and a finger on a
// phone-sized, touch-only page) moves the light and changes the picture.
// Requests that leave the folder's server fail the test: the page must need
// nothing from elsewhere.
//
// Published: spot (../shared/data/meshes/spot, OBJ) with tablet1.ptm
// (JPEG LRGB, copied as it is) and with an uncompressed RGB .ptm (converted
// to the relight layout). Writes publish-page.png to a temporary folder, or
// to docs/ with TEXSPACE_UPDATE_DOCS=1 (the README's screenshot).
//
// Needs the CLI ($TEXSPACE_CLI or target/{release,debug}/texspace) and
// ../shared/data; skips with a message without them.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readdirSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { serve } from '../scripts/server.js';
import { CHROMIUM, dist, repoDir, shared, sharedData, skip as noBrowser, stats, meanAbsDiff } from './common.js';

const CLI = [process.env.TEXSPACE_CLI, ...['release', 'debug'].map((p) => path.join(repoDir, 'target', p, 'texspace'))].find((p) => p && existsSync(p));
const tablet = path.join(shared, 'hp-tablet', 'tablet1.ptm');
const spot = path.join(sharedData, 'meshes', 'spot', 'spot_triangulated.obj');
const skip = noBrowser || (!CLI && 'no texspace CLI (cargo build -p texspace-cli, or set TEXSPACE_CLI)') || (![tablet, spot].every(existsSync) && 'no ../shared/data (tablet1.ptm, spot)');
const docsDir = process.env.TEXSPACE_UPDATE_DOCS ? path.join(repoDir, 'docs') : mkdtempSync(path.join(tmpdir(), 'texspace-publish-shots-'));

let browser;
let work;
const problems = [];
const run = (args) => execFileSync(CLI, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, TEXSPACE_VIEWER_DIR: dist } });

before(async () => {
  if (skip) return;
  work = mkdtempSync(path.join(tmpdir(), 'texspace-publish-'));
  browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'] });
});

after(async () => {
  await browser?.close();
});

function folderSize(dir) {
  let n = 0;
  for (const e of readdirSync(dir, { withFileTypes: true })) n += e.isDirectory() ? folderSize(path.join(dir, e.name)) : statSync(path.join(dir, e.name)).size;
  return n;
}

/** Open a published folder served on 127.0.0.1; fails on any request elsewhere. */
async function open(folder, context = {}, { subfolder = false } = {}) {
  // Served as the site's root, or as a sub-folder of a site (relative URLs).
  const server = await serve(subfolder ? path.dirname(folder) : folder);
  const ctx = await browser.newContext({ deviceScaleFactor: 1, ...context });
  const page = await ctx.newPage();
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('console', (m) => m.type() === 'error' && problems.push(`console.error: ${m.text()}`));
  const foreign = [];
  page.on('request', (r) => {
    if (!r.url().startsWith(server.url) && !/^(data|blob):/.test(r.url())) foreign.push(r.url());
  });
  await page.goto(subfolder ? `${server.url}${path.basename(folder)}/` : server.url);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 60_000 });
  return { page, server, ctx, foreign };
}

async function shot(page) {
  const r = await page.evaluate(() => window.texspaceViewer.readPixels());
  return { ...r, data: Buffer.from(r.data, 'base64') };
}

for (const [what, texture, texRe, layout] of [
  ['tablet1.ptm (JPEG, copied)', () => tablet, /tablet1\.ptm.*copied/, false],
  [
    'an uncompressed .ptm (converted to the relight layout)',
    () => {
      const p = path.join(work, 'tablet-rgb.ptm');
      if (!existsSync(p)) run(['texture', 'convert', tablet, '--rgb', '--out', p]);
      return p;
    },
    /converted to the relight layout/,
    true,
  ],
]) {
  test(`texspace publish spot + ${what}: served on 127.0.0.1, shows the object, the mouse and a finger move the light`, { skip }, async (t) => {
    const out = path.join(work, layout ? 'site-layout' : 'site');
    const report = run(['publish', spot, '--texture', texture(), '--out', out, '--title', 'Spot & the HP tablet']);
    t.diagnostic(report.trim());
    assert.match(report, texRe);
    const size = folderSize(out);
    const said = /\(\d+ files, ([\d.]+) (KiB|MiB) in all\)/.exec(report);
    assert.ok(said, report);
    const kib = Number(said[1]) * (said[2] === 'MiB' ? 1024 : 1);
    assert.ok(Math.abs(kib * 1024 - size) <= 0.06 * size + 1024, `reported ${said[0]}, the folder holds ${size} bytes`);
    assert.ok(existsSync(path.join(out, 'index.html')) && existsSync(path.join(out, 'object.glb')));
    assert.equal(existsSync(path.join(out, 'texture', 'info.json')), layout);

    const { page, server, ctx, foreign } = await open(out, { viewport: { width: 960, height: 640 } }, { subfolder: true });
    try {
      const st = await page.evaluate(() => window.texspaceViewer.state());
      assert.equal(st.error, '', 'no error');
      assert.equal(st.scene, 'file');
      assert.match(st.summary, /spot_triangulated|object\.glb/);
      assert.match(st.texture, layout ? /texture\/ \(ptm rgb/ : /texture\.ptm \(PTM_FORMAT_JPEG_LRGB/);
      assert.equal(await page.title(), 'Spot & the HP tablet — relightable (texspace)');
      assert.equal(await page.locator('#panel').isVisible(), false, 'no panel on a published page');
      assert.equal(await page.locator('#pubTitle').textContent(), 'Spot & the HP tablet');

      // The object covers a good part of the picture.
      const a = await shot(page);
      const sa = stats(a);
      t.diagnostic(`lit fraction ${sa.lit.toFixed(3)}, mean ${sa.mean.toFixed(1)}`);
      assert.ok(sa.lit > 0.08, `the object is visible (${(100 * sa.lit).toFixed(1)}% of the picture)`);

      // Drag the light from the left to the right with the mouse.
      const box = await page.locator('#view canvas').boundingBox();
      await page.mouse.move(box.x + box.width * 0.2, box.y + box.height * 0.45);
      await page.mouse.down();
      await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.4, { steps: 4 });
      await page.mouse.move(box.x + box.width * 0.8, box.y + box.height * 0.45, { steps: 4 });
      await page.mouse.up();
      const b = await shot(page);
      const L = (await page.evaluate(() => window.texspaceViewer.state())).light;
      assert.ok(L[0] > 0.3, `the light followed the mouse to the right: ${L}`);
      const d = meanAbsDiff(a, b);
      t.diagnostic(`mouse: light ${L.map((v) => v.toFixed(2))}, mean |Δ| ${d.toFixed(2)}`);
      assert.ok(d > 1.5, `moving the light changes the picture (mean |Δ| ${d.toFixed(2)})`);
      if (!layout) {
        mkdirSync(docsDir, { recursive: true });
        await page.screenshot({ path: path.join(docsDir, 'publish-page.png') });
      }
      assert.deepEqual(foreign, [], 'nothing fetched from elsewhere');
    } finally {
      await ctx.close();
      await server.close();
    }

    // A phone: touch only, portrait; a tap on the left then on the right.
    const phone = await open(out, { viewport: { width: 390, height: 700 }, hasTouch: true, isMobile: true });
    try {
      const box = await phone.page.locator('#view canvas').boundingBox();
      await phone.page.touchscreen.tap(box.x + box.width * 0.15, box.y + box.height * 0.5);
      const left = await shot(phone.page);
      const Ll = (await phone.page.evaluate(() => window.texspaceViewer.state())).light;
      await phone.page.touchscreen.tap(box.x + box.width * 0.85, box.y + box.height * 0.5);
      const right = await shot(phone.page);
      const Lr = (await phone.page.evaluate(() => window.texspaceViewer.state())).light;
      assert.ok(Ll[0] < -0.3 && Lr[0] > 0.3, `the light follows the finger: ${Ll} then ${Lr}`);
      const d = meanAbsDiff(left, right);
      t.diagnostic(`phone: mean |Δ| ${d.toFixed(2)} between a tap on the left and one on the right`);
      assert.ok(d > 1.5, `the picture changes (${d.toFixed(2)})`);
      assert.ok(stats(right).lit > 0.05, 'the object is visible on the phone');
      assert.deepEqual(phone.foreign, []);
    } finally {
      await phone.ctx.close();
      await phone.server.close();
    }
  });
}

test('a published folder missing its texture shows the mesh and says what is missing', { skip }, async () => {
  const out = path.join(work, 'site-broken');
  run(['publish', spot, '--texture', tablet, '--out', out]);
  rmSync(path.join(out, 'texture.ptm'));
  const { page, server, ctx } = await open(out, { viewport: { width: 800, height: 600 } });
  try {
    const st = await page.evaluate(() => window.texspaceViewer.state());
    assert.match(st.error, /texture not loaded: texture\.ptm: HTTP 404/);
    assert.match(await page.locator('#viewError').textContent(), /texture\.ptm: HTTP 404/);
    assert.equal(st.scene, 'file', 'the mesh is shown all the same');
    // Chromium logs the 404 itself: that one is expected here.
    for (let i = problems.length - 1; i >= 0; i--) if (/status of 404/.test(problems[i])) problems.splice(i, 1);
  } finally {
    await ctx.close();
    await server.close();
  }
});

test('no page errors (published pages)', { skip }, () => {
  assert.deepEqual(problems, []);
});
