// Browser test of the segmentation studio: load the phantom, seed region growing in the talus
// cartilage, undo, paint, save, check the saved label map against the phantom's true labels, check
// that `jointsynth segment` replays the ops log to the same file byte for byte, and keep screenshots.
//   node studio_e2e.mjs --jointsynth BIN --modules NODE_MODULES --out ARTEFACT_DIR
import { spawn, execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';

const args = Object.fromEntries(
  process.argv.slice(2).reduce((acc, a, i, all) => (a.startsWith('--') ? [...acc, [a.slice(2), all[i + 1]]] : acc), []));
const require = createRequire(path.join(path.resolve(args.modules), 'noop.js'));
const { chromium } = require('playwright-core');
const out = path.resolve(args.out);
fs.mkdirSync(out, { recursive: true });

const TALUS_CARTILAGE = 4;
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}

// NIfTI-1 (uncompressed .nii) label map → {dims, data}.
function readNifti(file) {
  const b = fs.readFileSync(file);
  const dims = [b.readInt16LE(42), b.readInt16LE(44), b.readInt16LE(46)];
  const type = b.readInt16LE(70);
  const offset = Math.round(b.readFloatLE(108));
  const n = dims[0] * dims[1] * dims[2];
  const data = new Uint16Array(n);
  for (let v = 0; v < n; ++v) {
    if (type === 512) data[v] = b.readUInt16LE(offset + 2 * v);
    else if (type === 4) data[v] = b.readInt16LE(offset + 2 * v);
    else if (type === 2) data[v] = b[offset + v];
    else throw new Error(`unexpected NIfTI datatype ${type}`);
  }
  return { dims, data };
}

// Our gzip .seg.nrrd (voxel/segmentation/segmentation_io.h) → {dims, data, header}.
function readSegNrrd(file) {
  const b = fs.readFileSync(file);
  const end = b.indexOf('\n\n');
  const header = b.subarray(0, end).toString('utf8');
  const sizes = header.match(/^sizes: (\d+) (\d+) (\d+)$/m).slice(1).map(Number);
  const raw = zlib.gunzipSync(b.subarray(end + 2));
  return { dims: sizes, data: new Uint16Array(raw.buffer, raw.byteOffset, raw.length / 2), header };
}

const idx = (d, i, j, k) => i + d[0] * (j + d[1] * k);

// 1. The phantom at the subtalar size (256 × 256 × 86), and its true labels.
const volume = path.join(out, 'phantom.nii.gz');
const truthFile = path.join(out, 'truth.nii');
execFileSync(args.jointsynth, ['phantom', volume, '--large', '--labels-out', truthFile, '--force'], { stdio: 'inherit' });
const truth = readNifti(truthFile);
const d = truth.dims;

// A seed a user would pick: the axial slice with the most talus cartilage, and in it the voxel with
// the most talus cartilage in its 5 × 5 neighbourhood.
let bestK = 0, bestCount = -1;
for (let k = 0; k < d[2]; ++k) {
  let n = 0;
  for (let j = 0; j < d[1]; ++j) for (let i = 0; i < d[0]; ++i) n += truth.data[idx(d, i, j, k)] === TALUS_CARTILAGE;
  if (n > bestCount) { bestCount = n; bestK = k; }
}
let seed = null, bestScore = -1;
for (let j = 2; j < d[1] - 2; ++j) for (let i = 2; i < d[0] - 2; ++i) {
  if (truth.data[idx(d, i, j, bestK)] !== TALUS_CARTILAGE) continue;
  let s = 0;
  for (let b = -2; b <= 2; ++b) for (let a = -2; a <= 2; ++a) s += truth.data[idx(d, i + a, j + b, bestK)] === TALUS_CARTILAGE;
  if (s > bestScore) { bestScore = s; seed = [i, j, bestK]; }
}
console.log(`seed ${seed} (axial slice ${bestK}: ${bestCount} talus cartilage voxels)`);

// 2. The studio on a free port.
const saved = path.join(out, 'saved.seg.nrrd');
const opsLog = path.join(out, 'ops.toml');
for (const f of [saved, opsLog]) fs.rmSync(f, { force: true });
const studio = spawn(args.jointsynth, ['studio', volume, '--port', '0', '--out', saved, '--ops-log', opsLog, '--force'],
  { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let text = '';
  studio.stdout.on('data', (chunk) => {
    text += chunk;
    const m = text.match(/http:\/\/127\.0\.0\.1:\d+\//);
    if (m) resolve(m[0]);
  });
  studio.on('exit', (code) => reject(new Error(`studio exited with ${code}`)));
  setTimeout(() => reject(new Error('studio did not print its address')), 60000);
});
console.log(`studio at ${url}`);

const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox'] });
const page = await browser.newPage({ viewport: { width: 1700, height: 1000 } });
page.on('pageerror', (e) => check(false, `page error: ${e.message}`));
const shot = (name) => page.screenshot({ path: path.join(out, name) });
const timings = {};
try {
  await page.goto(url);
  await page.waitForFunction(() => window.studio && window.studio.ready, null, { timeout: 60000 });
  await shot('01_loaded.png');

  // Show the seed's axial slice, pick the talus cartilage and region growing (window statistics).
  await page.evaluate((k) => {
    const s = document.querySelector('[data-testid=slider-axial]');
    s.value = k;
    s.dispatchEvent(new Event('input'));
  }, bestK);
  await page.click('[data-testid=structure-4]');
  await page.check('input[name=tool][value=grow]');
  await page.fill('#deviation', '3.5');
  await page.fill('#window', '1');
  await page.selectOption('#statistics', 'window');
  const canvas = page.locator('[data-testid=canvas-axial]');
  await page.waitForTimeout(300);
  const box = await canvas.boundingBox();
  // Axial display coordinates: u = i, v = j (voxel/segmentation/slice_display.h); the view shows the whole slice.
  const at = { x: ((seed[0] + 0.5) / d[0]) * box.width, y: ((seed[1] + 0.5) / d[1]) * box.height };
  const click = async () => {
    const before = await page.evaluate(() => window.studio.lastResult);
    await canvas.click({ position: at });
    await page.waitForFunction((b) => window.studio.lastResult && window.studio.lastResult !== b && !window.studio.busy, before);
    return page.evaluate(() => ({ result: window.studio.lastResult, timing: window.studio.lastTiming }));
  };
  const grow = await click();
  timings.grow_slice = grow.timing;
  check(grow.result.changed_voxels > 100 && !grow.result.unmarked, `grow marked ${grow.result.changed_voxels} voxels`);
  check(JSON.stringify(grow.result.seed) === JSON.stringify(seed), `the click hit the seed voxel ${grow.result.seed}`);
  await shot('02_grow.png');

  // Save once here to compare the grown region with the true cartilage of the slice.
  await page.click('[data-testid=save]');
  await page.waitForFunction(() => /saved/.test(document.querySelector('[data-testid=status]').textContent));
  {
    const s = readSegNrrd(saved);
    let both = 0, a = 0, b = 0;
    for (let j = 0; j < d[1]; ++j) for (let i = 0; i < d[0]; ++i) {
      const x = s.data[idx(d, i, j, bestK)] === TALUS_CARTILAGE, y = truth.data[idx(d, i, j, bestK)] === TALUS_CARTILAGE;
      both += x && y; a += x; b += y;
    }
    const dice = (2 * both) / (a + b);
    timings.grow_slice_dice = dice;
    check(dice >= 0.95, `grown talus cartilage in slice ${bestK}: Dice ${dice.toFixed(4)} against the true labels`);
  }

  // 3D region growing from the same seed is an unmark (the seed is marked): check the rule, then undo it.
  await page.selectOption('#scope', '3d');
  const grow3d = await click();
  timings.grow_3d_unmark = grow3d.timing;
  check(grow3d.result.unmarked, 'clicking a marked voxel unmarks');
  await page.click('[data-testid=undo]');
  await page.waitForFunction(() => /undo done/.test(document.querySelector('[data-testid=status]').textContent));
  await page.selectOption('#scope', 'slice');

  // Undo the slice grow: no talus cartilage left.
  await page.click('[data-testid=undo]');
  await page.waitForFunction(() => /undo done/.test(document.querySelector('[data-testid=status]').textContent));
  const stats = await page.evaluate(() => fetch('/api/stats').then((r) => r.json()));
  check(!stats.counts[String(TALUS_CARTILAGE)], `after undo no talus cartilage is marked (${JSON.stringify(stats.counts)})`);
  await shot('03_undo.png');

  // Paint at the seed (radius 2 mm).
  await page.check('input[name=tool][value=paint]');
  await page.fill('#radius_mm', '2');
  const paint = await click();
  timings.paint = paint.timing;
  check(paint.result.changed_voxels > 10, `paint marked ${paint.result.changed_voxels} voxels`);
  await shot('04_paint.png');

  // Save and check the saved label map.
  await page.click('[data-testid=save]');
  await page.waitForFunction(() => /saved/.test(document.querySelector('[data-testid=status]').textContent));
  const s = readSegNrrd(saved);
  check(/Segment3_Name:=talus cartilage/.test(s.header) && /Segment3_LabelValue:=4/.test(s.header), 'seg.nrrd names the segments');
  let painted = 0, outside = 0;
  const spacing = s.header.match(/space directions: \(([^,]+),[^)]*\) \([^,]+,([^,]+),[^)]*\)/).slice(1).map(Number);
  for (let v = 0; v < s.data.length; ++v) {
    if (s.data[v] === 0) continue;
    if (s.data[v] !== TALUS_CARTILAGE) { outside += 1; continue; }
    painted += 1;
    const i = v % d[0], j = Math.floor(v / d[0]) % d[1], k = Math.floor(v / (d[0] * d[1]));
    const r = Math.hypot((i - seed[0]) * spacing[0], (j - seed[1]) * spacing[1]);
    if (k !== seed[2] || r > 2 + 1e-9) outside += 1;
  }
  check(painted === paint.result.changed_voxels && outside === 0,
    `saved map holds exactly the painted disc (${painted} voxels, ${outside} elsewhere)`);

  // Nested zoom and back, and a hot colour map, for the screenshots.
  await page.check('input[name=tool][value=zoom]');
  const drag = async (x0, y0, x1, y1) => {
    await page.mouse.move(box.x + x0, box.y + y0);
    await page.mouse.down();
    await page.mouse.move(box.x + x1, box.y + y1, { steps: 4 });
    await page.mouse.up();
    await page.waitForTimeout(300);
  };
  await drag(at.x - 80, at.y - 80, at.x + 80, at.y + 80);
  await drag(100, 100, 320, 320);
  await shot('05_nested_zoom.png');
  const back = page.locator('[data-testid=view-axial] button.back');
  check(await back.isEnabled(), 'zoom stack has a back button');
  await back.click();
  await back.click();
  await page.waitForTimeout(300);
  check(await back.isDisabled(), 'back returns to the whole slice');
  await page.selectOption('#cmap-kind', 'hot');
  await page.selectOption('#shading', 'smooth');
  await page.waitForTimeout(500);
  await shot('06_hot_smooth.png');
} finally {
  await browser.close();
  studio.kill('SIGTERM');
  await new Promise((r) => studio.on('exit', r));
}

// The ops log replays to the saved file byte for byte.
const replay = path.join(out, 'replay.seg.nrrd');
execFileSync(args.jointsynth, ['segment', volume, '--script', opsLog, '--out', replay, '--force'], { stdio: 'inherit' });
check(Buffer.compare(fs.readFileSync(replay), fs.readFileSync(saved)) === 0, 'segment --script ops.toml reproduces saved.seg.nrrd byte for byte');
fs.writeFileSync(path.join(out, 'timings.json'), JSON.stringify(timings, null, 1));
console.log('timings (ms):', JSON.stringify(timings));
console.log(`artefacts in ${out}`);
process.exit(failures ? 1 : 0);
