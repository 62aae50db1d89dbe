// The panel and the messages, driven as a person does: bad files chosen in
// the mesh file input give a message that says what is wrong, shown over the
// viewport at 1280×720; choosing the same file again reloads it; no control
// of the panel is clipped at 1280×720 or 1920×1080 (measured from element
// boxes). Files: real ones from ../shared/data/meshes and broken copies the
// test writes (skips those cases with a message without ../shared).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdtempSync, readFileSync, writeFileSync, copyFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { launch, skip, sharedData } from './common.js';

const meshes = path.join(sharedData, 'meshes');
const noShared = !existsSync(meshes) && `no ${meshes} (../shared/data is absent)`;

let server;
let browser;
let newPage;
let page;
let work;
const problems = [];

before(async () => {
  if (skip) return;
  work = mkdtempSync(path.join(tmpdir(), 'texspace-panel-'));
  const l = await launch(problems);
  server = l.server;
  browser = l.browser;
  newPage = l.newPage;
  page = await newPage({ width: 1280, height: 720 });
});

after(async () => {
  await browser?.close();
  await server?.close();
});

const state = () => page.evaluate(() => window.texspaceViewer.state());

/** Choose files in the mesh input; resolves once a load or an error has come back. */
async function chooseMesh(files) {
  const before = await state();
  await page.evaluate(() => {
    document.getElementById('error').textContent = '';
  });
  await page.setInputFiles('#meshFile', files);
  await page.waitForFunction((n) => window.texspaceViewer.state().meshLoads > n || document.getElementById('error').textContent, before.meshLoads, { timeout: 30_000 });
  return state();
}

/** The banner over the viewport: its text, and whether all of it is on screen over the canvas. */
async function banner() {
  return page.evaluate(() => {
    const el = document.getElementById('viewError');
    const b = el.getBoundingClientRect();
    const v = document.querySelector('#view canvas').getBoundingClientRect();
    const shown = !el.hidden && getComputedStyle(el).display !== 'none' && b.width > 0 && b.height > 0;
    const inside = b.left >= v.left && b.right <= v.right && b.top >= 0 && b.bottom <= window.innerHeight;
    return { text: el.textContent, shown, inside, box: [b.left, b.top, b.right, b.bottom].map(Math.round) };
  });
}

async function expectError(files, re) {
  const st = await chooseMesh(files);
  assert.match(st.error, re);
  const b = await banner();
  assert.ok(b.shown && b.inside, `the message is over the viewport at 1280×720: ${JSON.stringify(b)}`);
  assert.match(b.text, re);
  assert.doesNotMatch(b.text, /[\u0000-\u0008\u000e-\u001f\ufffd]/, 'no binary in the message');
  return st.error;
}

/** A glTF (JSON + .bin + image, written to the work folder) edited by `edit`. */
function editedGltf(name, edit) {
  const dir = path.join(meshes, 'khronos-features', 'BoxTextured');
  const g = JSON.parse(readFileSync(path.join(dir, 'BoxTextured.gltf'), 'utf8'));
  edit(g);
  const out = path.join(work, name);
  writeFileSync(out, JSON.stringify(g));
  for (const f of ['BoxTextured0.bin', 'CesiumLogoFlat.png']) copyFileSync(path.join(dir, f), path.join(work, f));
  return [out, path.join(work, 'BoxTextured0.bin'), path.join(work, 'CesiumLogoFlat.png')];
}

test('bad mesh files: a message naming what is wrong, over the viewport at 1280×720', { skip: skip || noShared }, async (t) => {
  // The real box loads (and clears any message).
  const ok = await chooseMesh(editedGltf('box.gltf', () => {}));
  assert.equal(ok.error, '');
  assert.equal((await banner()).shown, false, 'no banner after a good file');

  // Texture coordinates only in TEXCOORD_1.
  const m1 = await expectError(
    editedGltf('box-uv1.gltf', (g) => {
      for (const m of g.meshes) for (const p of m.primitives) (p.attributes.TEXCOORD_1 = p.attributes.TEXCOORD_0), delete p.attributes.TEXCOORD_0;
    }),
    /box-uv1\.gltf: .*TEXCOORD_1.*TEXCOORD_0/,
  );
  // Texture coordinates on a lines primitive.
  const m2 = await expectError(
    editedGltf('box-lines.gltf', (g) => {
      for (const m of g.meshes) for (const p of m.primitives) p.mode = 1;
    }),
    /box-lines\.gltf: .*lines or points primitive/,
  );
  // An OBJ face naming a vertex past the end.
  const spot = readFileSync(path.join(meshes, 'spot', 'spot_triangulated.obj'), 'utf8');
  const nv = spot.split('\n').filter((l) => l.startsWith('v ')).length;
  writeFileSync(path.join(work, 'spot-bad.obj'), `${spot}\nf 1/1 2/2 99999/3\n`);
  const m3 = await expectError([path.join(work, 'spot-bad.obj')], new RegExp(`spot-bad\\.obj line \\d+: .*vertex 99999, but the file has ${nv} vertices`));
  // A corrupt and a truncated .glb.
  const fox = readFileSync(path.join(meshes, 'khronos-features', 'Fox.glb'));
  const corrupt = Buffer.from(fox);
  corrupt.fill(0xff, 40, 90);
  writeFileSync(path.join(work, 'fox-corrupt.glb'), corrupt);
  const m4 = await expectError([path.join(work, 'fox-corrupt.glb')], /fox-corrupt\.glb: corrupt: the JSON chunk .* is not valid JSON/);
  writeFileSync(path.join(work, 'fox-truncated.glb'), fox.subarray(0, 100_000));
  const m5 = await expectError([path.join(work, 'fox-truncated.glb')], /fox-truncated\.glb: truncated: the header says 162852 bytes, the file has 100000/);
  t.diagnostic([m1, m2, m3, m4, m5].join('\n'));

  // A good file afterwards clears the banner.
  assert.equal((await chooseMesh([path.join(meshes, 'spot', 'spot_triangulated.obj')])).error, '');
  assert.equal((await banner()).shown, false);
});

test('status codes are explained in words in the panel', { skip }, async () => {
  // Two triangles: one fine, one with all three corners on a line.
  writeFileSync(path.join(work, 'degenerate.obj'), 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 4/2 5/3\n');
  const st = await chooseMesh([path.join(work, 'degenerate.obj')]);
  assert.equal(st.error, '');
  const info = await page.textContent('#info');
  assert.match(info, /2 triangles, 1 ok \(1 zero area in space \(status 1: no frame\)\)/);
});

test('choosing the same file again reloads it', { skip }, async () => {
  const f = path.join(work, 'one.obj');
  writeFileSync(f, 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n');
  const a = await chooseMesh([f]);
  // The file changes on disk; the same choice again picks the change up.
  writeFileSync(f, 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nf 1/1 2/2 3/3\nf 2/2 4/4 3/3\n');
  const b = await chooseMesh([f]);
  assert.equal(b.meshLoads, a.meshLoads + 1);
  assert.match(b.summary, /one\.obj: 2 triangles/);
  // And once more, unchanged.
  const c = await chooseMesh([f]);
  assert.equal(c.meshLoads, b.meshLoads + 1);
});

test('no control of the panel is clipped at 1280×720 or 1920×1080 (element boxes)', { skip }, async (t) => {
  for (const viewport of [
    { width: 1280, height: 720 },
    { width: 1920, height: 1080 },
  ]) {
    const p = await newPage(viewport, '?overlay=1&rule=fixed');
    const r = await p.evaluate(() => {
      const panel = document.getElementById('panel');
      const pb = panel.getBoundingClientRect();
      const cs = getComputedStyle(panel);
      // The panel's content box (its scroll bar excluded).
      const left = pb.left + parseFloat(cs.borderLeftWidth) + parseFloat(cs.paddingLeft);
      const right = pb.left + panel.clientLeft + panel.clientWidth - parseFloat(cs.paddingRight);
      const bad = [];
      let n = 0;
      for (const el of panel.querySelectorAll('select, input, button, canvas, label, legend, fieldset, span, #info, #lightText, .bar')) {
        if (el.closest('[hidden]')) continue;
        const b = el.getBoundingClientRect();
        if (!b.width) continue;
        n++;
        if (b.left < left - 0.5 || b.right > right + 0.5) bad.push(`${el.tagName.toLowerCase()}#${el.id || el.textContent.trim().slice(0, 20)} [${b.left.toFixed(1)}, ${b.right.toFixed(1)}] outside [${left.toFixed(1)}, ${right.toFixed(1)}]`);
        // Text wider than its own box is cut off too (select values, spans).
        if ((el.tagName === 'SPAN' || el.tagName === 'LEGEND') && el.scrollWidth > el.clientWidth + 1 && el.clientWidth > 0) bad.push(`${el.tagName.toLowerCase()} "${el.textContent}" text ${el.scrollWidth}px in ${el.clientWidth}px`);
      }
      return { bad, n, overflow: panel.scrollWidth - panel.clientWidth };
    });
    t.diagnostic(`${viewport.width}×${viewport.height}: ${r.n} elements measured`);
    assert.ok(r.n > 30, `${r.n} elements measured`);
    assert.deepEqual(r.bad, [], `${viewport.width}×${viewport.height}`);
    assert.equal(r.overflow, 0, `${viewport.width}×${viewport.height}: the panel does not scroll sideways`);
    await p.close();
  }
});

test('no page errors (panel)', { skip }, () => {
  assert.deepEqual(problems, []);
});
