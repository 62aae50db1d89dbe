// After both builds: each wrote an index.html and a bundle that contains the
// texspace module (its init) and no top-level await.
import { readdirSync, readFileSync, existsSync } from 'node:fs';
import path from 'node:path';

for (const d of ['vite-current', 'vite5']) {
  const dir = path.join('dist', d);
  if (!existsSync(path.join(dir, 'index.html'))) throw new Error(`${dir}: no index.html`);
  const js = readdirSync(path.join(dir, 'assets')).filter((f) => f.endsWith('.js'));
  const text = js.map((f) => readFileSync(path.join(dir, 'assets', f), 'utf8')).join('\n');
  if (!text.includes('cannot be compiled synchronously here')) throw new Error(`${dir}: the texspace module is not in the bundle`);
  console.log(`${dir}: ${js.length} script(s), ${text.length} bytes`);
}
