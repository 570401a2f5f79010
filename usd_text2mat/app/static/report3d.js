// The HTML report's 3D view: the stage with this run's new looks, drawn as the lookdev page draws it (scene.js,
// looks.js); click a prim to see its binding and why. Everything it reads is inside the report file: the scene
// and report data islands, and these modules inlined as data: URLs - it makes no request.
import { applyParams } from './looks.js';
import { StageView, atOrBelow as under } from './scene.js';

const $ = (id) => document.getElementById(id);
const state = { ready: false, error: null, picked: null, info: null };
window.report3d = state;

try {
  const doc = JSON.parse($('scene-data').textContent);
  const report = JSON.parse($('report-data').textContent);
  const canvas = $('view3d');
  const view = new StageView(canvas);
  state.parts = view.parts;
  state.screenOf = (path) => view.screenOf(path);
  state.pathAt = (x, y) => view.pathAt(x, y);
  view.resize();
  view.build(doc);
  const looks = new Map((report.materials || []).map((m) => [m.path, m]));
  // parts of a restyled object that kept their own look (override main): the object's new look is not theirs
  const kept = report.kept_parts || [];
  const keptAt = (path) => kept.find((k) => under(path, k.part));
  // shallower bindings first, so that a part's own binding is the look it shows
  const rows = (report.bindings || []).filter((b) => b.material && looks.has(b.material));
  rows.sort((a, b) => a.prim.length - b.prim.length);
  // a binding at or above the restyled object does not reach its kept parts; one on the part itself does
  const keeps = (path, b) => { const k = keptAt(path); return k && under(k.object, b.prim) && !under(b.prim, k.part); };
  for (const b of rows) {
    const wheres = [...view.parts].filter(([path]) => under(path, b.prim) && !keeps(path, b)).map(([, w]) => w);
    for (const mat of view.ownMaterials(wheres)) applyParams(mat, looks.get(b.material).params);
  }
  view.draw();
  const bindingOf = (path) => [...rows].reverse().find((b) => under(path, b.prim));
  const show = (path) => {
    const b = path ? bindingOf(path) : undefined;
    const k = path ? keptAt(path) : undefined;
    state.picked = path;
    if (k && (!b || keeps(path, b))) {
      state.info = { prim: k.part, material: k.material, prompt: null, why: `kept its own look (${k.object} restyled)` };
      $('picked3d').textContent = `${path}: kept its own look ${k.material} while ${k.object} was restyled`;
      return;
    }
    state.info = b ? { prim: b.prim, material: b.material, prompt: b.prompt, why: b.why } : null;
    $('picked3d').textContent = !path ? 'nothing there'
      : b ? `${path}: ${b.material} ("${b.prompt}", bound on ${b.prim}) - ${b.why}` : `${path}: no new look`;
  };
  state.colorOf = (path) => {
    const where = view.parts.get(path);
    return where ? view.materialOf(where).color.toArray() : null;
  };
  view.onClick(show);
  state.ready = true;
} catch (err) {
  state.error = String(err);
  $('picked3d').textContent = `the 3D view could not be drawn here: ${err}`;
}
