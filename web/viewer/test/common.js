// What the browser test files share: paths, the Chromium launch, the served
// viewer, pixel read-back and statistics. Not a test file itself (node
// --test runs test/*.test.js).
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { serve } from '../scripts/server.js';

const here = path.dirname(fileURLToPath(import.meta.url));
export const viewerDir = path.resolve(here, '..');
export const repoDir = path.resolve(viewerDir, '..', '..');
export const dist = path.join(viewerDir, 'dist');
export const sharedData = path.resolve(repoDir, '..', 'shared', 'data');
export const shared = path.join(sharedData, 'ptm');
export const CHROMIUM = process.env.CHROMIUM ?? ['/usr/bin/chromium', '/usr/bin/chromium-browser'].find((p) => existsSync(p));
export const skip = !CHROMIUM ? 'no Chromium (apt-get install chromium, or set CHROMIUM)' : !existsSync(path.join(dist, 'index.html')) ? 'the viewer is not built (npm run build)' : false;

/** Serve dist/ (and ../shared/data/ptm under /extra/), launch Chromium. Resolves to {server, browser, newPage(viewport)}. */
export async function launch(problems) {
  const server = await serve(dist, existsSync(shared) ? shared : null);
  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--enable-unsafe-webgpu', '--use-webgpu-adapter=swiftshader'],
  });
  const newPage = async (viewport = { width: 1280, height: 720 }, query = '') => {
    const page = await browser.newPage({ viewport, deviceScaleFactor: 1 });
    page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
    page.on('console', (m) => {
      if (m.type() === 'error') problems.push(`console.error: ${m.text()}`);
    });
    await page.goto(server.url + query);
    await page.waitForSelector('body[data-ready="1"]', { timeout: 60_000 });
    return page;
  };
  return { server, browser, newPage };
}

/** The canvas read back: {width, height, data: Buffer RGBA, bottom row first}. */
export async function pixels(page) {
  const r = await page.evaluate(() => window.texspaceViewer.readPixels());
  return { ...r, data: Buffer.from(r.data, 'base64') };
}

/** Statistics over the canvas: mean and spread of luminance, lit fraction. */
export function stats({ data }) {
  const bg = [0x15, 0x17, 0x1b];
  let sum = 0;
  let sum2 = 0;
  let lit = 0;
  const n = data.length / 4;
  for (let i = 0; i < data.length; i += 4) {
    const y = 0.3 * data[i] + 0.59 * data[i + 1] + 0.11 * data[i + 2];
    sum += y;
    sum2 += y * y;
    if (Math.abs(data[i] - bg[0]) + Math.abs(data[i + 1] - bg[1]) + Math.abs(data[i + 2] - bg[2]) > 24) lit++;
  }
  const mean = sum / n;
  return { mean, sd: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), lit: lit / n };
}

export function meanAbsDiff(a, b) {
  assert.equal(a.data.length, b.data.length);
  let s = 0;
  for (let i = 0; i < a.data.length; i += 4) s += Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) + Math.abs(a.data[i + 2] - b.data[i + 2]);
  return s / ((a.data.length / 4) * 3);
}
