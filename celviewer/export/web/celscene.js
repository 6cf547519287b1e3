// celviewer's look as a three.js scene (written by `celviewer export --to threejs`).
//
// loadCelScene(url) reads the JSON description beside this module and returns the scene, the
// camera celviewer drew with and the outline; draw(renderer) renders them. Each material is a
// RawShaderMaterial running celviewer's own mesh program for its look: the shader text of
// core/render/shaders (mesh.vert, mesh.frag, lighting.glsl, look.glsl, mtoon.glsl ...) with
// the variant's #defines, written into the description at export time (threejs_shader.py),
// with the uniforms the renderer's fill pass sets. No shading is written here.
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

/** The ramp as celviewer's fill pass uploads it: an N x 2 float texture, the texels and
 * each texel's band edges (stops.DrawnRamp.rows), read texel by texel (never filtered). */
export function rampTexture(texels, edges) {
  const count = texels.length;
  const data = new Float32Array(count * 8);
  texels.forEach((texel, k) => data.set([texel[0], texel[1], texel[2], 1.0], 4 * k));
  edges.forEach((edge, k) => data.set([edge[0], edge[1], edge[2], 1.0], 4 * (count + k)));
  const texture = new THREE.DataTexture(data, count, 2, THREE.RGBAFormat, THREE.FloatType);
  texture.magFilter = texture.minFilter = THREE.NearestFilter;
  texture.wrapS = texture.wrapT = THREE.ClampToEdgeWrapping;
  texture.colorSpace = THREE.NoColorSpace;
  texture.needsUpdate = true;
  return texture;
}

/** A white 1 x 1 texture: what the fill pass binds where a material has none. */
function whiteTexture() {
  const texture = new THREE.DataTexture(new Uint8Array([255, 255, 255, 255]), 1, 1);
  texture.colorSpace = THREE.NoColorSpace;
  texture.needsUpdate = true;
  return texture;
}

/** One material's RawShaderMaterial: celviewer's own mesh program for its look (the variant
 * the renderer compiles, its GLSL written for WebGL 2 at export time: threejs_shader.py) with
 * the fill pass's uniforms; the camera's is set where the scene is drawn. */
export function celMaterial(look, programs, textures) {
  const program = programs[look.program];
  const uniforms = {};
  for (const [name, value] of Object.entries(look.uniforms)) {
    uniforms[name] = { value: Array.isArray(value) ? new Float32Array(value) : value };
  }
  const texture = look.texture ? textures[look.texture] : null;
  if (texture) {
    applySampler(texture, look.sampler);
    texture.needsUpdate = true;
  }
  uniforms.u_texture = { value: texture || whiteTexture() };
  // the look maps the page carries (the matcap), read undecoded as celviewer reads them
  for (const [slot, name] of Object.entries(look.maps || {})) {
    uniforms[`u_${slot}_map`] = { value: textures[name] };
  }
  uniforms.u_ramp = { value: rampTexture(look.ramp, look.rampEdges) };
  uniforms.u_view_projection = { value: new THREE.Matrix4() };
  const material = new THREE.RawShaderMaterial({
    name: look.name, glslVersion: THREE.GLSL3, vertexShader: program.vertex,
    fragmentShader: program.fragment, uniforms,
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
  if (m.matcapMap && textures[m.matcapMap]) {  // the matcap, decoded as MToon's textures are
    const matcap = textures[m.matcapMap].clone();
    matcap.colorSpace = THREE.SRGBColorSpace;
    matcap.flipY = false;  // three-vrm samples it at 0.5 - N.up / 2: glTF's rows, top first
    matcap.needsUpdate = true;
    parameters.matcapTexture = matcap;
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
  // each attribute under three.js's name (its own materials, bounds) and celviewer's shader's
  const attribute = (names, array, size) => {
    const shared = new THREE.BufferAttribute(array, size);
    for (const name of names) geometry.setAttribute(name, shared);
  };
  attribute(['position', 'in_position'], positions, 3);
  attribute(['normal', 'in_normal'], decodeArray(geometryData.normals), 3);
  attribute(['uv', 'in_uv'], geometryData.uvs ? decodeArray(geometryData.uvs)
    : new Float32Array(positions.length / 3 * 2), 2);
  if (geometryData.colors) attribute(['in_color'], decodeArray(geometryData.colors), 4);
  geometry.setIndex(new THREE.BufferAttribute(decodeArray(geometryData.faces), 1));
  const loader = new THREE.TextureLoader();
  const textures = {};
  for (const name of description.materials.flatMap((look) => [
    look.texture, look.mtoon?.shadeMap, ...Object.values(look.maps || {})])) {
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
    return celMaterial(look, description.programs, textures);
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
  for (const material of [celScene.mesh.material].flat()) {
    const uniform = material.uniforms && material.uniforms.u_view_projection;
    if (uniform) uniform.value.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
  }
  celScene.outline.update(camera, size.x, size.y);
  renderer.render(celScene.scene, camera);
  return camera;
}
