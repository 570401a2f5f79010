// The studio environment the lookdev page and the report's 3D view light with: a grey room lit by a few soft
// panels, prefiltered for roughness in closed form on the CPU, so that no shader is compiled and no pass is
// drawn for it (three's PMREMGenerator does the same job on the GPU: with software GL its shader compiles and
// blur passes took 3-6 s of every first frame).
//
// Each panel is a spherical Gaussian (SG) - radiance amp * exp(sharpness * (dot(dir, axis) - 1)) - over a
// vertical gradient from floor to ceiling. Mip level L of the cube is the environment seen through a GGX lobe of
// the roughness three reads at that level (roughness r at mip MAX_LOD * r * (2 - r), three's roughnessToMip):
// the GGX lobe as an SG of sharpness 1 / (2 alpha^2) about the reflection (alpha = r^2), and an SG blurred by an SG keeps its power
// (amp / sharpness) with sharpness s * g / (s + g). The cube is a three.js PMREM texture (isPMREMTexture): six
// faces with every level given, half floats, linear.
import * as THREE from './three/three.module.js';

//: Cube face size at level 0 and the number of levels (256 down to 8, as three's PMREMGenerator makes them).
const SIZE = 256;
const LEVELS = 6;
const MAX_LOD = LEVELS - 1;

//: Linear radiance of the room's floor (looking down) and ceiling (looking up): darker than the panels by far,
//: so that a metal shows the room's contrast (a uniform grey room makes every metal a pale tint).
const FLOOR = [0.05, 0.05, 0.055];
const CEILING = [0.2, 0.2, 0.21];
//: The panels: axis (towards the panel, +y up, +z towards the default camera), sharpness, radiance.
const PANELS = [
  { axis: [-0.45, 0.75, 0.48], sharpness: 40, amp: [6.0, 5.85, 5.6] }, // key: above, left, in front
  { axis: [0.85, 0.3, 0.25], sharpness: 18, amp: [2.0, 2.1, 2.2] }, // fill: right
  { axis: [0.1, 0.45, -0.9], sharpness: 30, amp: [3.0, 3.0, 3.0] }, // rim: behind
  { axis: [0.0, 1.0, 0.0], sharpness: 6, amp: [0.8, 0.8, 0.8] }, // the ceiling's glow
];

// The world direction through texel (s, t) in [-1, 1] of cube face `face`: OpenGL's cube map convention, with x
// negated because three.js mirrors x when it samples a cube texture that is not a render target.
function direction(face, s, t) {
  const d = [[1, -t, -s], [-1, -t, s], [s, 1, t], [s, -1, -t], [s, -t, 1], [-s, -t, -1]][face];
  return [-d[0], d[1], d[2]];
}

// The panels blurred by the GGX lobe of `roughness`: each SG's sharpness and radiance at that level. The lobe's
// SG has sharpness 2 / alpha^2 about the half vector, a quarter of that about the reflected direction (Wang et
// al. 2009, the lobe warped to the reflection seen along the normal).
function blurred(roughness) {
  const alpha = Math.max(roughness * roughness, 1e-4);
  const g = 1 / (2 * alpha * alpha);
  return PANELS.map(({ axis, sharpness, amp }) => {
    const n = Math.hypot(...axis);
    const s = (sharpness * g) / (sharpness + g);
    return { axis: axis.map((a) => a / n), s, amp: amp.map((a) => (a * s) / sharpness) };
  });
}

// One face of one level: RGBA half floats.
function faceData(face, size, panels, smooth) {
  const out = new Uint16Array(size * size * 4);
  const toHalf = THREE.DataUtils.toHalfFloat;
  for (let j = 0; j < size; j++) {
    const t = ((j + 0.5) / size) * 2 - 1;
    for (let i = 0; i < size; i++) {
      const s = ((i + 0.5) / size) * 2 - 1;
      const d = direction(face, s, t);
      const n = Math.hypot(d[0], d[1], d[2]);
      const x = d[0] / n, y = d[1] / n, z = d[2] / n;
      // the room's gradient, softened at rough levels towards its mean (a blur of a linear ramp shrinks it)
      const up = 0.5 + 0.5 * y * (1 - 0.5 * smooth);
      const rgb = [0, 1, 2].map((c) => FLOOR[c] + (CEILING[c] - FLOOR[c]) * up);
      for (const p of panels) {
        const w = Math.exp(p.s * (x * p.axis[0] + y * p.axis[1] + z * p.axis[2] - 1));
        for (let c = 0; c < 3; c++) rgb[c] += p.amp[c] * w;
      }
      const k = (j * size + i) * 4;
      out[k] = toHalf(rgb[0]); out[k + 1] = toHalf(rgb[1]); out[k + 2] = toHalf(rgb[2]); out[k + 3] = toHalf(1);
    }
  }
  return out;
}

// The prefiltered studio environment, ready for scene.environment.
export function studioEnvironment() {
  const faces = [];
  for (let face = 0; face < 6; face++) {
    const mipmaps = [];
    for (let level = 0; level < LEVELS; level++) {
      const size = SIZE >> level;
      const roughness = 1 - Math.sqrt(1 - level / MAX_LOD); // inverts MAX_LOD * r * (2 - r)
      mipmaps.push({ data: faceData(face, size, blurred(roughness), level / MAX_LOD), width: size, height: size });
    }
    faces.push(new THREE.CompressedTexture(mipmaps, SIZE, SIZE, THREE.RGBAFormat, THREE.HalfFloatType));
  }
  const tex = new THREE.CompressedCubeTexture(faces, THREE.RGBAFormat, THREE.HalfFloatType);
  tex.isPMREMTexture = true;
  tex.colorSpace = THREE.LinearSRGBColorSpace;
  tex.minFilter = THREE.LinearMipmapNearestFilter;
  tex.magFilter = THREE.LinearFilter;
  tex.generateMipmaps = false;
  tex.needsUpdate = true;
  return tex;
}
