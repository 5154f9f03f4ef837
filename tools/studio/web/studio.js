// jointsynth studio page: three linked multiplanar views over the C++ server (tools/studio).
// The server does every tool and renders every slice; this page only maps clicks to display
// coordinates (u, v) of a slice (voxel/segmentation/slice_display.h) and keeps the view state (slice, zoom stack).
'use strict';

const VIEW_WIDTH = 420;  // canvas width in pixels; the height follows the slice's physical aspect
const PLANES = ['sagittal', 'coronal', 'axial'];

const state = {
  info: null,
  cursor: [0, 0, 0],  // ijk shared by the three views
  structure: 4,
  views: {},
  busy: false,
  lastResult: null,
  lastTiming: null,
  ready: false,
};
window.studio = state;  // for tests and the console

const $ = (id) => document.getElementById(id);

function setStatus(text, error) {
  const s = $('status');
  s.textContent = text;
  s.title = text;  // the whole text, where the header cuts it short
  s.className = error ? 'error' : '';
}

async function api(path, body) {
  const init = body === undefined ? { method: 'GET' }
    : { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) };
  const res = await fetch(path, init);
  const json = await res.json();
  if (!res.ok) throw new Error(json.error || res.statusText);
  return json;
}

// Display coordinates of voxel ijk in a plane, and back (slice_display.h's table).
function toView(plane, ijk) {
  const p = state.info.planes[plane];
  const [fixed, au, av] = p.axes;
  const v = p.flip_v ? p.size[1] - 1 - ijk[av] : ijk[av];
  return { slice: ijk[fixed], u: ijk[au], v };
}
function fromView(plane, slice, u, v) {
  const p = state.info.planes[plane];
  const [fixed, au, av] = p.axes;
  const ijk = [0, 0, 0];
  ijk[fixed] = slice;
  ijk[au] = u;
  ijk[av] = p.flip_v ? p.size[1] - 1 - v : v;
  return ijk;
}

function region(view) {
  const p = state.info.planes[view.plane];
  return view.stack.length ? view.stack[view.stack.length - 1] : { u0: 0, v0: 0, u1: p.size[0], v1: p.size[1] };
}

function makeView(plane) {
  const p = state.info.planes[plane];
  const el = document.createElement('div');
  el.className = 'view';
  el.dataset.testid = 'view-' + plane;
  el.innerHTML = `<div class="title"><span>${plane} <span class="idx"></span></span>
      <button class="back" title="previous magnification" disabled>back</button></div>
    <canvas width="${VIEW_WIDTH}" height="${VIEW_WIDTH}" data-testid="canvas-${plane}"></canvas>
    <input type="range" min="0" max="${p.count - 1}" data-testid="slider-${plane}">`;
  $('views').appendChild(el);
  const view = {
    plane, el, canvas: el.querySelector('canvas'), slider: el.querySelector('input'),
    back: el.querySelector('.back'), idx: el.querySelector('.idx'), stack: [], slice: 0, bitmap: null,
  };
  view.slider.addEventListener('input', () => {
    const ijk = state.cursor.slice();
    ijk[p.axes[0]] = Number(view.slider.value);
    setCursor(ijk);
    renderAll();
  });
  view.back.addEventListener('click', () => {
    view.stack.pop();
    render(view);
  });
  let down = null;
  view.canvas.addEventListener('mousedown', (e) => { down = { x: e.offsetX, y: e.offsetY }; });
  view.canvas.addEventListener('mousemove', (e) => {
    if (!down || tool() !== 'zoom') return;
    draw(view, { x0: down.x, y0: down.y, x1: e.offsetX, y1: e.offsetY });
  });
  view.canvas.addEventListener('mouseup', (e) => {
    if (!down) return;
    const start = down;
    down = null;
    onRelease(view, start, { x: e.offsetX, y: e.offsetY });
  });
  return view;
}

// Continuous display coordinates of a canvas pixel.
function canvasToUV(view, x, y) {
  const r = region(view);
  return { u: r.u0 + (x / view.canvas.width) * (r.u1 - r.u0), v: r.v0 + (y / view.canvas.height) * (r.v1 - r.v0) };
}

function tool() { return document.querySelector('input[name=tool]:checked').value; }

async function onRelease(view, a, b) {
  const t = tool();
  if (t === 'zoom') {
    if (Math.abs(b.x - a.x) < 4 || Math.abs(b.y - a.y) < 4) return draw(view);
    const p = canvasToUV(view, Math.min(a.x, b.x), Math.min(a.y, b.y));
    const q = canvasToUV(view, Math.max(a.x, b.x), Math.max(a.y, b.y));
    view.stack.push({ u0: p.u, v0: p.v, u1: q.u, v1: q.v });  // nested: inside the current region
    return render(view);
  }
  const uv = canvasToUV(view, b.x, b.y);
  const p = state.info.planes[view.plane];
  const u = Math.min(p.size[0] - 1, Math.max(0, Math.floor(uv.u)));
  const v = Math.min(p.size[1] - 1, Math.max(0, Math.floor(uv.v)));
  const ijk = fromView(view.plane, view.slice, u, v);
  if (t === 'navigate') {
    setCursor(ijk);
    return renderAll();
  }
  await runOp(view, u, v, ijk);
}

function opParams(t) {
  const num = (id) => Number($(id).value);
  const p = {};
  if (t === 'paint' || t === 'grow_distance') p.radius_mm = num('radius_mm');
  if (t === 'grow' || t === 'grow_distance') {
    p.deviation = num('deviation');
    p.statistics = $('statistics').value;
    p.window = Math.round(num('window'));
  }
  if (t === 'grow_threshold') { p.lower = num('lower'); p.upper = num('upper'); }
  p.overwrite = $('overwrite').checked;
  return p;
}

async function runOp(view, u, v, ijk) {
  if (state.busy) return;
  state.busy = true;
  const t0 = performance.now();
  try {
    const t = tool();
    const body = Object.assign({
      tool: t, plane: $('scope').value === '3d' ? '3d' : view.plane, structure: state.structure,
      view: view.plane, slice: view.slice, u, v,
    }, opParams(t));
    const r = await api('/api/op', body);
    const t1 = performance.now();
    setCursor(ijk);
    await renderAll();
    const t2 = performance.now();
    state.lastResult = r;
    state.lastTiming = { server_ms: r.ms, request_ms: t1 - t0, total_ms: t2 - t0 };
    setStatus(`${t} ${r.unmarked ? 'unmarked' : 'marked'} ${r.changed_voxels} voxels · tool ${r.ms.toFixed(1)} ms · click→redraw ${(t2 - t0).toFixed(0)} ms`);
    $('last').textContent = JSON.stringify(r, null, 1);
    updateButtons(r);
  } catch (e) {
    setStatus(e.message, true);
  } finally {
    state.busy = false;
  }
}

function setCursor(ijk) {
  state.cursor = ijk.slice();
  for (const plane of PLANES) {
    const view = state.views[plane];
    view.slice = toView(plane, ijk).slice;
    view.slider.value = view.slice;
    view.idx.textContent = `${view.slice + 1}/${state.info.planes[plane].count}`;
  }
}

let revision = 0;
async function render(view) {
  const r = region(view);
  const q = new URLSearchParams({
    plane: view.plane, index: view.slice, width: VIEW_WIDTH,
    region: [r.u0, r.v0, r.u1, r.v1].join(','), rev: ++revision,
  });
  const res = await fetch('/api/slice?' + q);
  if (!res.ok) { setStatus((await res.json()).error, true); return; }
  view.bitmap = await createImageBitmap(await res.blob());
  view.back.disabled = view.stack.length === 0;
  draw(view);
}

function renderAll() { return Promise.all(PLANES.map((p) => render(state.views[p]))); }

// The slice, the linked cursor (the other two views' planes) and a zoom rubber band.
function draw(view, band) {
  if (!view.bitmap) return;
  const c = view.canvas;
  if (c.height !== view.bitmap.height) c.height = view.bitmap.height;
  const g = c.getContext('2d');
  g.drawImage(view.bitmap, 0, 0);
  const r = region(view);
  const at = toView(view.plane, state.cursor);
  const x = ((at.u + 0.5 - r.u0) / (r.u1 - r.u0)) * c.width;
  const y = ((at.v + 0.5 - r.v0) / (r.v1 - r.v0)) * c.height;
  g.strokeStyle = 'rgba(255, 230, 0, 0.5)';
  g.lineWidth = 1;
  g.beginPath();
  g.moveTo(x, 0); g.lineTo(x, c.height);
  g.moveTo(0, y); g.lineTo(c.width, y);
  g.stroke();
  if (band) {
    g.strokeStyle = '#0ff';
    g.strokeRect(band.x0, band.y0, band.x1 - band.x0, band.y1 - band.y0);
  }
}

function updateButtons(r) {
  $('undo').disabled = !r.can_undo;
  $('redo').disabled = !r.can_redo;
}

async function undoRedo(which) {
  try {
    const r = await api('/api/' + which, {});
    updateButtons(r);
    await renderAll();
    setStatus(`${which} ${r.ok ? 'done' : '(nothing to ' + which + ')'}`);
  } catch (e) { setStatus(e.message, true); }
}

async function save() {
  try {
    const r = await api('/api/save', {});
    setStatus(`saved ${r.path} (${r.ms.toFixed(0)} ms)`);
    state.lastSave = r;
  } catch (e) { setStatus(e.message, true); }
}

// ---- structures ----
function hex(rgb) { return '#' + rgb.map((x) => Math.round(x * 255).toString(16).padStart(2, '0')).join(''); }
function unhex(h) { return [1, 3, 5].map((i) => parseInt(h.substr(i, 2), 16) / 255); }

function buildStructures(list) {
  const box = $('structures');
  box.innerHTML = '';
  for (const s of list) {
    const row = document.createElement('div');
    row.className = 'structure';
    row.innerHTML = `<input type="radio" name="structure" value="${s.label}" data-testid="structure-${s.label}">
      <span class="name">${s.label} ${s.name.replace(/</g, '&lt;')}</span>
      <input type="color" value="${hex(s.color)}" title="colour">
      <input type="range" min="0" max="1" step="0.05" value="${s.alpha}" title="alpha">`;
    const [radio, , color, alpha] = row.querySelectorAll('input, span');
    radio.checked = s.label === state.structure;
    radio.addEventListener('change', () => { state.structure = s.label; sendDisplay(); });
    const update = async () => {
      try {
        await api('/api/structure', { label: s.label, color: unhex(color.value), alpha: Number(alpha.value) });
        renderAll();
      } catch (e) { setStatus(e.message, true); }
    };
    color.addEventListener('change', update);
    alpha.addEventListener('change', update);
    box.appendChild(row);
  }
}

// ---- colour map ----
function colormapSpec() {
  const kind = $('cmap-kind').value;
  if (kind === 'grey') return { kind: 'ramp', start: [0, 0, 0], rate: [1, 1, 1] };
  if (kind === 'hot') return { kind: 'ramp', start: [0, -1, -2], rate: [3, 3, 3] };
  if (kind === 'ramp') {
    const n = (id) => Number($(id).value);
    return { kind: 'ramp', start: [n('sr'), n('sg'), n('sb')], rate: [n('rr'), n('rg'), n('rb')] };
  }
  const points = $('spline').value.trim().split('\n').map((l) => l.trim().split(/[\s,]+/).map(Number));
  return { kind: 'spline', points };
}

function previewColormap(spec) {
  // A rough preview (linear between spline points; the server's curve is the monotone cubic).
  const c = $('cmap-preview');
  const g = c.getContext('2d');
  for (let x = 0; x < c.width; ++x) {
    const t = x / (c.width - 1);
    let rgb;
    if (spec.kind === 'ramp') rgb = [0, 1, 2].map((k) => Math.min(1, Math.max(0, spec.start[k] + spec.rate[k] * t)));
    else {
      const p = spec.points;
      let k = 0;
      while (k < p.length - 2 && t > p[k + 1][0]) ++k;
      const f = Math.min(1, Math.max(0, (t - p[k][0]) / (p[k + 1][0] - p[k][0] || 1)));
      rgb = [1, 2, 3].map((i) => p[k][i] + f * (p[k + 1][i] - p[k][i]));
    }
    g.fillStyle = hex(rgb);
    g.fillRect(x, 0, 1, c.height);
  }
}

async function sendDisplay() {
  const spec = colormapSpec();
  $('ramp-table').style.display = $('cmap-kind').value === 'ramp' ? '' : 'none';
  $('spline-box').style.display = $('cmap-kind').value === 'spline' ? '' : 'none';
  const body = {
    colormap: spec,
    window: $('wauto').checked ? null : [Number($('wlo').value), Number($('whi').value)],
    shading: $('shading').value,
    highlight: $('highlight').checked ? state.structure : 0,
  };
  try {
    await api('/api/display', body);
    previewColormap(spec);
    await renderAll();
  } catch (e) { setStatus(e.message, true); }
}

function showParams() {
  const t = tool();
  for (const el of document.querySelectorAll('.params label')) {
    el.style.display = el.dataset.for.split(' ').includes(t) ? '' : 'none';
  }
}

async function main() {
  state.info = await api('/api/info');
  const info = state.info;
  $('volume-info').textContent =
    `${info.dims.join('×')} voxels, ${info.spacing_mm.map((x) => x.toFixed(3)).join('×')} mm → ${info.save_path}`;
  $('volume-info').title = $('volume-info').textContent;
  $('wlo').value = Math.round(info.range[0]);
  $('whi').value = Math.round(info.range[1]);
  for (const plane of PLANES) state.views[plane] = makeView(plane);
  buildStructures(info.structures);
  setCursor(info.dims.map((n) => Math.floor(n / 2)));
  updateButtons(info);
  for (const el of document.querySelectorAll('input[name=tool]')) el.addEventListener('change', showParams);
  showParams();
  for (const id of ['cmap-kind', 'sr', 'rr', 'sg', 'rg', 'sb', 'rb', 'spline', 'wlo', 'whi', 'wauto', 'shading', 'highlight'])
    $(id).addEventListener('change', sendDisplay);
  $('undo').addEventListener('click', () => undoRedo('undo'));
  $('redo').addEventListener('click', () => undoRedo('redo'));
  $('save').addEventListener('click', save);
  document.addEventListener('keydown', (e) => {
    if (!(e.ctrlKey || e.metaKey)) return;
    if (e.key === 'z' && !e.shiftKey) { e.preventDefault(); undoRedo('undo'); }
    if (e.key === 'y' || (e.key === 'Z' && e.shiftKey)) { e.preventDefault(); undoRedo('redo'); }
  });
  await sendDisplay();
  state.ready = true;
  setStatus('ready');
}

main().catch((e) => setStatus(e.message, true));
