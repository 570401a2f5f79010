// The lookdev page: the stage drawn with three.js under an image-based studio environment (scene.js); click an
// object, type what it is made of, see it lit; Apply records the edit, Save writes the looks layer through
// /v1/assign. The page keeps its state on window.lookdev (read by tests/app/test_lookdev_routes_in_browser.py in a real browser).
import { applyParams, restore, snapshot } from './looks.js';
import { PREVIEW_SCALE, StageView } from './scene.js';

//: Milliseconds from the page's navigation to this module running (HTML, three.js fetched and compiled).
const moduleMs = performance.now();
const $ = (id) => document.getElementById(id);
const hash = new URLSearchParams(location.hash.slice(1));
const stagePath = hash.get('stage') || '';
const outputPath = hash.get('output') || stagePath.replace(/\.(usd|usda|usdc|usdz)$/i, '') + '.looks.usda';
// Asked for first: the service reads the stage while the view prefilters its environment (below).
const sceneRequest = stagePath ? call('/v1/scene?stage=' + encodeURIComponent(stagePath)) : null;
sceneRequest?.catch(() => {}); // handled where main() awaits it

const canvas = $('view');
const view = new StageView(canvas);
const state = {
  ready: false, error: null, picked: null, prompt: '', lastLook: null, edits: [], undone: [], saved: null, candidates: [],
  parts: view.parts, meshes: view.meshes, lastPaintMs: null, envMs: view.envMs, softwareGL: view.software,
  pathAt: (x, y) => view.pathAt(x, y), screenOf: (path) => view.screenOf(path), frame: (path) => view.frame(path),
};
window.lookdev = state;
const draw = () => view.draw();
const materialsUnder = (path) => view.materialsUnder(path);
window.addEventListener('resize', () => { view.resize(); draw(); });

async function call(path, body) {
  const init = body === undefined ? {} : {
    method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body),
  };
  const res = await fetch(path, init);
  const doc = await res.json();
  if (!res.ok) throw new Error((doc.error && doc.error.message) || res.statusText);
  return doc;
}

// Milliseconds one frame of the whole scene takes to draw, read back (median of n), at full resolution or as
// drawn while the user types or turns the view (`quick`), for bench/lookdev_speed.py.
state.frameMs = (n = 20, quick = false) => {
  const times = [];
  for (let i = 0; i < n; i++) {
    const t = performance.now();
    view.quietly(() => view.controls.rotateLeft?.(0.01)); // turns the view and updates the controls
    if (quick) view.drawQuick(); else draw();
    view.settle();
    times.push(performance.now() - t);
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(n / 2)];
};
// For tests: the place a click picked (its instance in the mesh), and where the camera looks.
state.pickedInstance = () => (view.picked ? view.picked.instanceId : null);
state.fullFrame = () => view.scale === 1; // the last frame drawn at full resolution (not a quick one)
state.target = () => view.controls.target.toArray();
state.colorOf = (path) => {
  const where = view.parts.get(path);
  return where ? view.materialOf(where).color.toArray() : null;
};

window.addEventListener('keydown', (e) => {
  if (e.key === 'f' && state.picked && document.activeElement !== $('prompt')) view.frame(state.picked);
});

// The looks the picked parts had before this pick's previews: what Undo restores, and what a new pick puts back
// when the preview was not applied.
let base = [];
let previewing = false;

function pick(path) {
  if (previewing) for (const [m, s] of base) restore(m, s);
  previewing = false;
  base = path ? materialsUnder(path).map((m) => [m, snapshot(m)]) : [];
  draw();
  state.picked = path;
  if (path) { // a faster first look for a new prompt; nothing waits for it (bench/lookdev_speed.py reads warmMs)
    const t = performance.now();
    state.warmMs = null;
    view.warmPrograms(path).then(() => { state.warmMs = performance.now() - t; }).catch(() => {});
  }
  $('path').textContent = path || 'nothing there';
  $('path').dataset.path = path || '';
  $('prompt').disabled = !path;
  const crumbs = $('crumbs');
  crumbs.textContent = '';
  if (path) {
    const segs = path.split('/').filter(Boolean);
    segs.forEach((s, i) => {
      const a = document.createElement('a');
      a.textContent = s;
      a.title = 'widen the pick to ' + '/' + segs.slice(0, i + 1).join('/');
      a.addEventListener('click', () => pick('/' + segs.slice(0, i + 1).join('/')));
      crumbs.appendChild(a);
    });
  }
}

view.onClick(pick);

let timer = null;
let asked = 0;
let typedAt = 0;
//: Milliseconds after the last keystroke before the look is asked for (typing faster than this asks once).
const DEBOUNCE_MS = 10;
//: Looks already asked for, by prompt: a prompt seen before is shown at once, with no request and no debounce.
const looks = new Map();

// How a prompt was read, word by word (the explain record's reading).
const readingOf = (explain) => explain.reading.map((r) => `${r.words}: ${r.role}`).join(' · ');

//: Looks offered as swatches beside a typed prompt's: its own and the same words with the next-nearest materials,
//: asked for this many milliseconds after its look is drawn (a keystroke before that cancels them).
const CANDIDATES = 5;
const OFFER_AFTER_MS = 250;
let offerTimer = null;
const srgb = (c) => Math.round(255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055));
const rgbCss = (lin, k = 1) => `rgb(${lin.map((c) => srgb(Math.min(1, Math.max(0, c * k)))).join(',')})`;

// A chip's paint for a look: its colour (a clear look's tint), lit from the top left - a metal's highlight
// bright and tinted, a rough surface's soft.
function chipCss(params) {
  const clear = params.transmission_weight >= 0.5 && params.transmission_color;
  const base = clear ? params.transmission_color : params.base_color;
  const shine = 1 - params.specular_roughness;
  const hi = params.base_metalness >= 0.5 ? rgbCss(base, 1 + shine) : rgbCss(base.map((c) => c + 0.5 * shine));
  return `radial-gradient(circle at 30% 30%, ${hi}, ${rgbCss(base)} 45%, ${rgbCss(base, 0.45)})`;
}

// The swatches for a typed prompt: asked for after its look is drawn (off the keystroke's path); a click shows
// that look on the pick as typing it would, and keeps the swatches.
async function showCandidates(text) {
  const doc = await call('/v1/predict', { prompts: [text], candidates: CANDIDATES });
  if (state.prompt !== text) return; // the user typed on
  const own = doc.predictions[0];
  const offered = [own, ...(own.candidates || [])];
  state.candidates = offered.map((c) => c.prompt);
  const box = $('candidates');
  box.textContent = '';
  for (const c of offered) {
    if (!looks.has(c.prompt)) looks.set(c.prompt, c);
    const row = document.createElement('div');
    const chip = document.createElement('span');
    chip.className = 'swatch';
    chip.style.background = chipCss(c.params);
    row.append(chip, c.prompt);
    row.title = c.source;
    row.addEventListener('click', () => {
      $('prompt').value = c.prompt;
      typedAt = performance.now();
      preview(c.prompt, false).catch((err) => { $('status').textContent = err.message; });
    });
    box.appendChild(row);
  }
}

async function preview(text, offer = true) {
  const n = ++asked;
  const t0 = performance.now();
  let p = looks.get(text);
  if (p === undefined) {
    // the look first; how it was read follows (explain), off the path from keystroke to pixels
    const doc = await call('/v1/predict', { prompts: [text] });
    p = doc.predictions[0];
    looks.set(text, p);
  }
  if (n !== asked || !state.picked) return; // a newer keystroke won
  const painted = performance.now();
  state.askMs = painted - t0; // the request (0 for a look seen before), for bench/lookdev_speed.py
  state.lastLook = p;
  for (const mat of materialsUnder(state.picked)) applyParams(mat, p.params);
  previewing = true;
  view.drawQuick(PREVIEW_SCALE); // at a sixteenth of the pixels; the full frame follows when typing stops
  view.settle(); // the new look is drawn, not only queued
  state.paintMs = performance.now() - painted; // the look set and one quick frame drawn
  state.lastPaintMs = performance.now() - t0;
  state.keyToPixelsMs = performance.now() - typedAt;
  state.prompt = text;
  $('reading').textContent = p.explain ? readingOf(p.explain) : p.source;
  if (!p.explain) {
    const look = p;
    call('/v1/predict', { prompts: [text], explain: true }).then((doc) => {
      look.explain = doc.predictions[0].explain;
      if (state.prompt === text) $('reading').textContent = readingOf(look.explain);
    }).catch(() => {}); // the look is shown; only its reading is missing
  }
  $('apply').disabled = false;
  clearTimeout(offerTimer);
  if (offer) { // once typing has paused: the swatches' predictions never queue before a keystroke's
    offerTimer = setTimeout(() => showCandidates(text).catch(() => {}), OFFER_AFTER_MS);
  }
}
$('prompt').addEventListener('input', (e) => {
  clearTimeout(timer);
  clearTimeout(offerTimer);
  typedAt = performance.now();
  const text = e.target.value.trim();
  if (!text) return;
  const show = () => preview(text).catch((err) => { $('status').textContent = err.message; });
  if (looks.has(text)) show(); // seen before: no request to wait for
  else timer = setTimeout(show, DEBOUNCE_MS);
});

function refreshEdits() {
  const ol = $('edits');
  ol.textContent = '';
  for (const e of state.edits) {
    const li = document.createElement('li');
    li.textContent = `${e.prim} ← ${e.prompt}`;
    ol.appendChild(li);
  }
  $('undo').disabled = !state.edits.length;
  $('redo').disabled = !state.undone.length;
  $('save').disabled = !state.edits.length;
}

$('apply').addEventListener('click', () => {
  if (!state.picked || !state.lastLook) return;
  const mats = materialsUnder(state.picked);
  state.edits.push({ prim: state.picked, prompt: state.prompt, params: state.lastLook.params, before: base });
  base = mats.map((m) => [m, snapshot(m)]); // the next preview of this pick starts from the applied look
  previewing = false;
  state.undone = [];
  refreshEdits();
});
$('undo').addEventListener('click', () => {
  const e = state.edits.pop();
  if (!e) return;
  for (const [m, s] of e.before) restore(m, s);
  state.undone.push(e);
  draw();
  refreshEdits();
});
$('redo').addEventListener('click', () => {
  const e = state.undone.pop();
  if (!e) return;
  for (const [m] of e.before) applyParams(m, e.params);
  state.edits.push(e);
  draw();
  refreshEdits();
});
async function save(overwrite) {
  return call('/v1/assign', { stage: stagePath, output: outputPath, overwrite,
    assignments: state.edits.map((e) => ({ prim: e.prim, prompt: e.prompt })) });
}
$('save').addEventListener('click', async () => {
  try {
    let doc;
    try {
      doc = await save(false);
    } catch (err) { // another stage's looks layer is there: only replaced when the user says so
      if (!/another stage/.test(err.message) || !window.confirm(`${err.message}\n\nReplace it?`)) throw err;
      doc = await save(true);
    }
    state.saved = doc;
    $('output').textContent = `wrote ${doc.output} (${doc.bindings.length} binding(s))`;
  } catch (err) {
    state.saved = { error: err.message };
    $('output').textContent = err.message;
  }
});
$('run').addEventListener('click', async () => {
  const ul = $('bound');
  ul.textContent = '';
  try {
    const doc = await call('/v1/apply', { stage: stagePath, text: $('paragraph').value, dry_run: true });
    const rep = doc.report;
    for (const b of rep.bindings) {
      const li = document.createElement('li');
      li.textContent = `${b.mention || b.prim} → ${b.prim} (${b.prompt})`;
      li.addEventListener('click', () => pick(b.prim));
      ul.appendChild(li);
    }
    for (const u of rep.unmatched) {
      const li = document.createElement('li');
      li.className = 'miss';
      li.textContent = `${u.mention || u.text}: ${u.reason}`;
      ul.appendChild(li);
    }
  } catch (err) {
    const li = document.createElement('li');
    li.className = 'miss';
    li.textContent = err.message;
    ul.appendChild(li);
  }
});

async function main() {
  view.resize();
  if (!stagePath) throw new Error('no stage: open /lookdev#stage=PATH (usd-text2mat lookdev STAGE prints it)');
  const t0 = performance.now();
  const doc = await sceneRequest;
  const t1 = performance.now();
  view.build(doc);
  const t2 = performance.now();
  draw();
  view.settle();
  const t3 = performance.now();
  // where the first frame's time went, after the environment: waiting for the scene, building it, drawing it
  state.timings = { moduleMs, viewMs: view.createdMs, sceneWaitMs: t1 - t0, buildMs: t2 - t1, drawMs: t3 - t2,
    drawCalls: view.renderer.info.render.calls };
  state.firstFrameMs = t3 - t0;
  state.ready = true;
  $('status').textContent = `${stagePath}: ${doc.prims} prims, ${doc.triangles.toLocaleString()} triangles`;
}
main().catch((err) => { state.error = err.message; $('status').textContent = err.message; });
