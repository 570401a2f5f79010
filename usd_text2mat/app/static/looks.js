// Our OpenPBR parameters on three.js's MeshPhysicalMaterial - one mapping for the lookdev page and the HTML
// report's 3D view (docs/lookdev.md has the table) - and a material's look saved and restored exactly.
import * as THREE from './three/three.module.js';

// Our OpenPBR parameters on three's MeshPhysicalMaterial (docs/lookdev.md has the table).
// The features that choose a material's program (three.js compiles one per combination): a change of values
// within one combination needs no new program, only new uniforms.
const features = (m) => [m.transmission, m.clearcoat, m.sheen, m.iridescence, m.anisotropy].map((v) => v > 0).join();

export function applyParams(mat, p) {
  const before = features(mat);
  const c = p.base_color;
  // a tinted coat (an anodised or oxide colour over a metal) tints what lies below it, as our renderer draws it;
  // three's clearcoat has no tint, so the tint goes into the base colour
  const t = p.coat_color || [1, 1, 1];
  const w = p.coat_weight;
  const tint = (k) => c[k] * (1 - w + w * t[k]);
  mat.color.setRGB(tint(0), tint(1), tint(2), THREE.LinearSRGBColorSpace);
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
  if (features(mat) !== before) mat.needsUpdate = true;
}

// Every property applyParams sets, so that Undo restores a look exactly.
const SCALARS = ['metalness', 'roughness', 'ior', 'specularIntensity', 'transmission', 'thickness', 'clearcoat',
  'clearcoatRoughness', 'sheen', 'sheenRoughness', 'iridescence', 'iridescenceIOR', 'anisotropy'];
const COLORS = ['color', 'attenuationColor', 'sheenColor', 'emissive'];

export function snapshot(mat) {
  const s = { iridescenceThicknessRange: [...mat.iridescenceThicknessRange] };
  for (const k of SCALARS) s[k] = mat[k];
  for (const k of COLORS) s[k] = mat[k].clone();
  return s;
}

export function restore(mat, s) {
  const before = features(mat);
  for (const k of SCALARS) mat[k] = s[k];
  for (const k of COLORS) mat[k].copy(s[k]);
  mat.iridescenceThicknessRange = [...s.iridescenceThicknessRange];
  if (features(mat) !== before) mat.needsUpdate = true;
}

