// Browser test of a run's report: simulate a default-method scene (cube over sphere without its
// `method` line, three steps) with its report, open index.html from disk in headless Chromium and
// check what a user sees: the animation and every plot decode, the page logs no console error and
// no request fails, f carries its unit, and stop_reason has a legend.
//   node report_e2e.mjs --jointsynth BIN --scene cube_over_sphere.toml --modules NODE_MODULES --out DIR
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const args = Object.fromEntries(
  process.argv.slice(2).reduce((acc, a, i, all) => (a.startsWith('--') ? [...acc, [a.slice(2), all[i + 1]]] : acc), []));
const require = createRequire(path.join(path.resolve(args.modules), 'noop.js'));
const { chromium } = require('playwright-core');
const out = path.resolve(args.out);
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}

// The default method: the bundled scene without its method line, three steps.
let text = fs.readFileSync(args.scene, 'utf8');
if (!text.includes('method = "thesis"\n')) throw new Error('the scene has no method line to remove');
text = text.replace('method = "thesis"\n', '').replace(/^to = .*$/m, 'to = 1.6');
const scene = path.join(out, 'default_method.toml');
fs.writeFileSync(scene, text);
const run = path.join(out, 'run');
execFileSync(args.jointsynth, ['simulate', scene, '--out', run, '--threads', '2', '--quiet'], { stdio: 'inherit' });
check(fs.readFileSync(path.join(run, 'scene.toml'), 'utf8').includes('method = "robust"'), 'the run used the default (robust) method');

const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox'] });
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  await page.goto(pathToFileURL(path.join(run, 'index.html')).href, { waitUntil: 'load' });
  // Every image has decoded (naturalWidth > 0 once loaded; a missing or corrupt file stays 0).
  const images = await page.$$eval('img', (all) => all.map((i) => ({ src: i.getAttribute('src'), complete: i.complete, w: i.naturalWidth, h: i.naturalHeight })));
  const animation = images.find((i) => i.src === 'animation.gif');
  check(animation && animation.complete && animation.w === 640 && animation.h === 480, `the animation loads (${JSON.stringify(animation)})`);
  for (const stem of ['dofs', 'measures']) {
    const plot = images.find((i) => i.src && i.src.startsWith(`plots/${stem}.`));
    check(plot && plot.complete && plot.w > 0, `the ${stem} plot loads (${JSON.stringify(plot)})`);
  }
  check(images.every((i) => i.complete && i.w > 0), `every image decodes (${images.length})`);
  const body = await page.textContent('body');
  check(body.includes('f = A/D (mm)'), 'f is given with its unit');
  check((await page.$('#stop-legend')) !== null && body.includes('line_search_stalled'), 'stop_reason has a legend');
  check(!/0\.00 s per step/.test(body), 'time per step is not printed as 0.00 s');
  await page.screenshot({ path: path.join(out, 'index.png'), fullPage: true });
  check(errors.length === 0, `no console errors or failed requests${errors.length ? ': ' + errors.join('; ') : ''}`);
} finally {
  await browser.close();
}
console.log(`artefacts in ${out}`);
process.exit(failures ? 1 : 0);
