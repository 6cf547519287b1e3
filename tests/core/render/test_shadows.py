"""Cast shadows on real pixels, checked against the scene's geometry (issue 24).

Each scene is written here (a sphere over a floor, a cube on it, a torus) and seen through an
orthographic camera, so every floor pixel's point is known: the picture must show the
floor's band where the point sees the light past the caster, and the ramp's darkest band
where it does not; pixels within two of a band or shadow edge are not judged (the mesh is
made of facets, the edge is one texel of a map wide)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy import ndimage
from shadowscenes import (
    CUBE_HALF,
    FLOOR_Y,
    SPHERE_CENTER,
    SPHERE_RADIUS,
    Scene,
    floor_points,
    load_scene,
    march_torus,
    pixel_rays,
    ray_hits_box,
    ray_hits_sphere,
    sphere_part,
    torus_normals,
    write_scene,
)

from celviewer.core.render.offscreen import render_image
from celviewer.options import CameraSettings, Light, MaterialLook, Settings

SIZE = (200, 150)
#: Four tones, each a grey its band can be told by.
RAMP4 = [(0.25, 0.25, 0.25), (0.5, 0.5, 0.5), (0.75, 0.75, 0.75), (1.0, 1.0, 1.0)]
BACKGROUND = (0.0, 0.0, 1.0, 1.0)
#: From above and aside, so the floor around the caster and its shadow is in view.
CAMERA = CameraSettings(projection="orthographic", azimuth=20.0, elevation=55.0, distance=2.6,
                        fov=38.0)
#: Pixels this close to an edge of the expected picture are not judged.
MARGIN = 2


def scene_settings(lights: list[Light], **shadows) -> Settings:
    settings = Settings()
    settings.camera = dataclasses.replace(CAMERA)
    settings.view.msaa = 0
    settings.view.background = BACKGROUND
    settings.outline.enabled = False
    settings.lines.boundary = False
    settings.shading.base_color = (1.0, 1.0, 1.0, 1.0)
    settings.ramp.texels = list(RAMP4)
    settings.ramp.stops = []
    settings.lights = lights
    settings.shadows.enabled = True
    for name, value in shadows.items():
        setattr(settings.shadows, name, value)
    return settings


def draw(renderer, scene: Scene, settings: Settings) -> np.ndarray:
    renderer.set_mesh(scene.mesh)
    return render_image(settings, None, SIZE, renderer=renderer)


def band_of(value: np.ndarray) -> np.ndarray:
    """The ramp index of shading values (``ramp_index``: floor(d N), at most N - 1)."""
    return np.clip(np.floor(np.clip(value, 0.0, 1.0) * len(RAMP4)), 0, len(RAMP4) - 1)


def judged(expected: np.ndarray, where: np.ndarray) -> np.ndarray:
    """``where``, less the pixels within ``MARGIN`` of a change in ``expected`` or of its edge."""
    size = 2 * MARGIN + 1
    steady = ndimage.minimum_filter(expected, size) == ndimage.maximum_filter(expected, size)
    return steady & ndimage.binary_erosion(where, iterations=MARGIN)


def picture_bands(image: np.ndarray) -> np.ndarray:
    """The band each pixel's grey is (-1 where it is none of the ramp's tones)."""
    grey = image[..., 0].astype(float)
    tones = np.array([round(t[0] * 255) for t in RAMP4], dtype=float)
    nearest = np.argmin(np.abs(grey[..., None] - tones), axis=-1)
    exact = np.abs(grey - tones[nearest]) <= 2
    return np.where(exact, nearest, -1)


def floor_value(points: np.ndarray, light: Light, caster, casts: bool = True) -> np.ndarray:
    """A light's shading value on the floor (N.L x intensity), 0 where ``caster`` hides it
    (where ``casts``)."""
    if light.kind == "directional":
        toward = np.asarray(light.vector) / np.linalg.norm(light.vector)
        toward = np.broadcast_to(toward, points.shape)
        reach = np.full(points.shape[:2], np.inf)
        value = np.full(points.shape[:2], toward[0, 0, 1])
    else:
        offset = np.asarray(light.vector) - points
        reach = np.linalg.norm(offset, axis=-1)
        toward = offset / reach[..., None]
        value = np.where(reach <= light.radius, toward[..., 1], 0.0)
    if casts and light.shadow:
        value = np.where(caster(points + toward * 1e-6, toward, reach), 0.0, value)
    return value * light.intensity


def floor_expectation(scene: Scene, settings: Settings, light: Light | list[Light], caster) \
        -> tuple[np.ndarray, np.ndarray]:
    """The band each floor pixel should show with shadows (the brightest light's, 0 where
    ``caster`` hides every light), and the floor pixels in view."""
    points, on_floor = floor_points(scene, settings, SIZE)
    origins, directions = pixel_rays(settings, SIZE)
    hidden = caster(origins, directions)  # the caster stands between the eye and the floor
    lights = light if isinstance(light, list) else [light]
    value = np.max([floor_value(points, each, caster) for each in lights], axis=0)
    return band_of(value), on_floor & ~hidden


def sphere_caster(scene: Scene):
    center, radius = scene.world(SPHERE_CENTER), scene.length(SPHERE_RADIUS)
    return lambda origins, directions, reach=np.inf: ray_hits_sphere(origins, directions,
                                                                     center, radius, reach)


def cube_caster(scene: Scene):
    low = scene.world((-CUBE_HALF, FLOOR_Y, -CUBE_HALF))
    high = scene.world((CUBE_HALF, FLOOR_Y + 2 * CUBE_HALF, CUBE_HALF))
    return lambda origins, directions, reach=np.inf: ray_hits_box(origins, directions, low, high)


def check_floor(image: np.ndarray, expected: np.ndarray, floor: np.ndarray) -> None:
    where = judged(expected, floor)
    bands = picture_bands(image)
    wrong = where & (bands != expected)
    assert where.sum() > 2000
    shadow = where & (expected == 0)
    assert wrong.sum() == 0, (f"{wrong.sum()} of {where.sum()} floor pixels off their band "
                              f"({shadow.sum()} in shadow; shown {np.unique(bands[wrong])}, "
                              f"expected {np.unique(expected[wrong])})")


@pytest.mark.parametrize("lighting", ["pixel", "vertex"])
def test_a_sphere_over_a_floor_casts_its_shadow_in_the_darkest_band(renderer, sphere_floor,
                                                                     lighting) -> None:
    light = Light(vector=(-0.8, 1.0, 0.3))
    settings = scene_settings([light])
    settings.shading.lighting = lighting
    expected, floor = floor_expectation(sphere_floor, settings, light, sphere_caster(sphere_floor))
    assert (judged(expected, floor) & (expected == 0)).sum() > 300  # a shadow in view
    check_floor(draw(renderer, sphere_floor, settings), expected, floor)
    settings.shadows.enabled = False
    lit = np.where(floor, band_of(np.full(expected.shape, light.vector[1]
                                          / np.linalg.norm(light.vector))), 0)
    check_floor(draw(renderer, sphere_floor, settings), lit, floor)


@pytest.mark.parametrize("position", [(-0.35, 0.45, 0.1), (-1.2, 1.4, 0.3)],
                         ids=["cube-map-inside", "frustum-outside"])
def test_a_point_light_in_range_casts_and_one_out_of_range_does_not(renderer, sphere_floor,
                                                                     position) -> None:
    light = Light(kind="point", vector=position, radius=4.0)
    settings = scene_settings([light])
    expected, floor = floor_expectation(sphere_floor, settings, light, sphere_caster(sphere_floor))
    assert (judged(expected, floor) & (expected == 0)).sum() > 300
    check_floor(draw(renderer, sphere_floor, settings), expected, floor)
    # a radius that reaches no part of the scene: nothing lit, nothing cast, no map drawn
    far = dataclasses.replace(light, vector=(0.0, 3.0, 0.0), radius=1.5)
    settings.lights = [far]
    draws = renderer.shadows.draws
    with_shadows = draw(renderer, sphere_floor, settings)
    assert renderer.shadows.draws == draws
    settings.shadows.enabled = False
    assert np.array_equal(with_shadows, draw(renderer, sphere_floor, settings))


def test_a_cube_on_the_floor_meets_its_shadow(renderer, cube_floor) -> None:
    """No light leaks at the contact: the floor right beside the cube's base, on the shadow
    side, is in the shadow (seen from above, the base's edge is the top's)."""
    light = Light(vector=(0.9, 1.0, 0.5))
    settings = scene_settings([light])
    settings.camera.elevation = 89.0
    expected, floor = floor_expectation(cube_floor, settings, light, cube_caster(cube_floor))
    check_floor(draw(renderer, cube_floor, settings), expected, floor)
    # the floor pixels touching the cube's outline on the shadow side, judged one by one
    image = draw(renderer, cube_floor, settings)
    cube = ~floor & (picture_bands(image) >= 0) & (image[..., 2] < 250)
    ring = ndimage.binary_dilation(cube, iterations=1) & ~cube & floor
    beside = ring & ndimage.binary_erosion(expected == 0, iterations=1)
    assert beside.sum() > 20
    bands = picture_bands(image)
    assert (bands[beside] == 0).all(), f"{(bands[beside] != 0).sum()} pixels leak light"


# --- acne and self-shadowing ----------------------------------------------------------------

#: Two bands: a lit side of one band, and the unlit darkest band below N.L = 1/16.
TWO_BANDS = [(0.25, 0.25, 0.25)] + [(1.0, 1.0, 1.0)] * 15


@pytest.fixture(scope="module")
def ball(tmp_path_factory) -> Scene:
    folder = tmp_path_factory.mktemp("ball")
    return load_scene(write_scene(folder / "ball.obj", [("ball", sphere_part(5))]))


def sphere_normals(scene: Scene, settings: Settings) \
        -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sphere's point and normal under each pixel (H, W, 3) and where it covers it."""
    origins, directions = pixel_rays(settings, SIZE)
    center, radius = scene.world(SPHERE_CENTER), scene.length(SPHERE_RADIUS)
    offset = origins - center
    b = np.einsum("...i,...i->...", offset, directions)
    disc = b * b - (np.einsum("...i,...i->...", offset, offset) - radius * radius)
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    points = origins + directions * t[..., None]
    return points, (points - center) / radius, disc > 0


@pytest.mark.parametrize(("lighting", "softness", "map_size"),
                         [("pixel", 0.0, 2048), ("pixel", 0.0, 256), ("pixel", 3.0, 1024),
                          ("vertex", 0.0, 2048)])
@pytest.mark.parametrize("light", [Light(vector=(0.3, 0.5, 1.0)), Light(vector=(1.0, 0.3, 0.4)),
                                   Light(kind="point", vector=(0.9, 0.6, 1.2), radius=5.0)],
                         ids=["front", "grazing", "point"])
def test_a_lit_sphere_has_no_acne(renderer, ball, lighting, softness, map_size, light) -> None:
    """The lit side of a sphere is one band: nothing on it can shadow it, so a darker pixel
    there is the surface shadowing itself (acne). Only the rim of the lit side, where N.L is
    under 0.1 and the facets part from the round normals, is not judged."""
    settings = scene_settings([light], softness=softness, map_size=map_size)
    settings.camera.elevation = 15.0
    settings.ramp.texels = list(TWO_BANDS)
    settings.shading.lighting = lighting
    points, normals, covered = sphere_normals(ball, settings)
    if light.kind == "directional":
        toward = np.asarray(light.vector) / np.linalg.norm(light.vector)
    else:
        toward = np.asarray(light.vector) - points
        toward /= np.linalg.norm(toward, axis=-1, keepdims=True)
    n_dot_l = np.einsum("...i,...i->...", normals, toward)
    lit_side = ndimage.binary_erosion(covered & (n_dot_l > 0.1), iterations=MARGIN)
    assert lit_side.sum() > 800
    image = draw(renderer, ball, settings)
    dark = lit_side & (image[..., 0] < 250)
    assert dark.sum() == 0, f"{dark.sum()} acne pixels on the lit side"


@pytest.fixture(scope="module")
def torus(tmp_path_factory) -> Scene:
    import trimesh

    folder = tmp_path_factory.mktemp("torus")
    ring = trimesh.creation.torus(0.5, 0.2, major_sections=96, minor_sections=48)
    ring.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    return load_scene(write_scene(folder / "torus.obj", [("ring", ring)]))


def test_a_torus_shadows_its_own_inner_side_under_a_grazing_light(renderer, torus) -> None:
    """A light grazing the ring from +x lights the inside of its far (-x) side, where the
    near side stands in its way: each pixel of the ring shows the band of its N.L where the
    light reaches it past the ring and the darkest band where the ring itself is in the way
    (the ring's surface and its shadow found by marching rays through the ring)."""
    light = Light(vector=(1.0, 0.04, 0.0))
    settings = scene_settings([light])
    settings.camera.azimuth, settings.camera.elevation = 0.0, 60.0
    major, minor = torus.length(0.5), torus.length(0.2)
    origins, directions = pixel_rays(settings, SIZE)
    distance, covered = march_torus(origins, directions, major, minor, 8.0, minor / 8)
    points = origins + directions * np.where(covered, distance, 0.0)[..., None]
    normals = torus_normals(points, major, minor)
    toward = np.asarray(light.vector) / np.linalg.norm(light.vector)
    n_dot_l = normals @ toward
    start = points + normals * 1e-4 + toward * 1e-4
    _, blocked = march_torus(start, np.broadcast_to(toward, start.shape), major, minor, 3.0,
                             minor / 16)
    expected = np.where(covered & blocked & (n_dot_l > 0), 0.0, band_of(n_dot_l))
    where = judged(expected, covered)
    self_shadowed = where & blocked & (n_dot_l > 0.25)  # lit bands the ring takes away
    assert self_shadowed.sum() > 150
    bands = picture_bands(draw(renderer, torus, settings))
    wrong = where & (bands != expected)
    assert wrong.sum() <= 0.001 * where.sum(), \
        f"{wrong.sum()} of {where.sum()} pixels off ({(wrong & self_shadowed).sum()} in shadow)"
    settings.shadows.enabled = False  # without shadows the inner side keeps its light
    assert (picture_bands(draw(renderer, torus, settings))[self_shadowed] > 0).mean() > 0.98


def test_a_light_with_shadow_no_casts_none(renderer, sphere_floor) -> None:
    """Two lights, the second dimmer: both cast, the floor is darkest only where neither
    reaches it and the second's band where only it does; with the second's ``shadow=no``
    (the CLI's ``;shadow=no``), its shadow is gone and the first's is in the second's band."""
    key = Light(vector=(-0.8, 1.0, 0.3))
    fill = Light(vector=(-0.5, 1.0, -0.3), intensity=0.45)
    caster = sphere_caster(sphere_floor)
    for lights in ([key, fill], [key, dataclasses.replace(fill, shadow=False)]):
        settings = scene_settings(lights)
        expected, floor = floor_expectation(sphere_floor, settings, lights, caster)
        check_floor(draw(renderer, sphere_floor, settings), expected, floor)
        where = judged(expected, floor)
        dark = (where & (expected == 0)).sum()
        assert dark > 100 if lights[1].shadow else dark == 0
        assert (where & (expected == 1)).sum() > 300  # the key light's shadow, lit by the fill


@pytest.mark.parametrize("receive", [0.0, 0.5])
def test_a_material_takes_its_receive_share_of_the_shadow(renderer, sphere_floor,
                                                          receive) -> None:
    """VRM 0.x's _ReceiveShadowRate (``shadows.receive``, per material): the floor at 0 takes
    no shadow, at 0.5 its shadowed points keep half their light; the ball still casts."""
    light = Light(vector=(-0.8, 1.0, 0.3))
    settings = scene_settings([light])
    settings.materials["floor"] = MaterialLook({"shadows.receive": receive})
    expected, floor = floor_expectation(sphere_floor, settings, light, sphere_caster(sphere_floor))
    lit = light.vector[1] / np.linalg.norm(light.vector)
    shadowed = judged(expected, floor) & (expected == 0)
    assert shadowed.sum() > 300
    # shading x mix(1, shadow, receive): a shadowed point keeps 1 - receive of its light
    taken = np.where(expected == 0, band_of(np.full(expected.shape, lit * (1.0 - receive))),
                     expected)
    check_floor(draw(renderer, sphere_floor, settings), taken, floor)


@pytest.mark.parametrize("lighting", ["pixel", "vertex"])
def test_under_half_lambert_the_shadow_multiplies_the_mapped_value(renderer, sphere_floor,
                                                                   lighting) -> None:
    """MToon's domain (N.L * 0.5 + 0.5): the shadow multiplies each light's value after the
    mapping (three-vrm's shading *= shadow), so the shadowed floor is in the darkest band,
    not at half-Lambert's 0.5 of an unlit N.L, and the lit floor in the mapped one."""
    light = Light(vector=(-1.0, 0.5, 0.3))  # the floor: N.L 0.43, band 1; mapped 0.72, band 2
    settings = scene_settings([light])
    settings.shading.lighting = lighting
    settings.shading.ramp_domain = "half-lambert"
    points, floor = floor_points(sphere_floor, settings, SIZE)
    origins, directions = pixel_rays(settings, SIZE)
    caster = sphere_caster(sphere_floor)
    floor &= ~caster(origins, directions)
    unshadowed = floor_value(points, light, caster, casts=False)
    shadowed = floor_value(points, light, caster) == 0.0
    value = np.where(shadowed, 0.0, unshadowed * 0.5 + 0.5)
    expected = band_of(value)
    assert (judged(expected, floor) & (expected == 0)).sum() > 300  # a shadow in view
    check_floor(draw(renderer, sphere_floor, settings), expected, floor)
