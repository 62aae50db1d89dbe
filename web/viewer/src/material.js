// The relighting material: evaluates the relightable texture per fragment
// under the texture-space light normalize(M·L), with M from per-triangle
// or per-vertex frames (vertex attributes computed by texspace's wasm), or
// per pixel from screen-space derivatives (texspace/shaders/texspace.glsl).

import * as THREE from 'three';
import texspaceGlsl from 'texspace/shaders/texspace.glsl?raw';

const vertexShader = /* glsl */ `
in vec3 frame0;
in vec3 frame1;
in vec3 frame2;
out vec3 vPos;
out vec2 vUv;
out vec3 vF0;
out vec3 vF1;
out vec3 vF2;
void main() {
  vPos = position;
  vUv = uv;
  vF0 = frame0;
  vF1 = frame1;
  vF2 = frame2;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}
`;

const fragmentShader = /* glsl */ `
precision highp float;
precision highp int;
${texspaceGlsl}

in vec3 vPos;
in vec2 vUv;
in vec3 vF0;
in vec3 vF1;
in vec3 vF2;
layout(location = 0) out highp vec4 fragColor;

uniform vec3 uLight;      // unit direction towards the light, object space
uniform int uFrameMode;   // 0: attribute frames (flat or smooth), 1: per pixel
uniform bool uShaderRule; // flat frames: b/a (rule, depth) from rows 0 and 1 here
uniform int uRule;
uniform float uFixed;
uniform float uDepth;
uniform bool uOverlay;
uniform int uBasis;       // 0 ptm, 1 hsh
uniform int uColor;       // 0 rgb, 1 lrgb
uniform float uExposure;
uniform float uAmbient;  // fill light, a fraction of the texture lit from +u
uniform sampler2D uP0;
uniform sampler2D uP1;
uniform sampler2D uP2;
uniform sampler2D uP3;
uniform sampler2D uP4;
uniform sampler2D uP5;
uniform sampler2D uP6;
uniform sampler2D uP7;
uniform sampler2D uP8;
uniform sampler2D uP9;
uniform sampler2D uP10;
uniform sampler2D uP11;
uniform sampler2D uP12;
uniform sampler2D uP13;
uniform sampler2D uP14;
uniform sampler2D uP15;
uniform int uTerms;       // basis terms: PTM 6; HSH 4, 9, 16
uniform vec3 uMul[16];    // per image: value = byte/255 · mul + add
uniform vec3 uAdd[16];

vec3 plane(sampler2D s, int j) {
  return texture(s, vUv).rgb * uMul[j] + uAdd[j];
}

// relight's basis orders: PTM 1, lu, lv, lu², lu·lv, lv²; HSH as texspace-rti's
// hsh_weights (Gautron et al. 2004, RTIViewer's term order; orders 2–4 use
// the first 4, 9, 16 terms).
void weights(vec3 L, out float w[16]) {
  for (int i = 0; i < 16; i++) w[i] = 0.0;
  if (uBasis == 0) {
    w[0] = 1.0; w[1] = L.x; w[2] = L.y; w[3] = L.x * L.x; w[4] = L.x * L.y; w[5] = L.y * L.y;
  } else {
    const float PI = 3.14159265358979;
    float phi = atan(L.y, L.x);
    float theta = min(acos(clamp(L.z, 0.0, 1.0)), PI / 2.0 - 0.01);
    float c = cos(theta);
    float c2 = c * c;
    float s = sqrt(max(c - c2, 0.0));
    float k6 = sqrt(6.0 / PI);
    float k30 = sqrt(30.0 / PI);
    float k35 = 2.0 * sqrt(35.0 / PI);
    float k210 = sqrt(210.0 / PI);
    float k21 = 2.0 * sqrt(21.0 / PI);
    float p31 = s * (5.0 * c2 - 5.0 * c + 1.0);
    w[0] = 1.0 / sqrt(2.0 * PI);
    w[1] = k6 * cos(phi) * s;
    w[2] = sqrt(3.0 / (2.0 * PI)) * (2.0 * c - 1.0);
    w[3] = k6 * sin(phi) * s;
    if (uTerms > 4) {
      w[4] = k30 * cos(2.0 * phi) * (c2 - c);
      w[5] = k30 * cos(phi) * (2.0 * c - 1.0) * s;
      w[6] = sqrt(5.0 / (2.0 * PI)) * (6.0 * c2 - 6.0 * c + 1.0);
      w[7] = k30 * sin(phi) * (2.0 * c - 1.0) * s;
      w[8] = k30 * sin(2.0 * phi) * (c2 - c);
    }
    if (uTerms > 9) {
      w[9] = k35 * cos(3.0 * phi) * s * s * s;
      w[10] = k210 * cos(2.0 * phi) * (2.0 * c - 1.0) * s * s;
      w[11] = k21 * cos(phi) * p31;
      w[12] = sqrt(7.0 / (2.0 * PI)) * (20.0 * c2 * c - 30.0 * c2 + 12.0 * c - 1.0);
      w[13] = k21 * sin(phi) * p31;
      w[14] = k210 * sin(2.0 * phi) * (2.0 * c - 1.0) * s * s;
      w[15] = k35 * sin(3.0 * phi) * s * s * s;
    }
  }
}

vec3 relight(vec3 L) {
  float w[16];
  weights(L, w);
  if (uColor == 1) {
    // LRGB: image 0 base colour, images 1–2 the six luminance coefficients.
    vec3 base = texture(uP0, vUv).rgb;
    vec3 a = plane(uP1, 1);
    vec3 b = plane(uP2, 2);
    float lum = w[0] * a.r + w[1] * a.g + w[2] * a.b + w[3] * b.r + w[4] * b.g + w[5] * b.b;
    return base * lum;
  }
  // Sampler arrays take only constant indices in GLSL ES 3.00: unrolled.
  vec3 c = w[0] * plane(uP0, 0) + w[1] * plane(uP1, 1) + w[2] * plane(uP2, 2) + w[3] * plane(uP3, 3);
  if (uTerms > 4) {
    c += w[4] * plane(uP4, 4) + w[5] * plane(uP5, 5);
  }
  if (uTerms > 6) {
    c += w[6] * plane(uP6, 6) + w[7] * plane(uP7, 7) + w[8] * plane(uP8, 8);
  }
  if (uTerms > 9) {
    c += w[9] * plane(uP9, 9) + w[10] * plane(uP10, 10) + w[11] * plane(uP11, 11) + w[12] * plane(uP12, 12)
       + w[13] * plane(uP13, 13) + w[14] * plane(uP14, 14) + w[15] * plane(uP15, 15);
  }
  return c;
}

vec3 heat(float x) {
  // 0 → blue (isotropic), 1 → red (anisotropy 4 and more)
  x = clamp(x, 0.0, 1.0);
  return clamp(vec3(1.5 * x - 0.2, 1.0 - 2.0 * abs(x - 0.5), 1.2 - 1.6 * x), 0.0, 1.0);
}

void main() {
  // Always computed (derivatives need uniform control flow), used in mode 1.
  TexspaceFrame f = texspaceFrame(vPos, vUv, gl_FrontFacing, uRule, uFixed, uDepth, TEXSPACE_MODE_DIRECTION);
  if (uFrameMode == 0) {
    f.row0 = vF0;
    f.row1 = vF1;
    f.row2 = vF2;
    // Per-triangle rows are constant over the triangle: the rule's b/a from
    // the plane metric of rows 0 and 1 (h, x, r, |row0 × row1|, SPEC §4),
    // times the depth, on the unit normal of row 2. A rule or depth change
    // is then a uniform change (the wasm frames were built with another).
    if (uShaderRule) {
      float nl = length(vF2);
      float h = dot(vF0, vF0);
      float x = dot(vF1, vF1);
      float r = dot(vF0, vF1);
      float area = length(cross(vF0, vF1));
      if (nl > 0.0) f.row2 = (vF2 / nl) * texspaceNormalScale(h, x, r, area, uRule, uFixed) * uDepth;
    } else {
      // The attributes hold row 2 at depth 1: a depth change is this uniform.
      f.row2 = vF2 * uDepth;
    }
  }
  vec3 L = texspaceLight(f, uLight);
  // The texture under the light (black when it is below the surface), plus
  // a dim fill: the texture lit from straight above (+u), times uAmbient.
  vec3 col = L.z > 0.0 ? relight(L) : vec3(0.0);
  col = clamp(uExposure * (col + uAmbient * relight(vec3(0.0, 0.0, 1.0))), 0.0, 1.0);
  if (uOverlay) {
    float a = texspaceAnisotropy(f);
    col = mix(col, heat(log2(a) / 2.0), 0.55);
  }
  fragColor = vec4(col, 1.0);
}
`;

export function relightMaterial() {
  const planes = {};
  for (let j = 0; j < 16; j++) planes[`uP${j}`] = { value: null };
  return new THREE.ShaderMaterial({
    glslVersion: THREE.GLSL3,
    vertexShader,
    fragmentShader,
    side: THREE.FrontSide,
    uniforms: {
      uLight: { value: new THREE.Vector3(0, 0, 1) },
      uFrameMode: { value: 0 },
      uShaderRule: { value: false },
      uRule: { value: 6 },
      uFixed: { value: 1 },
      uDepth: { value: 1 },
      uOverlay: { value: false },
      uBasis: { value: 0 },
      uColor: { value: 0 },
      uExposure: { value: 1 },
      uAmbient: { value: 0.06 },
      uTerms: { value: 6 },
      uMul: { value: Array.from({ length: 16 }, () => new THREE.Vector3(1, 1, 1)) },
      uAdd: { value: Array.from({ length: 16 }, () => new THREE.Vector3()) },
      ...planes,
    },
  });
}

/** Bind a texture from ptm.js to the material. */
export function setTexture(material, tex) {
  const u = material.uniforms;
  // Unused samplers still need a texture bound: repeat the first plane.
  for (let j = 0; j < 16; j++) u[`uP${j}`].value = tex.textures[Math.min(j, tex.nimg - 1)];
  u.uMul.value = tex.mul;
  u.uAdd.value = tex.add;
  u.uTerms.value = tex.terms;
  u.uBasis.value = tex.basis;
  u.uColor.value = tex.color;
}
