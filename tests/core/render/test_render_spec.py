"""Pixel checks that the article's rules hold in the rendered image.

The scene is a unit sphere seen through an orthographic camera, so the normal
(and N.L) under every pixel is known in closed form and each check can compare
the picture with the formula, pixel by pixel.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given
from hypothesis import settings as hyp_settings
from hypothesis import strategies as st

from celviewer.core.io import load_mesh
from celviewer.core.render.look_terms import LookTerms
from celviewer.core.render.offscreen import render_image
from celviewer.core.render.programs import MeshVariant, light_uniforms, mesh_shader_sources
from celviewer.core.render.uniforms import set_uniforms
from celviewer.core.shading.lights import pack_lights, vertex_shade
from celviewer.core.shading.policies import vertex_lighting
from celviewer.core.shading.ramp import Ramp, ramp_index
from celviewer.options import CameraSettings, Light, Settings

SIZE = (200, 200)
RAMP4 = [(0.25, 0.25, 0.25), (0.5, 0.5, 0.5), (0.75, 0.75, 0.75), (1.0, 1.0, 1.0)]
BACKGROUND = (0.0, 0.0, 1.0, 1.0)
WHITE = (1.0, 1.0, 1.0, 1.0)


def _write_sphere_obj(path, with_uvs: bool) -> None:
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=5)
    lines = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in sphere.vertices]
    if with_uvs:
        # Any UVs do: the texture is a single colour.
        lines += [f"vt {0.5 + x * 0.5:.6f} {0.5 + y * 0.5:.6f}" for x, y, _ in sphere.vertices]
        lines += [f"f {a}/{a} {b}/{b} {c}/{c}" for a, b, c in sphere.faces + 1]
    else:
        lines += [f"f {a} {b} {c}" for a, b, c in sphere.faces + 1]
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def sphere(tmp_path_factory):
    path = tmp_path_factory.mktemp("sphere") / "sphere.obj"
    _write_sphere_obj(path, with_uvs=False)
    return load_mesh(path)


@pytest.fixture(scope="module")
def textured_sphere(tmp_path_factory):
    from PIL import Image

    folder = tmp_path_factory.mktemp("textured")
    _write_sphere_obj(folder / "sphere.obj", with_uvs=True)
    Image.new("RGB", (4, 4), (128, 204, 255)).save(folder / "flat.png")
    return load_mesh(folder / "sphere.obj", texture=folder / "flat.png")


def sphere_settings(**lights) -> Settings:
    settings = Settings()
    settings.camera = CameraSettings(projection="orthographic", distance=3.6, fov=38.0)
    settings.view.msaa = 0
    settings.view.background = BACKGROUND
    settings.outline.enabled = False
    settings.shading.base_color = WHITE
    settings.shading.mode = "cel"
    settings.ramp.texels = list(RAMP4)
    settings.lights = [Light(kind="directional", vector=(0.0, 0.0, 1.0))]
    return settings


def draw(renderer, mesh, settings: Settings, size=SIZE) -> np.ndarray:
    renderer.set_mesh(mesh)
    return render_image(settings, None, size, renderer=renderer)


def surface_under_pixels(settings: Settings, size=SIZE):
    """World point and normal on the unit sphere under every pixel centre (NaN off the sphere)."""
    half_height = settings.camera.distance * math.tan(math.radians(settings.camera.fov) / 2)
    half_width = half_height * size[0] / size[1]
    xs = ((np.arange(size[0]) + 0.5) / size[0] * 2 - 1) * half_width
    ys = (1 - (np.arange(size[1]) + 0.5) / size[1] * 2) * half_height
    x, y = np.meshgrid(xs, ys)
    z = np.sqrt(np.clip(1 - x**2 - y**2, 0, None))
    inside = x**2 + y**2 < 0.97**2  # away from the polygonal rim
    points = np.dstack([x, y, z])
    return points, inside


def grey_levels(image: np.ndarray) -> np.ndarray:
    return image[..., 0].astype(int)


def test_directional_light_shows_exactly_the_ramp_bands_at_the_formula_edges(renderer, sphere):
    settings = sphere_settings()
    image = draw(renderer, sphere, settings)
    points, inside = surface_under_pixels(settings)
    shade = points[..., 2]  # N.L with L = +Z
    expected_index = ramp_index(shade, 4)
    expected = np.round(np.array([t[0] for t in RAMP4])[expected_index] * 255).astype(int)
    near_edge = np.min(np.abs(shade[..., None] - np.array([0.25, 0.5, 0.75])), axis=-1) < 0.02
    checked = inside & ~near_edge
    actual = grey_levels(image)
    assert checked.sum() > 10000
    assert np.array_equal(actual[checked], expected[checked])
    # Exactly the ramp's distinct values appear on the sphere, nothing in between.
    assert set(np.unique(actual[inside])) == {64, 128, 191, 255}


def test_band_edge_sits_where_the_index_formula_puts_it(renderer, sphere):
    """Along the equator the first band change from the centre is at N.L = 3/4."""
    settings = sphere_settings()
    image = draw(renderer, sphere, settings)
    row = SIZE[1] // 2
    levels = grey_levels(image)[row]
    centre = SIZE[0] // 2
    change = next(x for x in range(centre, SIZE[0]) if levels[x] != 255)
    # N.L = z = sqrt(1 - x^2) falls below 3/4 at x = sqrt(1 - 9/16).
    half_width = settings.camera.distance * math.tan(math.radians(settings.camera.fov) / 2)
    expected_x = (math.sqrt(1 - 0.75**2) / half_width * 0.5 + 0.5) * SIZE[0]
    assert abs(change - expected_x) <= 1.0


def test_plain_and_textured_cel_put_band_edges_in_the_same_place(renderer, textured_sphere):
    colour = (128 / 255, 204 / 255, 255 / 255, 1.0)
    plain = sphere_settings()
    plain.shading.base_color = colour
    textured = sphere_settings()
    textured.shading.mode = "textured"
    cel_image = draw(renderer, textured_sphere, plain)
    textured_image = draw(renderer, textured_sphere, textured)
    difference = np.abs(cel_image.astype(int) - textured_image.astype(int)).max(axis=2)
    assert difference.max() <= 2


def test_point_light_leaves_everything_outside_its_radius_unlit(renderer, sphere):
    light = Light(kind="point", vector=(0.0, 0.0, 1.6), radius=1.2)
    settings = sphere_settings()
    settings.lights = [light]
    image = draw(renderer, sphere, settings)
    points, inside = surface_under_pixels(settings)
    distance = np.linalg.norm(points - np.array(light.vector), axis=-1)
    levels = grey_levels(image)
    far = inside & (distance > light.radius + 0.02)
    near = inside & (distance < light.radius - 0.02)
    assert far.sum() > 1000 and near.sum() > 1000
    assert np.all(levels[far] == 64)  # ramp texel 0: d = 0
    to_light = np.array(light.vector) - points
    shade = np.einsum("ijk,ijk->ij", points, to_light) / distance
    expected = np.round(np.array([t[0] for t in RAMP4])[ramp_index(shade, 4)] * 255)
    away_from_edges = near & (np.min(np.abs(shade[..., None] - [0.25, 0.5, 0.75]), -1) > 0.02)
    assert np.array_equal(levels[away_from_edges], expected[away_from_edges])


def test_two_lights_give_the_brightest_of_each(renderer, sphere):
    left = Light(kind="directional", vector=(-1.0, 0.2, 0.6))
    right = Light(kind="directional", vector=(1.0, -0.1, 0.5))
    images = {}
    for name, lights in {"left": [left], "right": [right], "both": [left, right]}.items():
        settings = sphere_settings()
        settings.lights = lights
        images[name] = grey_levels(draw(renderer, sphere, settings))
    brightest = np.maximum(images["left"], images["right"])
    _, inside = surface_under_pixels(sphere_settings())
    mismatch = (images["both"] != brightest) & inside
    assert mismatch.mean() < 0.001
    both_sum = sphere_settings()
    both_sum.lights = [left, right]
    both_sum.shading.combine = "sum"
    summed = grey_levels(draw(renderer, sphere, both_sum))
    assert np.all(summed[inside] >= images["both"][inside])
    assert (summed[inside] > images["both"][inside]).mean() > 0.05


def test_flat_mode_ignores_lights(renderer, sphere):
    settings = sphere_settings()
    settings.shading.mode = "flat"
    settings.shading.base_color = (0.2, 0.6, 0.4, 1.0)
    image = draw(renderer, sphere, settings)
    _, inside = surface_under_pixels(settings)
    assert np.all(image[inside][:, :3] == np.round(np.array([0.2, 0.6, 0.4]) * 255).astype(int))


def _outline_run(image: np.ndarray, row: int) -> int:
    """Length of the outline-coloured run right of the sphere on one row."""
    red = (image[row, :, 0] > 200) & (image[row, :, 1] < 60) & (image[row, :, 2] < 60)
    xs = np.flatnonzero(red[SIZE[0] // 2:]) + SIZE[0] // 2
    return int(xs.max() - xs.min() + 1) if len(xs) else 0


@pytest.mark.parametrize("method", ["backface", "silhouette", "hull"])
@pytest.mark.parametrize("width", [1, 2, 3, 5, 8, 10])
def test_outline_has_the_requested_width_at_the_silhouette(renderer, sphere, method, width):
    settings = sphere_settings()
    settings.shading.base_color = (0.0, 1.0, 0.0, 1.0)
    settings.ramp.texels = [(1.0, 1.0, 1.0)] * 4
    settings.outline.enabled = True
    settings.outline.method = method
    settings.outline.width = float(width)
    settings.outline.color = (1.0, 0.0, 0.0, 1.0)
    image = draw(renderer, sphere, settings)
    runs = [_outline_run(image, row) for row in (SIZE[1] // 2 - 1, SIZE[1] // 2)]
    # The line may cover the last half pixel of the fill: width or width + 1 pixels.
    assert all(width <= run <= width + 1 for run in runs), runs


@pytest.mark.parametrize("method", ["backface", "silhouette", "hull"])
def test_outline_is_depth_tested(renderer, sphere, method):
    """No line of the far side shows through the sphere."""
    settings = sphere_settings()
    settings.outline.enabled = True
    settings.outline.method = method
    settings.outline.color = (1.0, 0.0, 0.0, 1.0)
    image = draw(renderer, sphere, settings)
    _, inside = surface_under_pixels(settings)
    red = (image[..., 0] > 200) & (image[..., 2] < 60) & (image[..., 1] < 60)
    assert red.sum() > 500
    assert not np.any(red & inside)


# --- the two lighting paths agree at the vertices ------------------------------------------------

PROBE_VERTEX = """
#version 330 core
// Places vertex i on pixel i of the probe target, so the real fragment shader
// evaluates the per-pixel lighting exactly at each vertex.
uniform int u_columns;
uniform vec2 u_grid;
in vec3 in_position;
in vec3 in_normal;
out vec3 v_position;
out vec3 v_normal;
void main() {
    v_position = in_position;
    v_normal = in_normal;
    vec2 cell = vec2(gl_VertexID % u_columns, gl_VertexID / u_columns) + 0.5;
    gl_Position = vec4(cell / u_grid * 2.0 - 1.0, 0.0, 1.0);
}
"""

PROBE_COLUMNS = 32


class Probe:
    """The renderer's own per-pixel cel fragment shader, one program per light set,
    behind a vertex shader that puts vertex i on pixel i."""

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self.programs: dict[MeshVariant, object] = {}
        identity = Ramp(np.repeat((np.arange(256) / 255.0)[:, None], 3, axis=1).astype("f4"))
        self.ramp = ctx.texture((256, 1), 3, identity.texels.tobytes(), dtype="f4")

    def program(self, variant: MeshVariant):
        if variant not in self.programs:
            fragment = mesh_shader_sources(variant)[1]
            self.programs[variant] = self.ctx.program(vertex_shader=PROBE_VERTEX,
                                                      fragment_shader=fragment)
        return self.programs[variant]

    def release(self) -> None:
        for program in self.programs.values():
            program.release()
        self.ramp.release()


@pytest.fixture(scope="module")
def probe(gl_context):
    probe = Probe(gl_context)
    yield probe
    probe.release()


def gpu_vertex_shade_index(ctx, probe, positions, normals, lights, combine,
                           domain: str = "clamp") -> np.ndarray:
    packed = pack_lights(lights)
    variant = MeshVariant.of("cel", per_vertex=False, vertex_color=False, band_softness=False,
                             packed=packed, combine=combine,
                             look=LookTerms(half_lambert=domain == "half-lambert"))
    program = probe.program(variant)
    count = len(positions)
    rows = math.ceil(count / PROBE_COLUMNS)
    color = ctx.renderbuffer((PROBE_COLUMNS, rows), 4, dtype="f4")
    framebuffer = ctx.framebuffer(color_attachments=[color])
    vbo_p = ctx.buffer(positions.astype("f4"))
    vbo_n = ctx.buffer(normals.astype("f4"))
    content = [(vbo_p, "3f", "in_position"), (vbo_n, "3f", "in_normal")]
    # Without positional lights the fragment shader reads no position: the linker drops it.
    vao = ctx.vertex_array(program, [entry for entry in content if entry[2] in program])
    try:
        framebuffer.use()
        framebuffer.clear(0.0, 0.0, 0.0, 0.0)
        set_uniforms(program, light_uniforms(packed, colours=False))
        program["u_columns"].value = PROBE_COLUMNS
        program["u_grid"].value = (PROBE_COLUMNS, rows)
        program["u_base_color"].value = WHITE
        program["u_ramp_size"].value = 256
        program["u_ramp"].value = 0
        probe.ramp.use(0)
        vao.render(mode=0)  # GL_POINTS
        data = np.frombuffer(framebuffer.read(components=4, dtype="f4"), dtype="f4")
        tones = data.reshape(rows * PROBE_COLUMNS, 4)[:count, 0]
        return np.rint(tones * 255).astype(int)
    finally:
        from celviewer.core.render.targets import park_framebuffer

        park_framebuffer(ctx)
        for item in (vao, vbo_p, vbo_n, framebuffer, color):
            item.release()


unit = st.floats(-1.0, 1.0, allow_nan=False)
vectors = st.tuples(unit, unit, unit).filter(lambda v: sum(c * c for c in v) > 0.01)
lights_strategy = st.lists(
    st.one_of(
        st.builds(lambda v: Light(kind="directional", vector=v), vectors),
        st.builds(lambda v, r: Light(kind="point", vector=tuple(c * 1.5 for c in v), radius=r),
                  vectors, st.floats(0.2, 3.0)),
    ),
    min_size=1, max_size=5,
)


@hyp_settings(max_examples=30, deadline=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**32 - 1), lights=lights_strategy,
       combine=st.sampled_from(["max", "sum", "merged", "key"]),
       domain=st.sampled_from(["clamp", "half-lambert"]))
def test_per_pixel_and_per_vertex_lighting_agree_at_the_vertices(ctx, probe, seed, lights,
                                                                   combine, domain):
    rng = np.random.default_rng(seed)
    count = 500
    positions = rng.uniform(-1, 1, (count, 3)).astype("f4")
    normals = rng.normal(size=(count, 3))
    normals = (normals / np.linalg.norm(normals, axis=1, keepdims=True)).astype("f4")
    if combine in ("merged", "key"):  # the per-vertex path's policies (white lights)
        cpu_shade = np.clip(vertex_lighting(positions, normals, pack_lights(lights),
                                            combine, domain=domain).shade, 0.0, 1.0)
    else:
        cpu_shade = vertex_shade(positions, normals, lights, combine, domain=domain)
    cpu = ramp_index(cpu_shade, 256)
    gpu = gpu_vertex_shade_index(ctx, probe, positions, normals, lights, combine, domain)
    # float32 on both sides; only a value within rounding of a texel edge or of a
    # light's radius may fall on the other side.
    ambiguous = np.abs(cpu_shade * 256 - np.round(cpu_shade * 256)) < 1e-3
    for light in lights:
        if light.kind == "point":
            distance = np.linalg.norm(positions - np.array(light.vector, dtype="f4"), axis=1)
            ambiguous |= np.abs(distance - light.radius) < 1e-4
    assert np.array_equal(cpu[~ambiguous], gpu[~ambiguous])


def test_band_softness_blends_only_at_band_edges(renderer, sphere):
    hard = sphere_settings()
    soft = sphere_settings()
    soft.shading.band_softness = 2.0
    hard_levels = grey_levels(draw(renderer, sphere, hard))
    soft_levels = grey_levels(draw(renderer, sphere, soft))
    points, inside = surface_under_pixels(hard)
    distance_to_edge = np.min(np.abs(points[..., 2][..., None] - [0.25, 0.5, 0.75]), axis=-1)
    far = inside & (distance_to_edge > 0.06)
    assert np.array_equal(soft_levels[far], hard_levels[far])
    between = ~np.isin(soft_levels[inside], [64, 128, 191, 255])
    assert between.sum() > 100  # anti-aliased steps exist
    assert np.isin(hard_levels[inside], [64, 128, 191, 255]).all()
