// A stage's scene (GET /v1/scene's format, docs/lookdev.md) drawn with three.js, for the lookdev page and the
// HTML report's 3D view: one mesh per distinct gprim, instanced where it stands many times, and the gprims that
// stand once merged per starting look (one draw call for many); each part's material found by its prim path (a
// merged part gets a material of its own when it is first reached), picking by ray, and where a prim is drawn.
import * as THREE from './three/three.module.js';
import { OrbitControls } from './three/addons/OrbitControls.js';
import { studioEnvironment } from './studio.js';

// Whether prim path `path` is `prim` or below it.
export function atOrBelow(path, prim) {
  return path === prim || path.startsWith(prim + '/');
}

function bytes(b64) {
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out.buffer;
}
const floats = (b64) => new Float32Array(bytes(b64));

// The prim path of a part where it is drawn: a merged part's own, else the place's path and the subset's name.
function partPath(inst, part) {
  if (part.path) return part.path;
  return part.name ? `${inst.path}/${part.name}` : inst.path;
}

// The position of corner `k` (triangle k / 3) of a geometry, indexed or not.
function corner(geo, k, out = new THREE.Vector3()) {
  return out.fromBufferAttribute(geo.attributes.position, geo.index ? geo.index.getX(k) : k);
}

// A mesh's draw groups from its parts' materials: one group for each run of parts that share a material.
function regroup(obj) {
  const geo = obj.geometry;
  geo.clearGroups();
  let run = null;
  for (const p of obj.userData.parts) {
    if (run && run.mat === p.mat && run.end === p.start) { run.end += p.count; continue; }
    if (run) geo.addGroup(run.start * 3, (run.end - run.start) * 3, run.mat);
    run = { start: p.start, end: p.start + p.count, mat: p.mat };
  }
  if (run) geo.addGroup(run.start * 3, (run.end - run.start) * 3, run.mat);
}

//: The share of the canvas's resolution a frame is drawn at while the user types or turns the view (a software
//: GL's frame costs in proportion to its pixels: a quarter of them is about a quarter of the time); the full
//: frame follows once nothing has changed for SETTLE_MS.
const QUICK_SCALE = 0.5;
//: The same while a typed prompt's look is previewed: a sixteenth of the pixels, so that the look shows within a
//: keystroke's time on a software GL; the full frame follows as above.
export const PREVIEW_SCALE = 0.25;
const SETTLE_MS = 250;

// Whether WebGL runs in software here (SwiftShader, llvmpipe): asked of a throwaway context, since a context's
// multisampling is fixed when it is made.
function softwareGL() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return false;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  const lose = gl.getExtension('WEBGL_lose_context');
  if (lose) lose.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(name);
}

//: The program features a look can switch on (three.js compiles a program per combination), and the
//: combinations predictions have, most common first: of 615 wording-set and bench prompts, 226 none, 85
//: anisotropy, 76 transmission, 45 sheen, 15 coat, 12 transmission + anisotropy, 6 + 6 + 5 the next three.
const NO_FEATURES = { transmission: 0, clearcoat: 0, sheen: 0, iridescence: 0, anisotropy: 0 };
const LOOK_FEATURES = [{}, { anisotropy: 0.5 }, { transmission: 1 }, { sheen: 1 }, { clearcoat: 1 },
  { transmission: 1, anisotropy: 0.5 }, { sheen: 1, anisotropy: 0.5 }, { clearcoat: 1, anisotropy: 0.5 },
  { clearcoat: 1, sheen: 1, anisotropy: 0.5 }];

export class StageView {
  // A renderer on `canvas` under the prefiltered studio environment (studio.js), ACES tone-mapped, orbit controls.
  constructor(canvas) {
    const created = performance.now();
    this.canvas = canvas;
    this.software = softwareGL();
    // multisampling on a GPU; none on a software GL, where resolving 4 samples a pixel cost 2-6x a frame
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !this.software, preserveDrawingBuffer: true });
    this.renderer.toneMapping = THREE.ACESFilmicToneMapping;
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x3a3b3f);
    const envStart = performance.now();
    this.scene.environment = studioEnvironment();
    this.envMs = performance.now() - envStart; // the environment prefiltered (on the CPU, in closed form)
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1e6);
    this.controls = new OrbitControls(this.camera, canvas);
    this.root = new THREE.Group();
    this.scene.add(this.root);
    this.parts = new Map(); // prim path -> {obj, index}: where each part of each placed gprim is drawn
    this.meshes = [];
    this.scale = 1;
    this.settleTimer = null;
    this.quiet = false; // the page moving the camera itself: no quick frame for that
    this.controls.addEventListener('change', () => { if (!this.quiet) this.drawQuick(); });
    this.createdMs = performance.now() - created; // the WebGL context, the environment, the controls
  }

  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    this.renderer.setPixelRatio((window.devicePixelRatio || 1) * this.scale);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(h, 1);
    this.camera.updateProjectionMatrix();
  }

  // Draw a full-resolution frame.
  draw() {
    clearTimeout(this.settleTimer);
    if (this.scale !== 1) { this.scale = 1; this.resize(); }
    this.renderer.render(this.scene, this.camera);
  }

  // Draw a frame at `scale` of the resolution now, and the full frame once nothing has changed for SETTLE_MS.
  drawQuick(scale = QUICK_SCALE) {
    clearTimeout(this.settleTimer);
    if (this.scale !== scale) { this.scale = scale; this.resize(); }
    this.renderer.render(this.scene, this.camera);
    this.settleTimer = setTimeout(() => this.draw(), SETTLE_MS);
  }

  // Wait until the last frame is drawn: read one pixel back (a finish() can return before a GPU process - or
  // software GL in it - has drawn the frame; a read cannot).
  settle() {
    const gl = this.renderer.getContext();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
  }

  // The scene document's meshes, each part starting with the look it resolves to; framed on the stage's bounds.
  build(doc) {
    if (doc.up === 'Z') this.root.rotation.x = -Math.PI / 2;
    for (const m of doc.meshes) {
      const geo = new THREE.BufferGeometry();
      geo.setAttribute('position', new THREE.BufferAttribute(floats(m.positions), 3));
      geo.setIndex(new THREE.BufferAttribute(new Uint32Array(bytes(m.indices)), 1));
      if (m.normals) geo.setAttribute('normal', new THREE.BufferAttribute(floats(m.normals), 3));
      else { geo.copy(geo.toNonIndexed()); geo.computeVertexNormals(); } // faceted: a normal per face
      // a merged mesh's parts share the first part's material until one is reached (materialsUnder)
      const looks = m.merged ? m.parts.slice(0, 1) : m.parts;
      const mats = looks.map((p) => {
        const mat = new THREE.MeshPhysicalMaterial({ roughness: p.roughness, metalness: p.metallic,
          transparent: p.opacity < 1, opacity: p.opacity, side: THREE.DoubleSide });
        mat.color.setRGB(p.color[0], p.color[1], p.color[2], THREE.LinearSRGBColorSpace);
        return mat;
      });
      const parts = m.parts.map((p, i) => ({ ...p, mat: m.merged ? 0 : i }));
      const n = m.instances.length;
      const obj = n > 1 ? new THREE.InstancedMesh(geo, mats, n) : new THREE.Mesh(geo, mats);
      obj.userData = { parts, instances: m.instances, merged: !!m.merged };
      regroup(obj);
      m.instances.forEach((inst, k) => {
        const mtx = new THREE.Matrix4().fromArray(inst.matrix); // USD's row-vector matrix, read column-major
        if (n > 1) obj.setMatrixAt(k, mtx);
        else { obj.matrixAutoUpdate = false; obj.matrix.copy(mtx); }
        for (const part of parts) this.parts.set(partPath(inst, part), { obj, part });
      });
      if (n > 1) { obj.instanceMatrix.needsUpdate = true; obj.computeBoundingSphere(); }
      this.root.add(obj);
      this.meshes.push(obj);
    }
    this.root.updateMatrixWorld(true);
    const box = new THREE.Box3().setFromObject(this.root);
    const size = box.getSize(new THREE.Vector3()).length() || 1;
    const centre = box.getCenter(new THREE.Vector3());
    this.camera.position.copy(centre).add(new THREE.Vector3(0.6, 0.45, 0.8).multiplyScalar(size));
    this.camera.near = size / 1000; this.camera.far = size * 100; this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.quietly();
  }

  // Run `move` (which moves the camera through the orbit controls) without a frame of its own: the caller draws.
  quietly(move = () => this.controls.update()) {
    this.quiet = true;
    try { move(); } finally { this.quiet = false; }
  }

  // The material a part is drawn with now.
  materialOf(where) {
    return where.obj.material[where.part.mat];
  }

  // The materials of these parts (`where`s of this.parts), one each, such that changing them changes these parts
  // only: parts that share a material with parts outside the selection (a merged mesh's parts share one until a
  // look is tried on some of them) are given one copy of it between them first.
  ownMaterials(wheres) {
    const split = new Set();
    const groups = new Map(); // obj -> material index -> the selected parts drawn with it
    for (const w of wheres) {
      if (!groups.has(w.obj)) groups.set(w.obj, new Map());
      const byMat = groups.get(w.obj);
      if (!byMat.has(w.part.mat)) byMat.set(w.part.mat, new Set());
      byMat.get(w.part.mat).add(w.part);
    }
    for (const [obj, byMat] of groups) {
      for (const [mat, chosen] of byMat) {
        const users = obj.userData.parts.filter((p) => p.mat === mat).length;
        if (users === chosen.size) continue; // the material is these parts' alone
        obj.material.push(obj.material[mat].clone());
        for (const part of chosen) part.mat = obj.material.length - 1;
        split.add(obj);
      }
    }
    for (const obj of split) regroup(obj);
    return wheres.map((w) => this.materialOf(w));
  }

  // The materials a path reaches: every part at or below it (a whole object, or one part), each its own.
  // Compile, in the background, the programs the looks of a prompt may need on the parts under `path`: a
  // transmission, a coat, a sheen or an anisotropy each make another program, which a software GL takes ~50 ms
  // to compile when a look first needs it (the combinations are those predictions have: see LOOK_FEATURES).
  warmPrograms(path) {
    const where = [...this.parts].find(([p]) => atOrBelow(p, path));
    const mats = this.materialsUnder(path);
    if (!where || !mats.length) return Promise.resolve();
    const { obj } = where[1];
    const probe = new THREE.Scene();
    for (const features of LOOK_FEATURES) {
      const m = mats[0].clone();
      Object.assign(m, NO_FEATURES, features);
      probe.add(obj.isInstancedMesh ? new THREE.InstancedMesh(obj.geometry, m, 1) : new THREE.Mesh(obj.geometry, m));
    }
    this.warmed = probe; // kept: a program lives while a material using it does
    return this.renderer.compileAsync(probe, this.camera, this.scene);
  }

  materialsUnder(path) {
    const wheres = [...this.parts].filter(([p]) => atOrBelow(p, path)).map(([, where]) => where);
    return [...new Set(this.ownMaterials(wheres))];
  }

  // What is under a point of the canvas (CSS pixels from its top left): {path, obj, instanceId}, or null.
  hitAt(x, y) {
    const ndc = new THREE.Vector2((x / this.canvas.clientWidth) * 2 - 1, -(y / this.canvas.clientHeight) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const hit = ray.intersectObjects(this.meshes, false)[0];
    if (!hit) return null;
    const { parts, instances } = hit.object.userData;
    const instanceId = hit.instanceId ?? 0;
    const part = parts.find((p) => hit.faceIndex >= p.start && hit.faceIndex < p.start + p.count);
    return { path: partPath(instances[instanceId], part), obj: hit.object, instanceId };
  }

  // The prim path under a point of the canvas, or null.
  pathAt(x, y) {
    const hit = this.hitAt(x, y);
    return hit ? hit.path : null;
  }

  // Pick what is under a point: its path, and the place clicked - a PointInstancer's points share their
  // prototype gprim's path, so framing and locating the pick use the point that was clicked.
  pick(x, y) {
    this.picked = this.hitAt(x, y);
    return this.picked ? this.picked.path : null;
  }

  // Call `handler(path)` with the pick (pick()) of every click on the canvas - a press and release within 4 px,
  // so that a drag turns the view instead.
  onClick(handler) {
    let down = null;
    this.canvas.addEventListener('pointerdown', (e) => { down = [e.offsetX, e.offsetY]; });
    this.canvas.addEventListener('pointerup', (e) => {
      if (down && Math.hypot(e.offsetX - down[0], e.offsetY - down[1]) < 4) handler(this.pick(e.offsetX, e.offsetY));
      down = null;
    });
  }

  // The world matrix of the place a part path is drawn at (the picked place where the pick is in that mesh).
  placeMatrix(path, where) {
    const { obj } = where;
    const same = (i) => atOrBelow(path, i.path);
    const picked = this.picked && this.picked.obj === obj && same(obj.userData.instances[this.picked.instanceId]);
    const k = picked ? this.picked.instanceId : obj.userData.instances.findIndex(same);
    const m = new THREE.Matrix4();
    if (obj.isInstancedMesh) obj.getMatrixAt(k, m); else m.copy(obj.matrix);
    return m.premultiply(this.root.matrixWorld);
  }

  // Where a prim is drawn on the canvas (CSS pixels): the middle of its middle triangle.
  screenOf(path) {
    const where = this.parts.get(path);
    if (!where) return null;
    const { part } = where;
    const m = this.placeMatrix(path, where);
    const tri = part.start + Math.floor(part.count / 2);
    const v = new THREE.Vector3();
    for (let k = 0; k < 3; k++) v.add(corner(where.obj.geometry, tri * 3 + k));
    v.divideScalar(3).applyMatrix4(m).project(this.camera);
    return { x: (v.x + 1) / 2 * this.canvas.clientWidth, y: (1 - v.y) / 2 * this.canvas.clientHeight };
  }

  // The world-space box of a prim's drawn triangles (every part at or below the path).
  boxOf(path) {
    const box = new THREE.Box3();
    const v = new THREE.Vector3();
    for (const [p, where] of this.parts) {
      if (!atOrBelow(p, path)) continue;
      const { part } = where;
      const m = this.placeMatrix(p, where);
      for (let t = part.start * 3; t < (part.start + part.count) * 3; t++) box.expandByPoint(corner(where.obj.geometry, t, v).applyMatrix4(m));
    }
    return box;
  }

  // Frame a prim: the camera looks at it from where it looks now, close enough that it fills the view.
  frame(path) {
    const box = this.boxOf(path);
    if (box.isEmpty()) return false;
    const sphere = box.getBoundingSphere(new THREE.Sphere());
    const radius = Math.max(sphere.radius, 1e-6);
    const half = THREE.MathUtils.degToRad(this.camera.fov / 2) * Math.min(this.camera.aspect, 1);
    const dir = this.camera.position.clone().sub(this.controls.target).normalize();
    this.controls.target.copy(sphere.center);
    this.camera.position.copy(sphere.center).add(dir.multiplyScalar((1.2 * radius) / Math.sin(half)));
    this.camera.near = radius / 100; this.camera.updateProjectionMatrix();
    this.quietly();
    this.draw();
    return true;
  }
}
