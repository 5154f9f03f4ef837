// Browser test of the three result pages: a run's (simulate a default-method scene, cube over sphere
// without its `method` line, three steps, with its report), a range-of-motion map's (rom, 3 × 3 on the
// same scene) and an in-vivo comparison's (invivo, two cubes against four translated frames). Each
// index.html is opened from disk in headless Chromium and checked for what a user sees: every image
// decodes, the page logs no console error and no request fails, no text's box leaves its container
// (the DOM's bounding boxes: every element inside its parent unless an ancestor scrolls, and inside
// the page's width), every plot's SVG text inside the SVG and every axis label with its unit, f
// carries its unit, and the run page's trust panel and stop_reason legend are there.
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


// The map: 3 × 3 nodes of the same scene.
const rom = path.join(out, 'rom');
execFileSync(args.jointsynth, ['rom', scene, '--grid', 'horizontal=0:1.6:0.8', '--grid', 'depth=-1:1:1', '--out', rom,
  '--threads', '2', '--quiet', '--no-boundary'], { stdio: 'inherit' });
// The in-vivo comparison: two cubes, the upper sliding 0.1 ... 0.9 mm in four frames.
const twoCubes = path.join(path.dirname(args.scene), 'two_cubes.toml');
const translation = (x) => `1,0,0,${x},0,1,0,0,0,0,1,0,0,0,0,1\n`;
fs.writeFileSync(path.join(out, 'calc.txt'), [0, 0, 0, 0].map(translation).join(''));
fs.writeFileSync(path.join(out, 'talus.txt'), [0.1, 0.35, 0.6, 0.9].map(translation).join(''));
const invivo = path.join(out, 'invivo');
execFileSync(args.jointsynth, ['invivo', twoCubes, '--fixed-kinematics', path.join(out, 'calc.txt'),
  '--moving-kinematics', path.join(out, 'talus.txt'), '--out', invivo, '--threads', '2'], { stdio: 'ignore' });

// Every element whose box leaves its parent's (by more than a pixel) where no ancestor scrolls or
// clips, and every element wider than the page: "tag.class 'text…' (box) outside (box)".
function clippedElements() {
  const bad = [];
  const pageWidth = document.documentElement.clientWidth;
  const scrolls = (e) => { const s = getComputedStyle(e); return /(auto|scroll|hidden)/.test(s.overflowX + s.overflowY); };
  const name = (e) => `${e.tagName.toLowerCase()}${e.className && typeof e.className === 'string' ? '.' + e.className : ''} '${(e.textContent || '').trim().slice(0, 40)}'`;
  for (const e of document.body.querySelectorAll('*')) {
    const r = e.getBoundingClientRect();
    if (r.width === 0 && r.height === 0) continue;
    let inScroller = false;
    for (let a = e.parentElement; a && a !== document.body; a = a.parentElement) if (scrolls(a)) { inScroller = true; break; }
    if (inScroller) continue;
    if (r.right > pageWidth + 1 || r.left < -1) bad.push(`${name(e)} (${r.left.toFixed(0)}..${r.right.toFixed(0)}) outside the page width ${pageWidth}`);
    const p = e.parentElement.getBoundingClientRect();
    if (r.left < p.left - 1 || r.right > p.right + 1 || r.top < p.top - 1 || r.bottom > p.bottom + 1)
      bad.push(`${name(e)} [${r.left.toFixed(0)},${r.top.toFixed(0)},${r.right.toFixed(0)},${r.bottom.toFixed(0)}] outside its parent [${p.left.toFixed(0)},${p.top.toFixed(0)},${p.right.toFixed(0)},${p.bottom.toFixed(0)}]`);
  }
  return bad;
}

// A plot's SVG opened on its own: every <text>'s box inside the SVG's, and the texts that label an
// axis (drawn rotated along y, or the line below the x tick labels) all carry a "(unit)".
async function checkSvg(page, file) {
  await page.goto(pathToFileURL(file).href, { waitUntil: 'load' });
  const r = await page.evaluate(() => {
    const svg = document.querySelector('svg');
    const box = svg.getBoundingClientRect();
    const texts = [...document.querySelectorAll('text')].map((t) => ({ s: t.textContent.trim(), b: t.getBoundingClientRect() }))
      .filter((t) => t.s.length > 0);
    const outside = texts.filter((t) => t.b.left < box.left - 1 || t.b.right > box.right + 1 || t.b.top < box.top - 1 || t.b.bottom > box.bottom + 1)
      .map((t) => `'${t.s}' [${t.b.left.toFixed(0)},${t.b.top.toFixed(0)},${t.b.right.toFixed(0)},${t.b.bottom.toFixed(0)}]`);
    const vertical = texts.filter((t) => t.b.height > 2.5 * t.b.width && t.s.length > 3).map((t) => t.s);
    return { outside, vertical, count: texts.length, w: box.width, h: box.height };
  });
  check(r.count > 0 && r.outside.length === 0, `${path.relative(out, file)}: ${r.count} texts inside the ${r.w}x${r.h} figure${r.outside.length ? ': ' + r.outside.join('; ') : ''}`);
  check(r.vertical.length > 0, `${path.relative(out, file)}: its y axis labels are found (${r.vertical.length})`);
  const noUnit = r.vertical.filter((s) => !/\((deg|mm|mm2|mm²|s|0 \/ 1 \/ 2)\)/.test(s) && !/^f = /.test(s));
  check(noUnit.length === 0, `${path.relative(out, file)}: every y axis label has a unit${noUnit.length ? ': ' + noUnit.join('; ') : ''}`);
}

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
  check((await page.$('#trust')) !== null && body.includes('How much to trust this'), 'the run page has its trust panel');
  const clipped = await page.evaluate(clippedElements);
  check(clipped.length === 0, `run page: no text outside its container${clipped.length ? ': ' + clipped.slice(0, 5).join('; ') : ''}`);
  await page.screenshot({ path: path.join(out, 'index.png'), fullPage: true });
  // The check itself: a caption pushed 3000 px to the right is found.
  const planted = await page.evaluate((find) => {
    const span = document.createElement('span');
    span.textContent = 'planted overflow';
    span.style.cssText = 'position:relative;left:3000px';
    document.querySelector('figcaption').appendChild(span);
    return eval(`(${find})`)().filter((m) => m.includes('planted overflow')).length;
  }, clippedElements.toString());
  check(planted > 0, `the clipping check finds a planted overflow (${planted})`);

  for (const [dir, what, expect] of [[rom, 'rom page', ['How much to trust this', 'The feasible region', 'f = A/D (mm)']],
    [invivo, 'invivo page', ['Verdict: the model', 'Errors against the measured motion', 'f = A/D (mm)']]]) {
    await page.goto(pathToFileURL(path.join(dir, 'index.html')).href, { waitUntil: 'load' });
    const imgs = await page.$$eval('img', (all) => all.map((i) => ({ src: i.getAttribute('src'), ok: i.complete && i.naturalWidth > 0 })));
    check(imgs.length > 0 && imgs.every((i) => i.ok), `${what}: every image decodes (${JSON.stringify(imgs)})`);
    const text = await page.textContent('body');
    for (const e of expect) check(text.includes(e), `${what}: shows '${e}'`);
    const c = await page.evaluate(clippedElements);
    check(c.length === 0, `${what}: no text outside its container${c.length ? ': ' + c.slice(0, 5).join('; ') : ''}`);
    await page.screenshot({ path: path.join(out, `${path.basename(dir)}.png`), fullPage: true });
  }
  check(errors.length === 0, `no console errors or failed requests${errors.length ? ': ' + errors.join('; ') : ''}`);
  for (const svg of [path.join(run, 'plots', 'dofs.svg'), path.join(run, 'plots', 'measures.svg'), path.join(rom, 'f.svg'),
    path.join(rom, 'feasible.svg'), path.join(rom, 'dofs.svg'), path.join(invivo, 'dofs.svg'), path.join(invivo, 'f.svg')])
    await checkSvg(page, svg);
} finally {
  await browser.close();
}
console.log(`artefacts in ${out}`);
process.exit(failures ? 1 : 0);
