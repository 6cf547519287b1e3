"""``celviewer export --to blender``: a Python script that builds the look in Blender.

The script is self-contained: a header that says how to run it and what could not be
carried over, the program of ``export/blender_side.py`` and ``blender_scene.py`` (their
sources, copied), and ``SCENE``,
the scene as celviewer draws it: the prepared mesh (normalised into the unit sphere, its
split normals, uvs and colours), the textures' pixels, each material's resolved look, the
lights, the camera and the outline. Blender is Z up where celviewer is Y up: every position
and direction is turned by +90 degrees about X on the way (``to_blender``).
"""

from __future__ import annotations

import base64
import inspect
import json
import math
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from celviewer.core.errors import CelviewerError
from celviewer.core.files import atomic_write_bytes
from celviewer.core.meshdata import Material, RenderMesh
from celviewer.core.render.camera import camera_matrices
from celviewer.core.render.fill_pass import own_color
from celviewer.core.render.material_looks import (
    base_color,
    line_color,
    material_look,
    outline_drawn,
)
from celviewer.core.shading.lights import pack_lights
from celviewer.core.shading.stops import drawn_ramp
from celviewer.export import blender_scene, blender_side
from celviewer.export.scene import export_scene
from celviewer.options import Settings

#: A ColorRamp holds at most this many elements (Blender's MAXCOLORBAND).
MAX_RAMP_ELEMENTS = 32


def to_blender(rows: np.ndarray) -> np.ndarray:
    """celviewer's Y-up (x, y, z) as Blender's Z-up (x, -z, y)."""
    rows = np.asarray(rows, dtype=np.float64)
    return np.stack([rows[..., 0], -rows[..., 2], rows[..., 1]], axis=-1)


def _vector(xyz: Sequence[float] | np.ndarray) -> list[float]:
    return [float(v) for v in to_blender(np.asarray(xyz, dtype=np.float64))]


def _packed(array: np.ndarray, dtype: str) -> str:
    data = np.ascontiguousarray(array, dtype=dtype).tobytes()
    return base64.b64encode(zlib.compress(data, 6)).decode("ascii")


def ramp_stops(look: Settings, problems: list[str], name: str) -> dict[str, Any]:
    """The ColorRamp that draws the bands celviewer draws: one Constant stop at each band's
    first texel edge of the ramp the renderer draws (``drawn_ramp``: stops at full precision,
    or the texels; sampled nearest, so its bands are those texels', whatever the stops'
    interpolation). A ramp of more bands than a ColorRamp holds takes the user's stops with
    their interpolation (Blender's Constant, Linear and Ease are celviewer's rules),
    continuous where celviewer steps by texels."""
    texels = np.asarray(drawn_ramp(look.ramp).texels, dtype=np.float64).reshape(-1, 3)
    n = len(texels)
    starts = [0, *(k for k in range(1, n) if not np.array_equal(texels[k], texels[k - 1]))]
    if len(starts) <= MAX_RAMP_ELEMENTS:
        return {"interpolation": "constant",
                "stops": [[k / n, [float(c) for c in texels[k]]] for k in starts]}
    stops = sorted(look.ramp.stops, key=lambda stop: stop[0])
    if stops and len(stops) <= MAX_RAMP_ELEMENTS:
        problems.append(f"{name}: its {n}-texel ramp has {len(starts)} bands, more than a "
                        f"ColorRamp holds; Blender's ramp runs through its stops continuously")
        return {"interpolation": look.ramp.interpolation,
                "stops": [[float(p), [float(c) for c in colour]] for p, colour in stops]}
    picked = np.linspace(0, n - 1, MAX_RAMP_ELEMENTS).round().astype(int)
    problems.append(f"{name}: its ramp has {len(starts)} bands, more than a ColorRamp holds; "
                    f"Blender's ramp blends {MAX_RAMP_ELEMENTS} of its texels linearly")
    return {"interpolation": "linear",
            "stops": [[(k + 0.5) / n, [float(c) for c in texels[k]]] for k in picked]}


def _not_carried(look: Settings, name: str, material: Material) -> list[str]:
    """What of one material's look the script cannot draw as celviewer does."""
    shading, problems = look.shading, []
    checks = [
        (shading.band_softness > 0, "band softness (Blender's bands are hard)"),
        (shading.shade_texture is not None or "shade" in material.maps, "the shade texture"),
        (shading.shift_texture is not None or "shift" in material.maps,
         "the shading shift texture"),
        (shading.shade_color is not None and shading.shade_mix == "linear",
         "the shade colour's mix in linear light (mixed as display values)"),
        (look.rim.width > 0 and look.rim.style != "band", "the fresnel rim"),
        (look.rim.matcap is not None or "matcap" in material.maps, "the matcap"),
        (look.highlight.size > 0 and look.highlight.softness > 0, "the highlight's softness"),
        (look.rim.width > 0 and look.rim.softness > 0, "the rim's softness"),
        ("normal" in material.maps, "the normal map"),
        ("emissive" in material.maps, "the emissive texture"),
        (material.alpha_mode != "OPAQUE", f"alpha ({material.alpha_mode}); drawn opaque"),
        (any(look.uv_animation.__dict__.values()), "the UV animation"),
        (look.outline.width_mode != "pixels", "MToon's outline width mode"),
        (look.outline.taper > 0 or look.outline.width_by != "constant",
         "the outline's taper and width curve"),
        (any(material.wrap[0] != w for w in material.wrap[1:]),
         "different texture wraps along u and v"),
    ]
    problems += [f"{name}: {what}" for wrong, what in checks if wrong]
    return problems


_EXTENSIONS = {"repeat": "REPEAT", "clamp": "EXTEND", "mirror": "MIRROR"}


def material_description(settings: Settings, render: RenderMesh, material: Material,
                         images: dict[int, int], problems: list[str]) -> dict[str, Any]:
    """One material's resolved look, as ``blender_side.build_fill`` reads it."""
    source = render.source
    look = material_look(settings, material.name)
    name = material.name
    problems += _not_carried(look, name, material)
    texture_array = material.texture
    if texture_array is None and not source.materials:
        texture_array = render.texture
    mode = look.shading.mode
    if mode == "textured" and (texture_array is None or render.uvs is None):
        mode = "cel"
    own = own_color(look, settings)
    vertex_colors = render.colors is not None
    if not source.vertex_colors and (mode == "textured" or own is not None):
        vertex_colors = False
    factor = [float(c) for c in (own or material.color)[:3]]
    texture = None
    if mode == "textured":
        assert texture_array is not None
        albedo = factor
        texture = {"image": images.setdefault(id(texture_array), len(images)),
                   "interpolation": "Closest" if material.filter == "nearest" else "Linear",
                   "extension": _EXTENSIONS.get(material.wrap[0], "REPEAT"),
                   "uv_scale": list(material.uv_scale), "uv_offset": list(material.uv_offset)}
    elif vertex_colors:
        albedo = factor if source.vertex_colors else [1.0, 1.0, 1.0]
    else:
        albedo = [float(c) for c in look.shading.base_color[:3]]
    shading = look.shading
    shade = None
    if shading.shade_color is not None:
        second = shading.second_shade_color
        shade = {"color": [float(c) for c in shading.shade_color[:3]],
                 "multiply": shading.shade_mode == "multiply",
                 "second_color": None if second is None else [float(c) for c in second[:3]],
                 "second_position": float(shading.second_shade_position)}
    highlight = None
    if look.highlight.size > 0:
        colour = look.highlight.color
        highlight = {"size": float(look.highlight.size),
                     "color": [float(c) for c in colour[:3]], "alpha": float(colour[3])}
    rim = None
    if look.rim.width > 0 and look.rim.style == "band":
        colour = look.rim.color
        rim = {"width": float(look.rim.width), "light_mix": float(look.rim.light_mix),
               "color": [float(c) for c in colour[:3]], "alpha": float(colour[3])}
    outline = None
    if outline_drawn(look):
        base = base_color(look, settings, material, source.vertex_colors)
        outline = [float(c) for c in line_color(look, "outline", base)[:3]]
    return {"name": name, "mode": mode, "albedo": albedo, "vertex_colors": vertex_colors,
            "texture": texture, "ramp": ramp_stops(look, problems, name),
            "half_lambert": shading.ramp_domain == "half-lambert", "shade": shade,
            "highlight": highlight, "rim": rim, "ambient": float(shading.ambient),
            "emissive": [float(c) for c in material.emissive], "outline": outline,
            "outline_width": float(look.outline.width)}


def _camera(settings: Settings) -> dict[str, Any]:
    camera = settings.camera
    width, height = settings.export.size
    matrices = camera_matrices(camera, width / height)
    p = matrices.projection
    if camera.projection == "orthographic":
        near, far = (p[2, 3] + 1.0) / p[2, 2], (p[2, 3] - 1.0) / p[2, 2]
    else:
        near, far = p[2, 3] / (p[2, 2] - 1.0), p[2, 3] / (p[2, 2] + 1.0)
    return {"eye": _vector(matrices.eye), "target": _vector(camera.target),
            "fov": float(camera.fov), "projection": camera.projection,
            "half_height": float(camera.distance * math.tan(math.radians(camera.fov) / 2.0)),
            "near": float(near), "far": float(far)}


def _lights(settings: Settings, problems: list[str]) -> tuple[list[dict[str, Any]], bool]:
    packed = pack_lights(settings.lights)
    enabled = [light for light in settings.lights if light.enabled]
    lights = []
    for vector, params, colour, light in zip(packed.vectors, packed.params, packed.colors,
                                             enabled, strict=False):
        lights.append({"kind": "directional" if vector[3] == 0.0 else "positional",
                       "vector": _vector(vector[:3]), "radius": float(params[0]),
                       "color": [float(c) for c in colour],
                       "color_unscaled": [float(c) for c in light.color]})
    if settings.shadows.enabled:
        problems.append("cast shadows")
    return lights, packed.tinted


def _world_per_pixel(settings: Settings) -> float:
    """World units a pixel at the camera's target, counting the lines' reference height."""
    camera, height = settings.camera, settings.export.size[1]
    reference = float(settings.lines.reference_height)
    scale = height / reference if reference > 0 else 1.0
    # the orthographic view's height is the perspective one's at the target
    span = 2.0 * camera.distance * math.tan(math.radians(camera.fov) / 2.0)
    return scale * span / height


def _hull(settings: Settings, materials: list[dict[str, Any]],
          problems: list[str]) -> dict[str, Any] | None:
    """The Solidify modifier's thickness for the hull method: the outline's pixels at the
    camera's target distance (celviewer's hull keeps its width in pixels everywhere), or
    world units."""
    widths = [m["outline_width"] for m in materials if m["outline"] is not None]
    outline = settings.outline
    if not widths or outline.method != "hull":
        return None
    if len(set(widths)) > 1:
        problems.append("outline widths that differ by material: the widest is used")
    if outline.hull_units == "world":
        return {"thickness": float(outline.hull_world_width)}
    problems.append("the outline's width in pixels: the hull is that wide at the camera's "
                    "target, wider nearer the camera and narrower farther away")
    return {"thickness": float(max(widths) * _world_per_pixel(settings))}


def has_open_edges(faces: np.ndarray) -> bool:
    """Whether an edge of these (welded) triangles belongs to one of them only."""
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]),
                    axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.any(counts == 1))


LineStyle = tuple[tuple[float, ...], float, float]


def _line_styles(settings: Settings, look: Settings, material: Material,
                 vertex_colors: bool) -> dict[str, LineStyle]:
    """The lines one material draws, by kind: (colour, width in pixels, crease angle)."""
    base = base_color(look, settings, material, vertex_colors)
    styles: dict[str, LineStyle] = {}
    if outline_drawn(look) and settings.outline.method != "hull":
        styles["silhouette"] = (tuple(line_color(look, "outline", base)[:3]),
                                float(look.outline.width), 0.0)
    for kind in ("crease", "material", "intersection"):
        if getattr(look.lines, kind):
            width = getattr(look.lines, f"{kind}_width")
            styles[kind] = (tuple(line_color(look, kind, base)[:3]),
                            float(look.outline.width if width is None else width),
                            float(look.lines.crease_angle))
    return styles


def _restyles(kind_index: int, first: LineStyle,
              signatures: list[tuple[LineStyle | None, ...]]) -> list[dict[str, Any]]:
    """Where a kind's strokes take another style than ``first`` (more than two styles): per
    style (its vertex group, by number), its colour and its width as a factor of the
    first's (0: the style draws none of the kind)."""
    restyles = []
    for number, signature in enumerate(signatures):
        style = signature[kind_index]
        if style == first:
            continue
        colour = [float(c) for c in (style or first)[0]]
        factor = 0.0 if style is None else style[1] / max(first[1], 1e-6)
        restyles.append({"group": f"celviewer style {number}", "color": colour,
                         "factor": float(factor)})
    return restyles


def _lines(settings: Settings, render: RenderMesh, open_edges: bool,
           problems: list[str]) -> tuple[list[dict[str, Any]], set[int], list[int] | None]:
    """The Line Art modifiers (the silhouette, unless the outline is a hull, and each line
    type a material draws), the materials (by number) whose faces are marked and, for more
    than two styles, each material's style (by number). Materials in two line styles are
    told apart by face marks (Line Art filters its lines by them): the second style's
    materials are marked, each kind drawn by a modifier for the marked faces' edges and one
    for the rest's. Line Art has no filter for a third: with more styles each kind is drawn
    by one modifier in the first style that has it, and each other style's faces' vertices
    are a vertex group that Line Art carries onto the strokes, which a Tint and a Thickness
    modifier give that style's colour and width."""
    source = render.source
    per_material = [_line_styles(settings, material_look(settings, material.name), material,
                                 source.vertex_colors) for material, _, _ in source.spans()]
    kinds = list(dict.fromkeys(kind for styles in per_material for kind in styles))
    signatures = list(dict.fromkeys(tuple(styles.get(kind) for kind in kinds)
                                    for styles in per_material))
    marked: set[int] = set()
    groups: list[tuple[str, list[dict[str, LineStyle]]]] = [("all", per_material)]
    if len(signatures) == 2:
        marked = {number for number, styles in enumerate(per_material)
                  if tuple(styles.get(kind) for kind in kinds) == signatures[1]}
        groups = [("unmarked", [per_material[n] for n in range(len(per_material))
                                if n not in marked]),
                  ("marked", [per_material[n] for n in sorted(marked)])]
    styles_by_material = None
    if len(signatures) > 2:
        styles_by_material = [signatures.index(tuple(styles.get(kind) for kind in kinds))
                              for styles in per_material]
        problems.append("lines in more than two styles by material: where two materials' "
                        "styles meet, the strokes change style at the vertices they share, "
                        "and each kind keeps the first style's crease angle")
    lines = []
    for index, kind in enumerate(kinds):
        drawn = [(faces, next((s[kind] for s in styles if kind in s), None))
                 for faces, styles in groups]
        if len(drawn) == 2 and drawn[0][1] == drawn[1][1]:
            drawn = [("all", drawn[0][1])]  # one style: one modifier
        for faces, style in drawn:
            if style is None:
                continue
            colour, width, angle = style
            line = {"kind": kind, "faces": faces, "color": [float(c) for c in colour],
                    "width": width * _world_per_pixel(settings), "crease_angle": angle}
            if styles_by_material is not None:
                line["restyles"] = _restyles(index, style, signatures)
            lines.append(line)
    if lines:
        problems.append("line widths in pixels: Line Art's strokes are that wide at the "
                        "camera's target")
    if "silhouette" in kinds:
        if settings.outline.method != "silhouette":
            problems.append(f"the {settings.outline.method} outline: drawn as Line Art's "
                            "silhouette (contour) lines")
        problems.append("the silhouette's place: Line Art centres its strokes on it, "
                        "celviewer draws them just outside it")
    return lines, marked, styles_by_material


def _boundary(settings: Settings, render: RenderMesh,
              open_edges: bool) -> dict[str, Any] | None:
    """The boundary lines (open edges), each material's colour and width in pixels (None:
    it draws none), or None where no material draws one. Line Art has no edge type for
    open edges (it draws them as contour), so Freestyle draws these: its border edges, the
    colour and width read from the material of the edge's face."""
    if not open_edges:
        return None
    source = render.source
    styles: list[dict[str, Any] | None] = []
    for material, _, _ in source.spans():
        look = material_look(settings, material.name)
        width = look.lines.boundary_width
        width = float(look.outline.width if width is None else width)
        if not look.lines.boundary or width <= 0.0:
            styles.append(None)
            continue
        base = base_color(look, settings, material, source.vertex_colors)
        styles.append({"color": [float(c) for c in line_color(look, "boundary", base)[:3]],
                       "width": width})
    return {"materials": styles} if any(styles) else None


def scene_description(settings: Settings, render: RenderMesh,
                      problems: list[str]) -> dict[str, Any]:
    """Everything the Blender side builds, as plain data."""
    source = render.source
    images: dict[int, int] = {}
    arrays: dict[int, np.ndarray] = {}
    materials, material_index = [], np.zeros(len(render.faces), dtype=np.int32)
    for number, (material, first, count) in enumerate(source.spans()):
        described = material_description(settings, render, material, images, problems)
        materials.append(described)
        material_index[first:first + count] = number
        if material.texture is not None:
            arrays[id(material.texture)] = material.texture
    if render.texture is not None:
        arrays.setdefault(id(render.texture), render.texture)
    image_list: list[dict[str, Any]] = [{}] * len(images)
    for key, index in images.items():
        pixels = np.asarray(arrays[key], dtype=np.uint8)
        image_list[index] = {"name": f"celviewer texture {index + 1}",
                             "size": [int(pixels.shape[1]), int(pixels.shape[0])],
                             "pixels": _packed(pixels, "u1")}
    # Blender's vertices are welded by position, each corner keeping its normal, uv and
    # colour: an edge then joins its faces across uv seams and split normals, so Line Art
    # sees no open edge there and the Solidify hull no crack
    welded, weld = np.unique(np.asarray(render.positions, dtype=np.float32), axis=0,
                             return_inverse=True)
    welded_faces = weld.ravel()[np.asarray(render.faces, dtype=np.int64)]
    # a face whose corners weld into one another is no face to Blender (it crashes on one)
    kept = ((welded_faces[:, 0] != welded_faces[:, 1]) & (welded_faces[:, 1] != welded_faces[:, 2])
            & (welded_faces[:, 2] != welded_faces[:, 0]))
    welded_faces, material_index = welded_faces[kept], material_index[kept]
    corners = np.asarray(render.faces, dtype=np.int64)[kept].ravel()
    mesh: dict[str, Any] = {
        "name": Path(source.name).stem or "mesh",
        "positions": _packed(to_blender(welded), "<f4"),
        "faces": _packed(welded_faces, "<i4"),
        "corner_normals": _packed(to_blender(render.normals[corners]), "<f4"),
        "material_index": _packed(material_index, "<i4"),
        "corner_uvs": None if render.uvs is None else _packed(render.uvs[corners], "<f4"),
        "corner_colors": None}
    if render.colors is not None:
        colours = np.asarray(render.colors, dtype=np.float32)
        if colours.shape[1] == 3:
            colours = np.concatenate([colours, np.ones((len(colours), 1), np.float32)], axis=1)
        mesh["corner_colors"] = _packed(colours[corners], "<f4")
    if settings.smoothing.normals > 0:
        problems.append("normal smoothing")
    if settings.shading.lighting == "vertex":
        problems.append("per-vertex lighting: Blender lights every pixel")
    combine = settings.shading.combine
    if combine in ("merged", "key"):
        problems.append(f"the {combine} light combination: the lights combine by max")
    lights, tinted = _lights(settings, problems)
    open_edges = has_open_edges(welded_faces)
    lines, marked, styles_by_material = _lines(settings, render, open_edges, problems)
    mesh["face_marks"] = _packed(np.isin(material_index, sorted(marked)), "u1") \
        if marked else None
    boundary = _boundary(settings, render, open_edges)
    if boundary is not None and any(line["kind"] == "silhouette" for line in lines):
        problems.append("open edges: Line Art draws them as silhouette (contour) lines too, "
                        "under the boundary lines Freestyle draws there")
    mesh["style_groups"] = None
    if styles_by_material is not None:  # each style's faces' (welded) vertices
        face_style = np.asarray(styles_by_material, dtype=np.int64)[material_index]
        mesh["style_groups"] = [
            _packed(np.unique(welded_faces[face_style == number]).astype(np.int32), "<i4")
            for number in range(max(styles_by_material) + 1)]
    view = settings.view
    return {"name": f"celviewer {source.name}", "mesh": mesh, "images": image_list,
            "materials": materials, "lights": lights, "tinted": tinted,
            "combine": "sum" if combine == "sum" else "max",
            "camera": _camera(settings), "size": list(settings.export.size),
            "background": [float(c) for c in view.background[:3]],
            "transparent": bool(view.transparent), "hull": _hull(settings, materials, problems),
            "lines": lines, "boundary": boundary}


def script_text(settings: Settings, render: RenderMesh, problems: list[str]) -> str:
    """The whole script: header, Blender-side program, scene."""
    scene = scene_description(settings, render, problems)
    carried = "\n".join(f"  - {p}" for p in dict.fromkeys(problems)) or "  (nothing)"
    program = blender_program()
    header = (
        f'"""celviewer look for Blender: {render.source.name}, {len(scene["materials"])} '
        f"material(s), written by celviewer export --to blender.\n\n"
        "Run it with Blender or with the bpy module:\n"
        "  blender --background --python THIS.py -- --render shot.png\n"
        "  blender --python THIS.py                      (builds the scene to look at)\n"
        "  python THIS.py -- --save scene.blend          (with pip's bpy)\n\n"
        "Each material computes celviewer's cel shading in its nodes, from the exported lights:\n"
        "moving or turning a light, or changing a point light's Custom Distance (its radius),\n"
        "moves the bands (drivers of simple expressions, which run with Python auto-run off).\n"
        "The lights' colours, and lights added in Blender, are not read. The view transform\n"
        "is Standard so the tones come out as celviewer draws them.\n\n"
        f"Not carried over:\n{carried}\n"
        '"""\n\n')
    footer = (f"\n\nSCENE: dict[str, Any] = json.loads({json.dumps(json.dumps(scene))})\n\n"
              'if __name__ == "__main__":\n    main(SCENE)\n')
    future = "from __future__ import annotations\n"
    return header + program.replace(future, future + "import json\n", 1) + footer


def blender_program() -> str:
    """The Blender side's two modules as one program: their sources after their future
    imports, without their imports of celviewer (the script holds what they import)."""
    parts = []
    for module in (blender_side, blender_scene):
        source = inspect.getsource(module)
        parts.append("\n".join(line for line in source[source.index("from __future__"):]
                               .splitlines() if not line.startswith("from celviewer.")))
    first, *rest = parts
    future = "from __future__ import annotations\n"
    return future + "\n\n".join(part.replace(future, "", 1) for part in [first, *rest])


def write_blender(request: Any) -> list[str]:
    """The ``blender`` target's writer: the script, atomically; its warnings."""
    settings, render = export_scene(request)
    problems: list[str] = []
    text = script_text(settings, render, problems)
    try:
        atomic_write_bytes(request.output, text.encode("utf-8"), overwrite=request.force)
    except FileExistsError:
        raise CelviewerError(request.output.name, "already exists; give --force to overwrite it") \
            from None
    return [f"{request.output.name}: not carried over to Blender: {p}"
            for p in dict.fromkeys(problems)]
