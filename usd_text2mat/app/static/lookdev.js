// The lookdev page: the stage drawn with three.js under an image-based studio environment; click an object,
// type what it is made of, see it lit; Apply records the edit, Save writes the looks layer through /v1/assign.
// The page keeps its state on window.lookdev (read by tests/test_lookdev_page.py through a real browser).
import * as THREE from './three/three.module.js';
import { OrbitControls } from './three/addons/OrbitControls.js';
import { RoomEnvironment } from './three/addons/RoomEnvironment.js';

const $ = (id) => document.getElementById(id);
const hash = new URLSearchParams(location.hash.slice(1));
const stagePath = hash.get('stage') || '';
const outputPath = hash.get('output') || stagePath.replace(/\.(usd|usda|usdc|usdz)$/i, '') + '.looks.usda';
// Asked for first: the service reads the stage while this page prefilters its environment (below).
const sceneRequest = stagePath ? call('/v1/scene?stage=' + encodeURIComponent(stagePath)) : null;
sceneRequest?.catch(() => {}); // handled where main() awaits it

//: Cube face size of the studio environment before it is prefiltered (three's default is 256).
const ENV_SIZE = 64;

const state = {
  ready: false, error: null, picked: null, prompt: '', lastLook: null, edits: [], undone: [], saved: null,
  parts: new Map(), // prim path -> {obj, index}: where each part of each placed gprim is drawn
  meshes: [], lastPaintMs: null,
};
window.lookdev = state;

const canvas = $('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.toneMapping = THREE.ACESFilmicToneMapping;
renderer.outputColorSpace = THREE.SRGBColorSpace;
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x3a3b3f);
const pmrem = new THREE.PMREMGenerator(renderer);
const envStart = performance.now();
scene.environment = pmrem.fromScene(new RoomEnvironment(), 0.04).texture;
renderer.getContext().finish();
state.envMs = performance.now() - envStart; // the environment prefiltered (software GL: mostly shader compiles)
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1e6);
const controls = new OrbitControls(camera, canvas);
const root = new THREE.Group();
scene.add(root);

function resize() {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
}

function draw() {
  renderer.render(scene, camera);
}
controls.addEventListener('change', draw);
window.addEventListener('resize', () => { resize(); draw(); });

function floats(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}

async function call(path, body) {
  const init = body === undefined ? {} : {
    method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body),
  };
  const res = await fetch(path, init);
  const doc = await res.json();
  if (!res.ok) throw new Error((doc.error && doc.error.message) || res.statusText);
  return doc;
}

// Our OpenPBR parameters on three's MeshPhysicalMaterial (docs/lookdev.md has the table).
function applyParams(mat, p) {
  const c = p.base_color;
  mat.color.setRGB(c[0], c[1], c[2], THREE.LinearSRGBColorSpace);
  mat.metalness = p.base_metalness;
  mat.roughness = p.specular_roughness;
  mat.ior = Math.min(Math.max(p.specular_ior, 1.0), 2.333);
  mat.specularIntensity = p.specular_weight;
  mat.transmission = p.transmission_weight;
  if (p.transmission_color) mat.attenuationColor.setRGB(...p.transmission_color, THREE.LinearSRGBColorSpace);
  mat.thickness = p.transmission_weight > 0 ? 0.05 : 0;
  mat.clearcoat = p.coat_weight;
  mat.clearcoatRoughness = p.coat_roughness;
  mat.sheen = p.fuzz_weight;
  if (p.fuzz_color) mat.sheenColor.setRGB(...p.fuzz_color, THREE.LinearSRGBColorSpace);
  mat.sheenRoughness = p.fuzz_roughness;
  mat.iridescence = p.thin_film_weight;
  mat.iridescenceIOR = p.thin_film_ior;
  mat.iridescenceThicknessRange = [p.thin_film_thickness * 1000, p.thin_film_thickness * 1000];
  mat.anisotropy = p.specular_roughness_anisotropy;
  const e = Math.min(p.emission_luminance / 100, 4);
  mat.emissive.setRGB(p.emission_color[0] * e, p.emission_color[1] * e, p.emission_color[2] * e);
  mat.needsUpdate = true;
}

// Every property applyParams sets, so that Undo restores a look exactly.
const SCALARS = ['metalness', 'roughness', 'ior', 'specularIntensity', 'transmission', 'thickness', 'clearcoat',
  'clearcoatRoughness', 'sheen', 'sheenRoughness', 'iridescence', 'iridescenceIOR', 'anisotropy'];
const COLORS = ['color', 'attenuationColor', 'sheenColor', 'emissive'];

function snapshot(mat) {
  const s = { iridescenceThicknessRange: [...mat.iridescenceThicknessRange] };
  for (const k of SCALARS) s[k] = mat[k];
  for (const k of COLORS) s[k] = mat[k].clone();
  return s;
}

function restore(mat, s) {
  for (const k of SCALARS) mat[k] = s[k];
  for (const k of COLORS) mat[k].copy(s[k]);
  mat.iridescenceThicknessRange = [...s.iridescenceThicknessRange];
  mat.needsUpdate = true;
}

// The materials a pick reaches: every part at or below the path (a whole object, or one part).
function materialsUnder(path) {
  const out = new Set();
  for (const [p, where] of state.parts) {
    if (p === path || p.startsWith(path + '/')) out.add(where.obj.material[where.index]);
  }
  return [...out];
}

function build(doc) {
  if (doc.up === 'Z') root.rotation.x = -Math.PI / 2;
  for (const m of doc.meshes) {
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.BufferAttribute(floats(m.positions), 3));
    if (m.normals) geo.setAttribute('normal', new THREE.BufferAttribute(floats(m.normals), 3));
    else geo.computeVertexNormals();
    const mats = m.parts.map((p, i) => {
      geo.addGroup(p.start * 3, p.count * 3, i);
      const mat = new THREE.MeshPhysicalMaterial({ roughness: p.roughness, metalness: p.metallic,
        transparent: p.opacity < 1, opacity: p.opacity, side: THREE.DoubleSide });
      mat.color.setRGB(p.color[0], p.color[1], p.color[2], THREE.LinearSRGBColorSpace);
      return mat;
    });
    const n = m.instances.length;
    const obj = n > 1 ? new THREE.InstancedMesh(geo, mats, n) : new THREE.Mesh(geo, mats);
    m.instances.forEach((inst, k) => {
      const mtx = new THREE.Matrix4().fromArray(inst.matrix); // USD's row-vector matrix, read column-major
      if (n > 1) obj.setMatrixAt(k, mtx);
      else { obj.matrixAutoUpdate = false; obj.matrix.copy(mtx); }
      m.parts.forEach((p, i) => state.parts.set(p.name ? `${inst.path}/${p.name}` : inst.path, { obj, index: i }));
    });
    if (n > 1) { obj.instanceMatrix.needsUpdate = true; obj.computeBoundingSphere(); }
    obj.userData = { parts: m.parts, instances: m.instances };
    root.add(obj);
    state.meshes.push(obj);
  }
  root.updateMatrixWorld(true);
  const box = new THREE.Box3().setFromObject(root);
  const size = box.getSize(new THREE.Vector3()).length() || 1;
  const centre = box.getCenter(new THREE.Vector3());
  camera.position.copy(centre).add(new THREE.Vector3(0.6, 0.45, 0.8).multiplyScalar(size));
  camera.near = size / 1000; camera.far = size * 100; camera.updateProjectionMatrix();
  controls.target.copy(centre);
  controls.update();
}

// The prim path under a point of the canvas (CSS pixels from its top left), or null.
function pathAt(x, y) {
  const ndc = new THREE.Vector2((x / canvas.clientWidth) * 2 - 1, -(y / canvas.clientHeight) * 2 + 1);
  const ray = new THREE.Raycaster();
  ray.setFromCamera(ndc, camera);
  const hit = ray.intersectObjects(state.meshes, false)[0];
  if (!hit) return null;
  const { parts, instances } = hit.object.userData;
  const inst = instances[hit.instanceId ?? 0];
  const part = parts.find((p) => hit.faceIndex >= p.start && hit.faceIndex < p.start + p.count);
  return part && part.name ? `${inst.path}/${part.name}` : inst.path;
}

// Where a prim is drawn on the canvas (CSS pixels), for tests and for the breadcrumbs' highlight.
state.screenOf = (path) => {
  const where = state.parts.get(path);
  if (!where) return null;
  const { obj } = where;
  const pos = obj.geometry.attributes.position;
  const part = obj.userData.parts[where.index];
  const inst = obj.userData.instances.findIndex((i) => path === i.path || path.startsWith(i.path + '/'));
  const m = new THREE.Matrix4();
  if (obj.isInstancedMesh) obj.getMatrixAt(inst, m); else m.copy(obj.matrix);
  m.premultiply(root.matrixWorld);
  const tri = part.start + Math.floor(part.count / 2);
  const v = new THREE.Vector3();
  for (let k = 0; k < 3; k++) v.add(new THREE.Vector3().fromBufferAttribute(pos, tri * 3 + k));
  v.divideScalar(3).applyMatrix4(m).project(camera);
  return { x: (v.x + 1) / 2 * canvas.clientWidth, y: (1 - v.y) / 2 * canvas.clientHeight };
};
state.pathAt = pathAt;

// The world-space box of a prim's drawn triangles (every part at or below the path, in every instance drawn).
function boxOf(path) {
  const box = new THREE.Box3();
  const v = new THREE.Vector3();
  const m = new THREE.Matrix4();
  for (const [p, where] of state.parts) {
    if (p !== path && !p.startsWith(path + '/')) continue;
    const { obj } = where;
    const part = obj.userData.parts[where.index];
    const k = obj.userData.instances.findIndex((i) => p === i.path || p.startsWith(i.path + '/'));
    if (obj.isInstancedMesh) obj.getMatrixAt(k, m); else m.copy(obj.matrix);
    m.premultiply(root.matrixWorld);
    const pos = obj.geometry.attributes.position;
    for (let t = part.start * 3; t < (part.start + part.count) * 3; t++) box.expandByPoint(v.fromBufferAttribute(pos, t).applyMatrix4(m));
  }
  return box;
}

// Frame a prim: the camera looks at it from where it looks now, close enough that it fills the view (key F).
function frame(path) {
  const box = boxOf(path);
  if (box.isEmpty()) return false;
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  const radius = Math.max(sphere.radius, 1e-6);
  const half = THREE.MathUtils.degToRad(camera.fov / 2) * Math.min(camera.aspect, 1);
  const dir = camera.position.clone().sub(controls.target).normalize();
  controls.target.copy(sphere.center);
  camera.position.copy(sphere.center).add(dir.multiplyScalar((1.2 * radius) / Math.sin(half)));
  camera.near = radius / 100; camera.updateProjectionMatrix();
  controls.update();
  draw();
  return true;
}
state.frame = frame;
window.addEventListener('keydown', (e) => {
  if (e.key === 'f' && state.picked && document.activeElement !== $('prompt')) frame(state.picked);
});
// Milliseconds one frame of the whole scene takes to draw (median of n), for bench/lookdev_speed.py.
state.frameMs = (n = 20) => {
  const gl = renderer.getContext();
  const times = [];
  for (let i = 0; i < n; i++) {
    const t = performance.now();
    controls.rotateLeft?.(0.01);
    draw();
    gl.finish();
    times.push(performance.now() - t);
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(n / 2)];
};
state.colorOf = (path) => {
  const where = state.parts.get(path);
  return where ? where.obj.material[where.index].color.toArray() : null;
};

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

let down = null;
canvas.addEventListener('pointerdown', (e) => { down = [e.offsetX, e.offsetY]; });
canvas.addEventListener('pointerup', (e) => {
  if (down && Math.hypot(e.offsetX - down[0], e.offsetY - down[1]) < 4) pick(pathAt(e.offsetX, e.offsetY));
  down = null;
});

let timer = null;
let asked = 0;
let typedAt = 0;
//: Milliseconds after the last keystroke before the look is asked for (typing faster than this asks once).
const DEBOUNCE_MS = 25;
//: Looks already asked for, by prompt: a prompt seen before is shown at once, with no request and no debounce.
const looks = new Map();

async function preview(text) {
  const n = ++asked;
  const t0 = performance.now();
  let p = looks.get(text);
  if (p === undefined) {
    const doc = await call('/v1/predict', { prompts: [text], explain: true });
    p = doc.predictions[0];
    looks.set(text, p);
  }
  if (n !== asked || !state.picked) return; // a newer keystroke won
  state.lastLook = p;
  for (const mat of materialsUnder(state.picked)) applyParams(mat, p.params);
  previewing = true;
  draw();
  renderer.getContext().finish(); // the new look is on screen, not only queued
  state.lastPaintMs = performance.now() - t0;
  state.keyToPixelsMs = performance.now() - typedAt;
  state.prompt = text;
  $('reading').textContent = (p.explain && p.explain.reading ? p.explain.reading.map((r) => `${r.words}: ${r.role}`).join(' · ') : p.source);
  $('apply').disabled = false;
}
$('prompt').addEventListener('input', (e) => {
  clearTimeout(timer);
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
  resize();
  if (!stagePath) throw new Error('no stage: open /lookdev#stage=PATH (usd-text2mat lookdev STAGE prints it)');
  const t0 = performance.now();
  const doc = await sceneRequest;
  build(doc);
  draw();
  state.firstFrameMs = performance.now() - t0;
  state.ready = true;
  $('status').textContent = `${stagePath}: ${doc.prims} prims, ${doc.triangles.toLocaleString()} triangles`;
}
main().catch((err) => { state.error = err.message; $('status').textContent = err.message; });
