"""The three.js description's look: each material's resolved look (``material_look``, the
renderer's one way of reading it) turned into the mesh program ``web/celscene.js`` runs for
it (celviewer's own GLSL: ``threejs_shader``) and its uniforms, the camera as celviewer's,
the lights as the fill shader takes them, and the list of what the page does not
reproduce."""

from __future__ import annotations

import contextlib
from typing import TYPE_CHECKING, Any

import numpy as np

from celviewer.core.render.camera import camera_matrices
from celviewer.core.render.edge_aa import applies
from celviewer.core.render.fill_pass import BAND_AA_PIXELS, own_color
from celviewer.core.render.lines import silhouette_draws_boundary, width_scale
from celviewer.core.render.material_looks import line_color, material_look, outline_drawn
from celviewer.core.render.outline_pass import OUTLINE_DEPTH_BIAS, mtoon_outlined
from celviewer.core.shading.lights import pack_lights
from celviewer.core.shading.stops import drawn_ramp
from celviewer.export.threejs_shader import page_program, page_uniforms, page_variant
from celviewer.options import LINE_TYPES, Settings, material_settings

if TYPE_CHECKING:
    from celviewer.core.meshdata import Material, RenderMesh


#: The look maps the page binds to celviewer's shader (which samples them as the renderer
#: does) and gives three-vrm's MToon material: the matcap. The others are named as not carried.
PAGE_MAPS = ("matcap",)


def page_maps(settings: Settings, material: Material) -> dict[str, np.ndarray]:
    """The images of the maps the page carries for one material, by slot: the image its look
    names (``look_terms.LOOK_MAPS``) where it can be read, else its file's (the renderer's
    choice: ``fill_pass.look_maps``; an image that cannot be read is left out there too)."""
    from celviewer.core.errors import CelviewerError
    from celviewer.core.io.textures import read_texture
    from celviewer.core.render.look_terms import LOOK_MAPS

    look = material_look(settings, material.name)
    found = {slot: material.maps[slot] for slot in PAGE_MAPS if slot in material.maps}
    for slot in PAGE_MAPS:
        section, key = LOOK_MAPS[slot].split(".")
        path = getattr(getattr(look, section), key)
        if path:
            # unread, the renderer keeps the file's (and says so), as the page then does
            with contextlib.suppress(CelviewerError):
                found[slot] = read_texture(path)[0]
    return found


def _floats(values: Any) -> list[float]:
    return [float(v) for v in values]


def camera_description(settings: Settings, size: tuple[int, int]) -> dict[str, Any]:
    """Eye, target, field of view and the near and far planes celviewer draws with, and its
    matrices (column-major, as three.js's ``fromArray`` takes them) to check them by."""
    camera = settings.camera
    matrices = camera_matrices(camera, size[0] / size[1])
    projection = matrices.projection
    if camera.projection == "orthographic":
        near = (projection[2, 3] + 1.0) / projection[2, 2]
        far = (projection[2, 3] - 1.0) / projection[2, 2]
    else:
        near = projection[2, 3] / (projection[2, 2] - 1.0)
        far = projection[2, 3] / (projection[2, 2] + 1.0)
    return {"projection": camera.projection, "fov": float(camera.fov),
            "eye": _floats(matrices.eye), "target": _floats(camera.target),
            "up": [0.0, 1.0, 0.0], "near": float(near), "far": float(far),
            "distance": float(camera.distance),
            "view": _floats(np.asarray(matrices.view).T.ravel()),
            "projectionMatrix": _floats(np.asarray(projection).T.ravel())}


def lights_description(settings: Settings) -> list[dict[str, Any]]:
    """The enabled lights as the fill shader packs them: unit directions toward directional
    lights, positions and radii of positional ones, colour x intensity."""
    packed = pack_lights(settings.lights)
    lights = []
    for vector, params, colour in zip(packed.vectors, packed.params, packed.colors,
                                      strict=True):
        if vector[3] > 0.5:
            lights.append({"kind": "point", "position": _floats(vector[:3]),
                           "radius": float(params[0]), "color": _floats(colour)})
        else:
            lights.append({"kind": "directional", "direction": _floats(vector[:3]),
                           "color": _floats(colour)})
    return lights


def _optional_colour(colour: Any) -> list[float] | None:
    return None if colour is None else _floats(colour)


def mtoon_values(settings: Settings, material: Material) -> dict[str, Any]:
    """The VRMC_materials_mtoon-1.0 values three-vrm's MToonMaterial is given for a
    material's look: those the ``gltf`` target writes for it (colours in linear light, the
    ramp fitted to shading shift and toony), and whether the base colour texture is also the
    shade texture (celviewer's dark band is the texture times the shade colour)."""
    from celviewer.export.gltf_write import drawn_base
    from celviewer.export.mtoon_write import mtoon_properties

    look = drawn_base(material_settings(settings, material.name), settings, material)
    values = mtoon_properties(look, int(settings.export.size[1]))
    found = {key: value for key, value in values.items() if not key.startswith("_")}
    found["shadeTexture"] = bool(values["_shade_texture"])
    found["fitBands"], found["fitError"] = int(values["_fit"].bands), float(values["_fit"].error)
    return found


def _material(settings: Settings, look: Settings, material: Material, mesh: RenderMesh,
              first: int, count: int, texture: str | None, index: int,
              maps: dict[str, str]) -> dict[str, Any]:
    shading = look.shading
    mode = shading.mode
    if mode == "textured" and texture is None:
        mode = "cel"  # as the renderer: nothing to modulate
    colour = own_color(look, settings)
    source = mesh.source
    vertex_color = mesh.colors is not None
    if not source.vertex_colors and (mode == "textured" or colour is not None):
        vertex_color = False
    factor = (*(colour[:3] if colour is not None else material.color[:3]),
              material.color[3])
    softness = max(float(shading.band_softness), 0.0)
    if settings.view.msaa is None and applies(settings):
        softness = max(softness, BAND_AA_PIXELS)  # the export's band-edge anti-aliasing
    highlight, rim = look.highlight, look.rim
    scale = width_scale(settings, int(settings.export.size[1]))
    ramp = drawn_ramp(look.ramp)
    variant = page_variant(settings, look, material, mesh, mode, vertex_color, softness,
                           texture is not None, tuple(maps))
    uniforms = page_uniforms(settings, look, material, mesh, variant, softness,
                             camera_matrices(settings.camera, _aspect(settings)).eye,
                             ramp.count)
    return {
        "variant": variant, "uniforms": uniforms,
        "rampEdges": [_floats(edge) for edge in ramp.edges],
        "name": material.name, "index": index, "firstFace": int(first), "faceCount": int(count),
        "mode": mode, "baseColor": _floats(shading.base_color),
        "materialColor": _floats(factor),
        # the mesh's colours: the file's own (times the factor) or the materials' spread
        "vertexColors": vertex_color,
        "vertexFactor": _floats(factor) if source.vertex_colors else [1.0, 1.0, 1.0, 1.0],
        "texture": texture if mode == "textured" else None,
        # the look maps the page binds: slot -> the file of its image
        "maps": dict(maps),
        "sampler": {"filter": material.filter, "wrap": list(material.wrap)},
        "uvTransform": [*_floats(material.uv_scale), *_floats(material.uv_offset)],
        # the ramp as the renderer draws it: stops at full precision, or the texels
        "ramp": [_floats(texel) for texel in ramp.texels],
        "rampDomain": shading.ramp_domain, "combine": settings.shading.combine,
        "bandSoftness": softness,
        "shadeColor": _optional_colour(shading.shade_color),
        "shadeMultiply": shading.shade_mode == "multiply",
        "secondShadeColor": _optional_colour(shading.second_shade_color)
        if shading.shade_color is not None else None,
        "secondShadePosition": float(shading.second_shade_position),
        "highlight": {"size": float(highlight.size), "color": _floats(highlight.color),
                      "softness": float(highlight.softness)}
        if float(highlight.size) > 0.0 else None,
        "rim": {"width": float(rim.width), "color": _floats(rim.color),
                "softness": float(rim.softness), "lightMix": float(rim.light_mix)}
        if float(rim.width) > 0.0 and rim.style == "band" else None,
        "alphaMode": material.alpha_mode, "alphaCutoff": float(material.alpha_cutoff),
        "doubleSided": bool(material.double_sided),
        "outline": {"color": _floats(line_color(look, "outline", None)),
                    "width": float(look.outline.width) * scale,
                    "openEdges": silhouette_draws_boundary(look),
                    "depthBias": OUTLINE_DEPTH_BIAS}
        if outline_drawn(look) else None,
    }


def _mtoon_not_carried(settings: Settings, look: Settings, values: dict[str, Any]) -> list[str]:
    """What three-vrm's MToonMaterial does not draw of an MToon material's look."""
    from celviewer.export.mtoon_write import NOT_IN_MTOON

    missing = [f"{what} on MToon materials (MToon has none)"
               for name, what in NOT_IN_MTOON.items()
               if name != "shading.shade_mix" and (
                   _option(look, name) != _option(settings, name)
                   or (name == "highlight.size" and float(look.highlight.size) > 0.0))]
    if look.shading.shade_mix != "linear":  # the scene's sRGB default is no MToon look's
        missing.append(f"{NOT_IN_MTOON['shading.shade_mix']} on MToon materials (MToon mixes "
                       "in linear light)")
    if values["fitError"] > 0.1:
        missing.append(f"a ramp of {values['fitBands']} tones on MToon materials (MToon holds "
                       "a lit and a shade colour and one gradient)")
    lights = [light for light in settings.lights if light.enabled]
    if len(lights) > 1:
        missing.append("the brightest light's rule on MToon materials (three-vrm's MToon adds "
                       "the lights)")
    if any(light.kind == "point" for light in lights):
        missing.append("a point light's hard radius on MToon materials (three.js fades it "
                       "toward its distance)")
    if float(getattr(look.shading, "ambient", 0.0)) > 0.0:
        missing.append("ambient light on MToon materials")
    return missing


def _option(look: Settings, name: str) -> Any:
    section, key = name.split(".")
    return getattr(getattr(look, section), key)


def _not_carried(settings: Settings, look: Settings, material: Material,
                 mtoon: dict[str, Any] | None = None, maps: Any = ()) -> list[str]:
    """What of one material's look (and the scene's) the page does not draw (``mtoon``: its
    values, where three-vrm's MToonMaterial draws it; ``maps``: the map slots it binds)."""
    shading, missing = look.shading, []
    if mtoon is not None:
        missing += _mtoon_not_carried(settings, look, mtoon)
    elif material.file_look is not None:
        missing.append("three-vrm's MToon material (npm install "
                       "@pixiv/three-vrm-materials-mtoon beside three): MToon looks are drawn "
                       "by celviewer's shader, with the MToon terms named here left out")
    if settings.shadows.enabled and any(light.shadow for light in settings.lights):
        missing.append("cast shadows")
    if shading.lighting == "vertex":
        missing.append("per-vertex lighting (the page lights per pixel)")
    if outline_drawn(look) and (look.outline.method != "silhouette"
                                or look.outline.width_mode != "pixels") \
            and not (mtoon is not None and mtoon_outlined(look)):
        missing.append(f"the {look.outline.method} outline (the page draws the silhouette)")
    for kind in LINE_TYPES:
        if getattr(look.lines, kind) and not (kind == "boundary"
                                              and silhouette_draws_boundary(look)):
            missing.append(f"{kind} lines")
    if shading.shade_texture or shading.shift_texture:
        missing.append("MToon's shade and shading shift textures")
    if "matcap" in maps and mtoon is not None and abs(float(settings.camera.elevation)) > 1e-6:
        missing.append("the matcap's frame on MToon materials (three-vrm keeps it level with "
                       "the view, the specification and celviewer with the world's horizon: "
                       "they part where the camera looks up or down)")
    if look.rim.matcap and "matcap" not in maps:
        missing.append("the matcap")
    left = set(material.maps) - set(maps) - ({"shade"} if mtoon is not None else set())
    if left:
        missing.append(f"the material's {', '.join(sorted(left))} maps")
    if int(settings.smoothing.normals) > 0:
        missing.append("normal smoothing")
    uv = look.uv_animation
    if any((uv.scroll_x, uv.scroll_y, uv.rotation)):
        missing.append("UV animation")
    return missing


def looks(settings: Settings, mesh: RenderMesh, texture_names: dict[int, str],
          mtoon: bool = False, maps: list[dict[str, np.ndarray]] | None = None
          ) -> tuple[list[dict[str, Any]], bool, list[str]]:
    """Each material's description in the mesh's order, whether any reads the mesh's
    colours, and what the page does not reproduce (each said once). With ``mtoon``, a
    material with an MToon look carries its MToon values (three-vrm's material draws it);
    ``maps``: each material's ``page_maps`` (their images named in ``texture_names``)."""
    materials, missing = [], []
    for index, (material, first, count) in enumerate(mesh.source.spans()):
        look = material_look(settings, material.name)
        image = material.texture if mesh.source.materials else mesh.texture
        texture = texture_names.get(id(image)) if image is not None else None
        carried = {slot: texture_names[id(array)]
                   for slot, array in (maps[index] if maps else {}).items()}
        entry = _material(settings, look, material, mesh, first, count, texture, index,
                          carried)
        entry["mtoon"] = mtoon_values(settings, material) \
            if mtoon and material.file_look is not None else None
        if entry["mtoon"] is not None:
            if mtoon_outlined(look):  # three-vrm's MToon outline draws it, as celviewer's
                entry["outline"] = None
            shade = material.maps.get("shade")
            entry["mtoon"]["shadeMap"] = texture_names.get(id(shade)) \
                if shade is not None else None
            entry["mtoon"]["matcapMap"] = carried.get("matcap")
        materials.append(entry)
        missing += _not_carried(settings, look, material, entry["mtoon"], carried)
    uses_colors = any(item["vertexColors"] for item in materials)
    return materials, uses_colors, list(dict.fromkeys(missing))


def programs(materials: list[dict[str, Any]]) -> list[dict[str, str]]:
    """Each distinct mesh program of the materials once (their ``variant`` becomes the
    ``program``'s index): the page's shader text, made from celviewer's GLSL."""
    variants: list[Any] = []
    for item in materials:
        variant = item.pop("variant")
        if variant not in variants:
            variants.append(variant)
        item["program"] = variants.index(variant)
    return [page_program(variant) for variant in variants]


def _aspect(settings: Settings) -> float:
    width, height = settings.export.size
    return float(width) / float(height)
