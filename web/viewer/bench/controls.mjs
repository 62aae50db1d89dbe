// The viewer's time for a control change on a 1.8M-triangle mesh (the vase
// at 1200×750 quads): the built viewer (dist/) in headless Chromium, the
// panel's controls driven as a person does; the time is the page's own
// measurement of the update (state.lastChange: `ms` from the control's
// event to the frames applied — the worker's computation and the transfer
// included — and `mainMs`, the part that ran on the main thread; not the
// GPU upload or the draw, which SwiftShader makes unrepresentative),
// against a full rebuild measured in the same run.
//
//   npm run build && node bench/controls.mjs [AROUNDxUP]
import { chromium } from 'playwright-core';
import { serve } from '../scripts/server.js';
import { dist, CHROMIUM } from '../test/common.js';

const size = process.argv[2] ?? '1200x750';
const server = await serve(dist);
const browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'] });
const page = await browser.newPage({ viewport: { width: 640, height: 360 } });
await page.goto(`${server.url}?vase=${size}&mode=flat`);
await page.waitForSelector('body[data-ready="1"]', { timeout: 600_000 });
const last = () => page.evaluate(async () => (await window.texspaceViewer.settled(), window.texspaceViewer.state().lastChange));
const summary = (await page.evaluate(() => window.texspaceViewer.state())).summary.split('\n')[0];
console.log(summary);
const rows = [];
const time = async (label, act) => {
  const ms = [];
  const main = [];
  let what = '';
  for (let i = 0; i < 3; i++) {
    await act(i);
    const l = await last();
    ms.push(l.ms);
    main.push(l.mainMs);
    what = l.what;
  }
  const med = (a) => [...a].sort((x, y) => x - y)[1];
  rows.push({ label, what, ms: med(ms), mainMs: med(main) });
  const tm = (await last()).timings;
  const split = what === 'uniforms only' || !tm ? '' : `; last run: ${Object.entries(tm).map(([k, v]) => `${k} ${v.toFixed(0)}`).join(', ')} ms`;
  console.log(`${label}: ${what}, median ${med(ms).toFixed(0)} ms (${ms.map((m) => m.toFixed(0)).join(', ')}), main thread ${med(main).toFixed(0)} ms${split}`);
};
const rules = ['upper', 'lower', 'geometric', 'estimate'];
for (const mode of (process.env.MODES ?? 'flat,smooth').split(',')) {
  await page.selectOption('#mode', mode);
  await time(`${mode}: full rebuild (scene chosen again)`, async () => {
    await page.selectOption('#scene', 'quad');
    await page.selectOption('#scene', 'vase');
  });
  await time(`${mode}: rule`, (i) => page.selectOption('#rule', rules[i]));
  await time(`${mode}: depth (one slider step)`, async (i) => {
    await page.focus('#depth');
    await page.keyboard.press(i % 2 ? 'ArrowLeft' : 'ArrowRight');
  });
  await time(`${mode} → per pixel and back`, async (i) => {
    await page.selectOption('#mode', i % 2 ? mode : 'pixel');
  });
}
await browser.close();
await server.close();
