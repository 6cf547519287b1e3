// celviewer's look as a three.js scene (written by `celviewer export --to threejs`).
//
// loadCelScene(url) reads the JSON description beside this module and returns the scene, the
// camera celviewer drew with and the outline; draw(renderer) renders them. Each material is a
// ShaderMaterial that computes what celviewer's fill shader does (core/render/shaders:
// mesh.frag, lighting.glsl, look.glsl): every light's N.L (directional lights by their
// direction, positional ones by their position, nothing outside their radius), mapped by the
// ramp domain, combined by the brightest (or summed), looked up in the ramp's texels with
// nearest sampling at texel centres (index = min(floor(d * N), N - 1)), times the base colour,
// the mesh's colours or the texture, with the shade colour, highlight and rim bands.
// The outline is the article's: a quad along every edge between a front- and a back-facing
// triangle, `width` pixels outward (celviewer's outline_silhouette.geom), built on the CPU
// from the triangles' neighbours whenever the camera or the canvas changes.
//
// Colours are drawn as celviewer computes them, in the values its files hold: colour
// management is off, textures are read without decoding and the output is not encoded.
// A material with an MToon look is three-vrm's MToonMaterial instead (mtoonMaterial), which
// computes in linear light: its texture is decoded from sRGB and its output encoded to it.

import * as THREE from 'three';

export const FORMAT = 'celviewer-threejs';

const TYPES = { '<f4': Float32Array, '<u4': Uint32Array };

/** A typed array from the description's {dtype, shape, base64}. */
export function decodeArray(array) {
  const bytes = Uint8Array.from(atob(array.base64), (c) => c.charCodeAt(0));
  return new TYPES[array.dtype](bytes.buffer);
}

const VERTEX = /* glsl */ `
varying vec3 v_position;
varying vec3 v_normal;
varying vec2 v_uv;
#ifdef VERTEX_COLORS
attribute vec3 celColor;
varying vec3 v_color;
#endif
void main() {
  vec4 world = modelMatrix * vec4(position, 1.0);
  v_position = world.xyz;
  v_normal = mat3(modelMatrix) * normal;
  v_uv = uv;
#ifdef VERTEX_COLORS
  v_color = celColor;
#endif
  gl_Position = projectionMatrix * viewMatrix * world;
}
`;

const FRAGMENT = /* glsl */ `
uniform vec4 u_base_color;
uniform vec4 u_material_color;
uniform vec4 u_vertex_factor;
uniform vec4 u_uv_transform;
uniform sampler2D u_texture;
uniform sampler2D u_ramp;
uniform int u_ramp_size;
uniform float u_band_softness;
uniform vec4 u_eye;
uniform float u_alpha_cutoff;
#if DIRECTIONAL_LIGHTS > 0
uniform vec3 u_directional[DIRECTIONAL_LIGHTS];
uniform vec3 u_directional_color[DIRECTIONAL_LIGHTS];
#endif
#if POSITIONAL_LIGHTS > 0
uniform vec4 u_positional[POSITIONAL_LIGHTS];
uniform vec3 u_positional_color[POSITIONAL_LIGHTS];
#endif
#ifdef SHADE_COLOR
uniform vec4 u_shade_color;
uniform vec4 u_second_shade_color;
uniform float u_second_shade_position;
#endif
#ifdef HIGHLIGHT
uniform vec4 u_highlight_color;
uniform float u_highlight_size;
uniform float u_highlight_softness;
#endif
#ifdef RIM
uniform vec4 u_rim_color;
uniform float u_rim_width;
uniform float u_rim_softness;
uniform float u_rim_light_mix;
#endif
varying vec3 v_position;
varying vec3 v_normal;
varying vec2 v_uv;
#ifdef VERTEX_COLORS
varying vec3 v_color;
#endif

// celviewer.core.shading.ramp.ramp_index: i = min(floor(d * N), N - 1)
int ramp_index(float shade, int count) {
  return clamp(int(floor(clamp(shade, 0.0, 1.0) * float(count))), 0, count - 1);
}

vec3 ramp_texel(int index) {
  return texelFetch(u_ramp, ivec2(index, 0), 0).rgb;
}

vec3 ramp_tone(float shade) {
  vec3 tone = ramp_texel(ramp_index(shade, u_ramp_size));
  if (u_band_softness > 0.0) {
    float along = clamp(shade, 0.0, 1.0) * float(u_ramp_size);
    float blend_width = fwidth(along) * u_band_softness;
    float edge = floor(along + 0.5);
    if (edge >= 1.0 && edge <= float(u_ramp_size - 1)) {
      float t = smoothstep(-0.5, 0.5, (along - edge) / max(blend_width, 1e-6));
      tone = mix(ramp_texel(int(edge) - 1), ramp_texel(int(edge)), t);
    }
  }
  return tone;
}

float ramp_domain(float n_dot_l) {
#ifdef HALF_LAMBERT
  return clamp(n_dot_l * 0.5 + 0.5, 0.0, 1.0);
#else
  return max(n_dot_l, 0.0);
#endif
}

float combine(float total, float value) {
#ifdef COMBINE_SUM
  return total + value;
#else
  return max(total, value);
#endif
}

vec3 combine3(vec3 total, vec3 value) {
#ifdef COMBINE_SUM
  return total + value;
#else
  return max(total, value);
#endif
}

float band_from(float value, float edge, float softness) {
  if (softness > 0.0) {
    float width = max(fwidth(value) * softness, 1e-6);
    return smoothstep(edge - 0.5 * width, edge + 0.5 * width, value);
  }
  return value >= edge ? 1.0 : 0.0;
}

vec3 view_vector(vec3 position) {
  return u_eye.w > 0.5 ? normalize(u_eye.xyz - position) : u_eye.xyz;
}

#ifdef HIGHLIGHT
float highlight_band(vec3 to_light, float lit, vec3 normal, vec3 view) {
  if (lit <= 0.0) {
    return 0.0;
  }
  return band_from(dot(normal, normalize(to_light + view)), 1.0 - u_highlight_size,
                   u_highlight_softness);
}
#endif

void main() {
  vec2 uv = v_uv * u_uv_transform.xy + u_uv_transform.zw;
#ifdef VERTEX_COLORS
  vec3 albedo = v_color * u_vertex_factor.rgb;
#else
  vec3 albedo = u_base_color.rgb;
#endif
  float alpha = u_material_color.a;
#ifdef TEXTURED
  vec4 texel = texture2D(u_texture, uv);
  alpha *= texel.a;
#endif
#ifdef ALPHA_MASK
  if (alpha < u_alpha_cutoff) {
    discard;
  }
#endif
#ifdef LIT
  vec3 normal = normalize(gl_FrontFacing ? v_normal : -v_normal);
  vec3 position = v_position;
  vec3 view = view_vector(position);
  float shade = 0.0;
  vec3 rgb = vec3(0.0);
  float highlight = 0.0;
#if DIRECTIONAL_LIGHTS > 0
  for (int i = 0; i < DIRECTIONAL_LIGHTS; ++i) {
    float n_dot_l = dot(normal, u_directional[i]);
    float value = ramp_domain(n_dot_l);
    shade = combine(shade, value);
    rgb = combine3(rgb, value * u_directional_color[i]);
#ifdef HIGHLIGHT
    highlight = combine(highlight, highlight_band(u_directional[i], n_dot_l, normal, view));
#endif
  }
#endif
#if POSITIONAL_LIGHTS > 0
  for (int i = 0; i < POSITIONAL_LIGHTS; ++i) {
    vec3 offset = u_positional[i].xyz - position;
    float distance = length(offset);
    vec3 to_light = distance > 0.0 ? offset / distance : normal;
    float n_dot_l = distance > 0.0 ? dot(normal, to_light) : 1.0;
    if (distance <= u_positional[i].w) {  // the article's radius: nothing beyond it
      float value = ramp_domain(n_dot_l);
      shade = combine(shade, value);
      rgb = combine3(rgb, value * u_positional_color[i]);
#ifdef HIGHLIGHT
      highlight = combine(highlight, highlight_band(to_light, max(n_dot_l, 0.0), normal,
                                                    view));
#endif
    }
  }
#endif
  shade = clamp(shade, 0.0, 1.0);
  rgb = clamp(rgb, 0.0, 1.0);
#ifdef LIGHT_COLORS
  vec3 tone = vec3(ramp_tone(rgb.r).r, ramp_tone(rgb.g).g, ramp_tone(rgb.b).b);
  float reach = max(max(rgb.r, rgb.g), rgb.b);
#else
  vec3 tone = ramp_tone(shade);
  float reach = shade;
#endif
#ifdef TEXTURED
#ifdef VERTEX_COLORS
  albedo = texel.rgb * u_material_color.rgb * v_color;
#else
  albedo = texel.rgb * u_material_color.rgb;
#endif
#endif
  vec3 lit = albedo;
#ifdef SHADE_COLOR
  vec3 shade_colour = u_shade_color.rgb;
#ifdef SECOND_SHADE
  if (reach < u_second_shade_position) {
    shade_colour = u_second_shade_color.rgb;
  }
#endif
#ifdef SHADE_MULTIPLY
  shade_colour *= lit;
#endif
  albedo = mix(shade_colour, lit, tone);
#else
  albedo *= tone;
#endif
#ifdef HIGHLIGHT
  albedo = mix(albedo, u_highlight_color.rgb, clamp(highlight, 0.0, 1.0) * u_highlight_color.a);
#endif
#ifdef RIM
  float rim = 1.0 - band_from(dot(normal, view), u_rim_width, u_rim_softness);
  rim *= mix(1.0, reach > 0.0 ? 1.0 : 0.0, u_rim_light_mix);
  albedo = mix(albedo, u_rim_color.rgb, rim * u_rim_color.a);
#endif
#endif
  gl_FragColor = vec4(albedo, alpha);
}
`;

const WRAPS = {
  repeat: THREE.RepeatWrapping, mirror: THREE.MirroredRepeatWrapping,
  clamp: THREE.ClampToEdgeWrapping,
};

/** A material's sampler on ``texture``: its wrap per axis and, nearest, its filter. */
function applySampler(texture, sampler) {
  texture.wrapS = WRAPS[sampler.wrap[0]] ?? THREE.RepeatWrapping;
  texture.wrapT = WRAPS[sampler.wrap[1]] ?? THREE.RepeatWrapping;
  if (sampler.filter === 'nearest') {
    texture.magFilter = THREE.NearestFilter;
    texture.minFilter = THREE.NearestMipmapNearestFilter;
  }
}

function vec4(values) {
  const [x, y, z, w] = values;
  return new THREE.Vector4(x, y, z, w === undefined ? 1.0 : w);
}

/** The ramp's texels as an N x 1 float texture, sampled texel by texel (never filtered). */
export function rampTexture(texels) {
  const data = new Float32Array(texels.length * 4);
  texels.forEach((texel, k) => data.set([texel[0], texel[1], texel[2], 1.0], 4 * k));
  const texture = new THREE.DataTexture(data, texels.length, 1, THREE.RGBAFormat,
                                        THREE.FloatType);
  texture.magFilter = texture.minFilter = THREE.NearestFilter;
  texture.wrapS = texture.wrapT = THREE.ClampToEdgeWrapping;
  texture.colorSpace = THREE.NoColorSpace;
  texture.needsUpdate = true;
  return texture;
}

/** The eye as the fill shader takes it: its position, or toward an orthographic camera. */
function eyeUniform(camera) {
  const eye = new THREE.Vector3(...camera.eye);
  if (camera.projection === 'orthographic') {
    const toward = eye.sub(new THREE.Vector3(...camera.target)).normalize();
    return new THREE.Vector4(toward.x, toward.y, toward.z, 0.0);
  }
  return new THREE.Vector4(eye.x, eye.y, eye.z, 1.0);
}

/** One material's ShaderMaterial: celviewer's fill shader for its look. */
export function celMaterial(look, lights, camera, textures) {
  const directional = lights.filter((light) => light.kind === 'directional');
  const positional = lights.filter((light) => light.kind === 'point');
  const tinted = lights.some((light) => light.color.some((c) => c !== 1.0));
  const defines = {
    DIRECTIONAL_LIGHTS: directional.length, POSITIONAL_LIGHTS: positional.length,
  };
  const lit = look.mode !== 'flat';
  if (lit) defines.LIT = '';
  if (tinted) defines.LIGHT_COLORS = '';
  if (look.combine === 'sum') defines.COMBINE_SUM = '';
  if (look.rampDomain === 'half-lambert') defines.HALF_LAMBERT = '';
  if (look.vertexColors) defines.VERTEX_COLORS = '';
  if (look.alphaMode === 'MASK') defines.ALPHA_MASK = '';
  const texture = look.texture ? textures[look.texture] : null;
  if (texture && lit) defines.TEXTURED = '';
  if (look.shadeColor) {
    defines.SHADE_COLOR = '';
    if (look.shadeMultiply) defines.SHADE_MULTIPLY = '';
    if (look.secondShadeColor) defines.SECOND_SHADE = '';
  }
  if (look.highlight) defines.HIGHLIGHT = '';
  if (look.rim) defines.RIM = '';
  if (texture) {
    applySampler(texture, look.sampler);
    texture.needsUpdate = true;
  }
  const uniforms = {
    u_base_color: { value: vec4(look.baseColor) },
    u_material_color: { value: vec4(look.materialColor) },
    u_vertex_factor: { value: vec4(look.vertexFactor) },
    u_uv_transform: { value: vec4(look.uvTransform) },
    u_texture: { value: texture },
    u_ramp: { value: rampTexture(look.ramp) },
    u_ramp_size: { value: look.ramp.length },
    u_band_softness: { value: look.bandSoftness },
    u_eye: { value: eyeUniform(camera) },
    u_alpha_cutoff: { value: look.alphaCutoff },
    u_directional: { value: directional.map((l) => new THREE.Vector3(...l.direction)) },
    u_directional_color: { value: directional.map((l) => new THREE.Vector3(...l.color)) },
    u_positional: {
      value: positional.map((l) => new THREE.Vector4(...l.position, l.radius)),
    },
    u_positional_color: { value: positional.map((l) => new THREE.Vector3(...l.color)) },
    u_shade_color: { value: vec4(look.shadeColor || [0, 0, 0, 1]) },
    u_second_shade_color: { value: vec4(look.secondShadeColor || [0, 0, 0, 1]) },
    u_second_shade_position: { value: look.secondShadePosition },
  };
  if (look.highlight) {
    uniforms.u_highlight_color = { value: vec4(look.highlight.color) };
    uniforms.u_highlight_size = { value: look.highlight.size };
    uniforms.u_highlight_softness = { value: look.highlight.softness };
  }
  if (look.rim) {
    uniforms.u_rim_color = { value: vec4(look.rim.color) };
    uniforms.u_rim_width = { value: look.rim.width };
    uniforms.u_rim_softness = { value: look.rim.softness };
    uniforms.u_rim_light_mix = { value: look.rim.lightMix };
  }
  const material = new THREE.ShaderMaterial({
    name: look.name, vertexShader: VERTEX, fragmentShader: FRAGMENT, defines, uniforms,
    side: look.doubleSided ? THREE.DoubleSide : THREE.FrontSide,
    transparent: look.alphaMode === 'BLEND',
  });
  material.depthFunc = THREE.LessDepth;  // as celviewer's fill
  return material;
}

/** An MToon look's material: three-vrm's MToonMaterial given the VRMC_materials_mtoon-1.0
 * values celviewer's gltf export writes for the look (``look.mtoon``, colours in linear light),
 * its base colour texture decoded from sRGB, lit by ``mtoonLights``. */
export function mtoonMaterial(MToonMaterial, look, textures) {
  const m = look.mtoon;
  const colour = (values) => new THREE.Color(values[0], values[1], values[2]);
  const parameters = {
    color: colour(m.baseColorFactor), opacity: m.baseColorFactor[3],
    shadeColorFactor: colour(m.shadeColorFactor),
    shadingShiftFactor: m.shadingShiftFactor, shadingToonyFactor: m.shadingToonyFactor,
    parametricRimColorFactor: colour(m.parametricRimColorFactor),
    rimLightingMixFactor: m.rimLightingMixFactor,
    matcapFactor: colour(m.matcapFactor),
    emissive: colour(m.emissiveFactor || [0, 0, 0]),
    side: look.doubleSided ? THREE.DoubleSide : THREE.FrontSide,
    transparent: look.alphaMode === 'BLEND',
  };
  if (m.parametricRimFresnelPowerFactor !== undefined) {
    parameters.parametricRimFresnelPowerFactor = m.parametricRimFresnelPowerFactor;
    parameters.parametricRimLiftFactor = m.parametricRimLiftFactor;
  }
  if (look.alphaMode === 'MASK') parameters.alphaTest = look.alphaCutoff;
  const source = look.texture ? textures[look.texture] : null;
  if (source && look.mode === 'textured') {
    const texture = source.clone();  // the same image, decoded as MToon's colour texture is
    texture.colorSpace = THREE.SRGBColorSpace;
    applySampler(texture, look.sampler);
    const [sx, sy, ox, oy] = look.uvTransform;
    texture.repeat.set(sx, sy);
    texture.offset.set(ox, oy);
    texture.needsUpdate = true;
    parameters.map = texture;
    if (m.shadeTexture) parameters.shadeMultiplyTexture = texture;
  }
  if (m.shadeMap && textures[m.shadeMap]) {  // the file's shade multiply texture
    const shade = textures[m.shadeMap].clone();
    shade.colorSpace = THREE.SRGBColorSpace;
    shade.wrapS = parameters.map ? parameters.map.wrapS : THREE.RepeatWrapping;
    shade.wrapT = parameters.map ? parameters.map.wrapT : THREE.RepeatWrapping;
    shade.repeat.set(look.uvTransform[0], look.uvTransform[1]);
    shade.offset.set(look.uvTransform[2], look.uvTransform[3]);
    shade.needsUpdate = true;
    parameters.shadeMultiplyTexture = shade;
  }
  const material = new MToonMaterial(parameters);
  material.name = look.name;
  material.depthFunc = THREE.LessDepth;  // as celviewer's fill
  if (m.outlineWidthMode && m.outlineWidthMode !== 'none') {
    // MToon's outline, as three-vrm's loader makes it: a clone drawn as the outline
    material.outlineWidthMode = m.outlineWidthMode;
    material.outlineWidthFactor = m.outlineWidthFactor;
    material.outlineColorFactor = colour(m.outlineColorFactor);
    material.outlineLightingMixFactor = m.outlineLightingMixFactor;
    const outline = material.clone();
    outline.isOutline = true;
    outline.side = THREE.BackSide;
    outline.name = `${look.name} (outline)`;
    material.userData.outline = outline;
  }
  return material;
}

/** celviewer's lights as three.js lights for MToon materials: a light of intensity 1 lights
 * a surface with its full colour (three.js's Lambert divides by pi); a positional light ends
 * at its radius (three.js fades it toward that distance, not at it). */
export function mtoonLights(lights) {
  return lights.map((light) => {
    const colour = new THREE.Color(...light.color);
    if (light.kind === 'point') {
      const point = new THREE.PointLight(colour, Math.PI, light.radius, 0);
      point.position.set(...light.position);
      return point;
    }
    const sun = new THREE.DirectionalLight(colour, Math.PI);
    sun.position.set(...light.direction);  // toward the light, from its target at the origin
    return sun;
  });
}

/** The article's outline: celviewer's silhouette geometry shader, on the CPU. */
export class SilhouetteOutline {
  constructor(positions, adjacency, runs) {
    this.positions = positions;
    this.adjacency = adjacency;
    this.runs = runs;  // [{firstFace, faceCount, color, width, openEdges, depthBias}]
    this.group = new THREE.Group();
    this.group.renderOrder = 1;
    this.meshes = runs.map((run) => {
      const material = new THREE.ShaderMaterial({
        vertexShader: 'void main() { gl_Position = vec4(position, 1.0); }',
        fragmentShader: 'uniform vec4 u_color; void main() { gl_FragColor = u_color; }',
        uniforms: { u_color: { value: vec4(run.color) } },
        side: THREE.DoubleSide, depthFunc: THREE.LessDepth,
        transparent: run.color[3] < 1.0,
      });
      const mesh = new THREE.Mesh(new THREE.BufferGeometry(), material);
      mesh.frustumCulled = false;
      mesh.renderOrder = 1;
      this.group.add(mesh);
      return mesh;
    });
  }

  /** Rebuild the quads for ``camera`` drawn into a canvas of ``width`` x ``height``. */
  update(camera, width, height) {
    camera.updateMatrixWorld();
    const clip = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix,
                                                     camera.matrixWorldInverse).elements;
    const p = this.positions;
    const count = p.length / 3;
    const clipped = new Float64Array(count * 4);
    for (let v = 0; v < count; ++v) {
      const x = p[3 * v], y = p[3 * v + 1], z = p[3 * v + 2];
      for (let r = 0; r < 4; ++r) {
        clipped[4 * v + r] = clip[r] * x + clip[4 + r] * y + clip[8 + r] * z + clip[12 + r];
      }
    }
    const screen = (v) => [(clipped[4 * v] / clipped[4 * v + 3] * 0.5 + 0.5) * width,
                           (clipped[4 * v + 1] / clipped[4 * v + 3] * 0.5 + 0.5) * height];
    const area = (a, b, c) => (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    const same = (u, v) => u === v || [0, 1, 2, 3].every(
      (r) => clipped[4 * u + r] === clipped[4 * v + r]);
    this.runs.forEach((run, k) => {
      const out = [];
      const w = run.width;
      const emit = (a, b, inside) => {
        const sa = screen(a), sb = screen(b), si = screen(inside);
        let ax = sb[0] - sa[0], ay = sb[1] - sa[1];
        const length = Math.hypot(ax, ay);
        if (length < 1e-6) return;
        ax /= length; ay /= length;
        let ox = -ay, oy = ax;
        if (ox * (si[0] - sa[0]) + oy * (si[1] - sa[1]) > 0.0) { ox = -ox; oy = -oy; }
        const za = clipped[4 * a + 2] / clipped[4 * a + 3] - run.depthBias;
        const zb = clipped[4 * b + 2] / clipped[4 * b + 3] - run.depthBias;
        const cx = ax * w * 0.5, cy = ay * w * 0.5;
        const corners = [
          [sa[0] - cx + ox * w, sa[1] - cy + oy * w, za],
          [sa[0] - cx - ox * 0.5, sa[1] - cy - oy * 0.5, za],
          [sb[0] + cx + ox * w, sb[1] + cy + oy * w, zb],
          [sb[0] + cx - ox * 0.5, sb[1] + cy - oy * 0.5, zb],
        ].map(([x, y, z]) => [x / width * 2.0 - 1.0, y / height * 2.0 - 1.0, z]);
        for (const corner of [0, 1, 2, 2, 1, 3]) out.push(...corners[corner]);
      };
      const edge = (a, n, b, opposite) => {
        if (same(n, opposite)) return run.openEdges;  // no neighbour: an open edge
        return clipped[4 * n + 3] <= 0.0 || area(screen(a), screen(n), screen(b)) <= 0.0;
      };
      const rows = this.adjacency;
      for (let f = run.firstFace; f < run.firstFace + run.faceCount; ++f) {
        const [c0, n01, c1, n12, c2, n20] = rows.subarray(6 * f, 6 * f + 6);
        if (clipped[4 * c0 + 3] <= 0 || clipped[4 * c1 + 3] <= 0 ||
            clipped[4 * c2 + 3] <= 0) continue;
        if (area(screen(c0), screen(c1), screen(c2)) <= 0.0) continue;  // faces away
        if (edge(c0, n01, c1, c2)) emit(c0, c1, c2);
        if (edge(c1, n12, c2, c0)) emit(c1, c2, c0);
        if (edge(c2, n20, c0, c1)) emit(c2, c0, c1);
      }
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(out, 3));
      this.meshes[k].geometry.dispose();
      this.meshes[k].geometry = geometry;
    });
  }
}

/** celviewer's camera: the same eye, target, field of view and near and far planes. */
export function celCamera(description, width, height) {
  const view = description.camera;
  const aspect = width / height;
  let camera;
  if (view.projection === 'orthographic') {
    const half = view.distance * Math.tan(THREE.MathUtils.degToRad(view.fov) / 2);
    camera = new THREE.OrthographicCamera(-half * aspect, half * aspect, half, -half,
                                          view.near, view.far);
  } else {
    camera = new THREE.PerspectiveCamera(view.fov, aspect, view.near, view.far);
  }
  camera.up.set(...view.up);
  camera.position.set(...view.eye);
  camera.lookAt(...view.target);
  camera.updateProjectionMatrix();
  camera.updateMatrixWorld();
  return camera;
}

/** The scene of a description (already parsed); textures are loaded from ``base``. */
export async function buildCelScene(description, base) {
  if (description.format !== FORMAT) throw new Error(`not a ${FORMAT} description`);
  THREE.ColorManagement.enabled = false;
  const geometryData = description.geometry;
  const positions = decodeArray(geometryData.positions);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('normal', new THREE.BufferAttribute(decodeArray(geometryData.normals), 3));
  if (geometryData.uvs) {
    geometry.setAttribute('uv', new THREE.BufferAttribute(decodeArray(geometryData.uvs), 2));
  } else {
    geometry.setAttribute('uv', new THREE.BufferAttribute(
      new Float32Array(positions.length / 3 * 2), 2));
  }
  if (geometryData.colors) {
    geometry.setAttribute('celColor',
                          new THREE.BufferAttribute(decodeArray(geometryData.colors), 3));
  }
  geometry.setIndex(new THREE.BufferAttribute(decodeArray(geometryData.faces), 1));
  const loader = new THREE.TextureLoader();
  const textures = {};
  for (const name of description.materials.flatMap((look) => [look.texture,
                                                               look.mtoon?.shadeMap])) {
    if (name && !(name in textures)) {
      const texture = await loader.loadAsync(new URL(name, base).href);
      texture.colorSpace = THREE.NoColorSpace;  // the file's values, as celviewer reads them
      textures[name] = texture;
    }
  }
  // three-vrm's MToon material, where a look is MToon's (the page's import map names it)
  const mtoon = description.materials.some((look) => look.mtoon);
  const { MToonMaterial } = mtoon ? await import('@pixiv/three-vrm-materials-mtoon') : {};
  const materials = description.materials.map((look) => {
    geometry.addGroup(3 * look.firstFace, 3 * look.faceCount, look.index);
    if (look.mtoon) return mtoonMaterial(MToonMaterial, look, textures);
    return celMaterial(look, description.lights, description.camera, textures);
  });
  description.materials.forEach((look) => {  // MToon outlines: the faces drawn again
    const outline = materials[look.index].userData.outline;
    if (!outline) return;
    geometry.addGroup(3 * look.firstFace, 3 * look.faceCount, materials.length);
    materials.push(outline);
  });
  const scene = new THREE.Scene();
  if (mtoon) scene.add(...mtoonLights(description.lights));
  const mesh = new THREE.Mesh(geometry, materials);
  mesh.name = description.name;
  scene.add(mesh);
  const runs = description.materials.filter((look) => look.outline).map((look) => ({
    firstFace: look.firstFace, faceCount: look.faceCount, ...look.outline,
  }));
  const outline = new SilhouetteOutline(positions, decodeArray(geometryData.adjacency), runs);
  scene.add(outline.group);
  return { scene, mesh, outline, description };
}

/** Read the description at ``url`` and build its scene. */
export async function loadCelScene(url) {
  const address = new URL(url, document.baseURI);
  const response = await fetch(address);
  if (!response.ok) throw new Error(`${url}: ${response.status} ${response.statusText}`);
  return buildCelScene(await response.json(), address);
}

/** A WebGL renderer that writes celviewer's colours as they are, on its background. */
export function celRenderer(description, canvas) {
  const renderer = new THREE.WebGLRenderer({
    canvas, antialias: false, alpha: description.transparent, preserveDrawingBuffer: true,
  });
  // The ShaderMaterials write their values as they are whatever this says (they include no
  // colour space step); three-vrm's MToon material computes in linear light and encodes to it.
  const mtoon = description.materials.some((look) => look.mtoon);
  renderer.outputColorSpace = mtoon ? THREE.SRGBColorSpace : THREE.LinearSRGBColorSpace;
  renderer.setPixelRatio(1);
  const [r, g, b, a] = description.background;
  renderer.setClearColor(new THREE.Color(r, g, b), description.transparent ? 0.0 : a);
  return renderer;
}

/** Draw ``celScene`` into ``renderer``'s canvas with celviewer's camera. */
export function drawCelScene(renderer, celScene) {
  const size = renderer.getSize(new THREE.Vector2());
  const camera = celCamera(celScene.description, size.x, size.y);
  celScene.outline.update(camera, size.x, size.y);
  renderer.render(celScene.scene, camera);
  return camera;
}
