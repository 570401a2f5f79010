// A stage's scene (GET /v1/scene's format, docs/lookdev.md) drawn with three.js, for the lookdev page and the
// HTML report's 3D view: one mesh per distinct gprim, instanced where it stands many times, each part's material
// found by its prim path, picking by ray, and where a prim is drawn on the canvas.
import * as THREE from './three/three.module.js';
import { OrbitControls } from './three/addons/OrbitControls.js';
import { RoomEnvironment } from './three/addons/RoomEnvironment.js';

// Whether prim path `path` is `prim` or below it.
export function atOrBelow(path, prim) {
  return path === prim || path.startsWith(prim + '/');
}

function floats(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}

export class StageView {
  // A renderer on `canvas` under a studio environment prefiltered by PMREM, ACES tone-mapped, orbit controls.
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.toneMapping = THREE.ACESFilmicToneMapping;
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x3a3b3f);
    const pmrem = new THREE.PMREMGenerator(this.renderer);
    const envStart = performance.now();
    this.scene.environment = pmrem.fromScene(new RoomEnvironment(), 0.04).texture;
    this.renderer.getContext().finish();
    this.envMs = performance.now() - envStart; // the environment prefiltered (software GL: mostly shader compiles)
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1e6);
    this.controls = new OrbitControls(this.camera, canvas);
    this.root = new THREE.Group();
    this.scene.add(this.root);
    this.parts = new Map(); // prim path -> {obj, index}: where each part of each placed gprim is drawn
    this.meshes = [];
    this.controls.addEventListener('change', () => this.draw());
  }

  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(h, 1);
    this.camera.updateProjectionMatrix();
  }

  draw() {
    this.renderer.render(this.scene, this.camera);
  }

  // The scene document's meshes, each part starting with the look it resolves to; framed on the stage's bounds.
  build(doc) {
    if (doc.up === 'Z') this.root.rotation.x = -Math.PI / 2;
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
        m.parts.forEach((p, i) => this.parts.set(p.name ? `${inst.path}/${p.name}` : inst.path, { obj, index: i }));
      });
      if (n > 1) { obj.instanceMatrix.needsUpdate = true; obj.computeBoundingSphere(); }
      obj.userData = { parts: m.parts, instances: m.instances };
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
    this.controls.update();
  }

  // The materials a path reaches: every part at or below it (a whole object, or one part).
  materialsUnder(path) {
    const out = new Set();
    for (const [p, where] of this.parts) {
      if (atOrBelow(p, path)) out.add(where.obj.material[where.index]);
    }
    return [...out];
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
    const inst = instances[instanceId];
    const part = parts.find((p) => hit.faceIndex >= p.start && hit.faceIndex < p.start + p.count);
    return { path: part && part.name ? `${inst.path}/${part.name}` : inst.path, obj: hit.object, instanceId };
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
    const pos = where.obj.geometry.attributes.position;
    const part = where.obj.userData.parts[where.index];
    const m = this.placeMatrix(path, where);
    const tri = part.start + Math.floor(part.count / 2);
    const v = new THREE.Vector3();
    for (let k = 0; k < 3; k++) v.add(new THREE.Vector3().fromBufferAttribute(pos, tri * 3 + k));
    v.divideScalar(3).applyMatrix4(m).project(this.camera);
    return { x: (v.x + 1) / 2 * this.canvas.clientWidth, y: (1 - v.y) / 2 * this.canvas.clientHeight };
  }

  // The world-space box of a prim's drawn triangles (every part at or below the path).
  boxOf(path) {
    const box = new THREE.Box3();
    const v = new THREE.Vector3();
    for (const [p, where] of this.parts) {
      if (!atOrBelow(p, path)) continue;
      const part = where.obj.userData.parts[where.index];
      const m = this.placeMatrix(p, where);
      const pos = where.obj.geometry.attributes.position;
      for (let t = part.start * 3; t < (part.start + part.count) * 3; t++) box.expandByPoint(v.fromBufferAttribute(pos, t).applyMatrix4(m));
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
    this.controls.update();
    this.draw();
    return true;
  }
}
