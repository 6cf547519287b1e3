"""The Blender side of ``celviewer export --to blender``, its scene: the mesh, its images,
the camera, the lights, the lines (Line Art or the inverted hull), EEVEE's settings and the
script's ``main``. Like ``blender_side`` (the materials' node trees) it runs inside Blender or
the ``bpy`` module only; the exported script holds both programs, this one after that one (so
the import of ``blender_side`` below is celviewer's alone: ``blender.script_text`` drops it).
"""

from __future__ import annotations

import base64
import math
import sys
import zlib
from typing import Any

from celviewer.export.blender_side import build_fill, build_hull_material, srgb_to_linear


def _array(text: str, dtype: str, width: int) -> Any:
    import numpy as np

    return np.frombuffer(zlib.decompress(base64.b64decode(text)), dtype=dtype).reshape(-1, width)


#: celviewer's line types as Line Art's edge types.
_LINE_ART_TYPES = {"silhouette": "use_contour", "crease": "use_crease",
                   "material": "use_material", "intersection": "use_intersection"}


def build_line_art(scene: dict[str, Any], target: Any, source: Any) -> None:
    """Each line type as a Line Art modifier of one Grease Pencil object: its edges of
    ``source``, its colour (a Grease Pencil material, unlit) and its width."""
    import bpy

    pencil = bpy.data.grease_pencils.new("celviewer lines")
    obj = bpy.data.objects.new("celviewer lines", pencil)
    target.collection.objects.link(obj)
    for line in scene["lines"]:
        layer = pencil.layers.new(f"{line['kind']} ({line['faces']} faces)")
        layer.use_lights = False  # celviewer's lines are flat colour
        layer.frames.new(target.frame_current)
        ink = bpy.data.materials.new(f"celviewer {line['kind']} lines")
        bpy.data.materials.create_gpencil_data(ink)
        ink.grease_pencil.color = (*(srgb_to_linear(c) for c in line["color"]), 1.0)
        pencil.materials.append(ink)
        modifier = obj.modifiers.new(f"celviewer {line['kind']}", "LINEART")
        modifier.source_type = "OBJECT"
        modifier.source_object = source
        modifier.target_layer = layer.name
        modifier.target_material = ink
        for kind, switch in _LINE_ART_TYPES.items():
            setattr(modifier, switch, kind == line["kind"])
        if line.get("restyles"):
            _restyle(obj, modifier, ink, line["restyles"])
        modifier.use_loose = modifier.use_edge_mark = modifier.use_light_contour = False
        modifier.use_shadow = False
        if line["faces"] != "all":
            # Line Art's face mark filter: with "boundaries" it keeps the edges with a marked
            # face on either side, inverted without it those with none (the two other
            # combinations keep nothing or everything)
            modifier.use_face_mark = True
            modifier.use_face_mark_boundaries = line["faces"] == "marked"
            modifier.use_face_mark_invert = line["faces"] == "unmarked"
            modifier.use_face_mark_keep_contour = False
        if line["kind"] == "crease":
            # Line Art's threshold is the angle between the faces (180: flat); celviewer's
            # crease angle is how far their normals turn
            modifier.crease_threshold = math.pi - math.radians(line["crease_angle"])
            modifier.use_crease_on_smooth = True
            modifier.use_crease_on_sharp = True
        # a stroke's radius in world units; measured, a radius r draws r / (world units a
        # pixel) pixels wide at that depth
        modifier.radius = line["width"]


#: Freestyle's edge types, all off but the border (open edges) for the boundary lines.
_FREESTYLE_TYPES = ("silhouette", "border", "crease", "ridge_valley", "suggestive_contour",
                    "material_boundary", "contour", "external_contour", "edge_mark")


def build_boundary(boundary: dict[str, Any], target: Any, materials: list[Any]) -> None:
    """The boundary lines as one Freestyle line set of the visible border edges, in pixels:
    its colour and width come from the material of each edge's face (Freestyle's Material
    modifiers read its line colour, and the width as the colour's alpha times the widest),
    so every material keeps its own. The other materials (``materials`` past the styles:
    the hull's) get alpha 0: no width, no line."""
    import bpy

    styles = boundary["materials"]
    widest = max(style["width"] for style in styles if style is not None)
    target.render.use_freestyle = True
    target.render.line_thickness_mode = "ABSOLUTE"  # pixels, as celviewer's widths
    layer = target.view_layers[0]
    layer.use_freestyle = True
    settings = layer.freestyle_settings
    settings.mode = "EDITOR"
    for old in list(settings.linesets):
        settings.linesets.remove(old)
    lineset = settings.linesets.new("celviewer boundary")
    lineset.select_by_visibility = True
    lineset.visibility = "VISIBLE"
    lineset.select_by_edge_types = True
    lineset.select_by_face_marks = False
    lineset.select_by_collection = False
    for kind in _FREESTYLE_TYPES:
        setattr(lineset, f"select_{kind}", kind == "border")
    style = lineset.linestyle or bpy.data.linestyles.new("celviewer boundary")
    lineset.linestyle = style
    style.thickness = widest
    style.thickness_position = "CENTER"
    style.color = (0.0, 0.0, 0.0)
    colour = style.color_modifiers.new("celviewer material colour", "MATERIAL")
    colour.material_attribute = "LINE"
    colour.blend, colour.influence = "MIX", 1.0
    width = style.thickness_modifiers.new("celviewer material width", "MATERIAL")
    width.material_attribute = "LINE_A"
    width.blend, width.influence = "MULTIPLY", 1.0
    width.mapping = "LINEAR"
    width.value_min, width.value_max = 0.0, 1.0
    for number, material in enumerate(materials):
        entry = styles[number] if number < len(styles) else None
        material.line_color = (0.0, 0.0, 0.0, 0.0) if entry is None else (
            *(srgb_to_linear(c) for c in entry["color"]), entry["width"] / widest)


def _restyle(obj: Any, modifier: Any, ink: Any, restyles: list[dict[str, Any]]) -> None:
    """More line styles than face marks tell apart: Line Art carries the source's vertex
    groups ("celviewer style N") onto its strokes' points, and per other style a Tint and a
    Thickness modifier, for this modifier's strokes (its ink) in that group, give them that
    style's colour and width (a factor of this modifier's; 0: none)."""
    modifier.source_vertex_group = "celviewer style"
    modifier.use_output_vertex_group_match_by_name = True
    for restyle in restyles:
        group = restyle["group"]
        if group not in obj.vertex_groups:
            obj.vertex_groups.new(name=group)
        tint = obj.modifiers.new(f"{modifier.name} {group} colour", "GREASE_PENCIL_TINT")
        tint.material_filter = ink
        tint.vertex_group_name = group
        tint.color_mode, tint.tint_mode = "STROKE", "UNIFORM"
        tint.color = tuple(srgb_to_linear(c) for c in restyle["color"])
        tint.factor, tint.use_weight_as_factor = 1.0, True
        width = obj.modifiers.new(f"{modifier.name} {group} width", "GREASE_PENCIL_THICKNESS")
        width.material_filter = ink
        width.vertex_group_name = group
        width.thickness_factor, width.use_weight_factor = restyle["factor"], False


def build_images(scene: dict[str, Any]) -> list[Any]:
    import bpy
    import numpy as np

    images = []
    for entry in scene["images"]:
        width, height = entry["size"]
        pixels = _array(entry["pixels"], "u1", 4).reshape(height, width, 4)
        image = bpy.data.images.new(entry["name"], width, height, alpha=True)
        # celviewer samples the file's bytes as they are: no colour space conversion
        image.colorspace_settings.name = "Non-Color"
        flipped = np.ascontiguousarray(pixels[::-1], dtype=np.float32) / 255.0
        image.pixels.foreach_set(flipped.ravel())
        image.pack()
        images.append(image)
    return images


def build_mesh(scene: dict[str, Any]) -> Any:
    import bpy
    import numpy as np

    data = scene["mesh"]
    positions = _array(data["positions"], "<f4", 3)
    faces = _array(data["faces"], "<i4", 3)
    normals = _array(data["corner_normals"], "<f4", 3)
    material_index = _array(data["material_index"], "<i4", 1).ravel()
    mesh = bpy.data.meshes.new(data["name"])
    mesh.vertices.add(len(positions))
    mesh.vertices.foreach_set("co", positions.ravel())
    mesh.loops.add(faces.size)
    mesh.loops.foreach_set("vertex_index", faces.ravel())
    mesh.polygons.add(len(faces))
    mesh.polygons.foreach_set("loop_start", np.arange(0, faces.size, 3, dtype=np.int32))
    mesh.polygons.foreach_set("material_index", material_index)
    mesh.polygons.foreach_set("use_smooth", np.ones(len(faces), dtype=bool))
    mesh.update()
    # celviewer's normals, corner by corner (split where it splits them)
    mesh.normals_split_custom_set(normals.tolist())
    if data.get("corner_uvs") is not None:
        layer = mesh.uv_layers.new(name="UVMap")
        layer.data.foreach_set("uv", _array(data["corner_uvs"], "<f4", 2).ravel())
    if data.get("face_marks") is not None:  # the faces of the second line style (Line Art)
        marks = mesh.attributes.new("freestyle_face", "BOOLEAN", "FACE")
        marks.data.foreach_set("value", _array(data["face_marks"], "u1", 1).ravel().astype(bool))
    if data.get("corner_colors") is not None:
        attribute = mesh.color_attributes.new("celviewer colors", "FLOAT_COLOR", "CORNER")
        attribute.data.foreach_set("color", _array(data["corner_colors"], "<f4", 4).ravel())
    return mesh


def _look_at(eye: Any, target: Any) -> Any:
    from mathutils import Matrix, Vector

    forward = (Vector(target) - Vector(eye)).normalized()
    up = Vector((0.0, 0.0, 1.0))
    right = forward.cross(up)
    if right.length < 1e-9:
        right = Vector((1.0, 0.0, 0.0))
    right.normalize()
    true_up = right.cross(forward)
    rotation = Matrix((right, true_up, -forward)).transposed().to_4x4()
    return Matrix.Translation(Vector(eye)) @ rotation


def build_camera(scene: dict[str, Any]) -> Any:
    import bpy

    view = scene["camera"]
    data = bpy.data.cameras.new("celviewer camera")
    data.sensor_fit = "VERTICAL"
    if view["projection"] == "orthographic":
        data.type = "ORTHO"
        data.ortho_scale = 2.0 * view["half_height"]
    else:
        data.angle_y = math.radians(view["fov"])
    data.clip_start, data.clip_end = view["near"], view["far"]
    camera = bpy.data.objects.new("celviewer camera", data)
    camera.matrix_world = _look_at(view["eye"], view["target"])
    return camera


def build_lights(scene: dict[str, Any], collection: Any) -> list[Any]:
    """The lights as Blender objects, where an artist expects them. The materials do not
    take Blender's lighting (celviewer's is not Blender's) but read each light's direction,
    position and radius (a point light's Custom Distance) through drivers."""
    import bpy
    from mathutils import Vector

    objects = []
    for number, light in enumerate(scene["lights"]):
        name = f"celviewer light {number + 1}"
        if light["kind"] == "directional":
            data = bpy.data.lights.new(name, "SUN")
            obj = bpy.data.objects.new(name, data)
            obj.rotation_mode = "QUATERNION"
            # a sun shines along its -Z: point -Z away from the vector toward the light
            obj.rotation_quaternion = Vector(light["vector"]).to_track_quat("Z", "Y")
            obj.location = Vector(light["vector"]) * 3.0
        else:
            data = bpy.data.lights.new(name, "POINT")
            data.use_custom_distance = True
            data.cutoff_distance = light["radius"]
            obj = bpy.data.objects.new(name, data)
            obj.location = light["vector"]
        data.color = light["color_unscaled"]
        collection.objects.link(obj)
        objects.append(obj)
    return objects


def build_render_settings(scene: dict[str, Any], target: Any) -> None:
    import bpy

    render = target.render
    render.engine = "BLENDER_EEVEE"
    render.resolution_x, render.resolution_y = scene["size"]
    render.resolution_percentage = 100
    render.film_transparent = scene["transparent"]
    render.dither_intensity = 0.0  # noise on every pixel otherwise
    # Grease Pencil's own anti-aliasing blurs the lines beyond EEVEE's samples' (celviewer's
    # lines are hard edged)
    target.grease_pencil_settings.antialias_threshold = 0.0
    target.view_settings.view_transform = "Standard"
    target.view_settings.look = "None"
    target.view_settings.exposure = 0.0
    target.view_settings.gamma = 1.0
    target.display_settings.display_device = "sRGB"
    target.eevee.taa_render_samples = 16
    world = bpy.data.worlds.new("celviewer background")
    tree = world.node_tree
    background = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeBackground"), None) \
        if tree is not None else None
    if background is None:
        world.use_nodes = True
        tree = world.node_tree
        background = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBackground")
    background.inputs["Color"].default_value = (
        *(srgb_to_linear(c) for c in scene["background"][:3]), 1.0)
    background.inputs["Strength"].default_value = 1.0
    target.world = world


def build(scene: dict[str, Any]) -> Any:
    """Build the scene into a new Blender scene and make it the current one."""
    import bpy

    target = bpy.data.scenes.new(scene["name"])
    if bpy.context.window is not None:
        bpy.context.window.scene = target
    images = build_images(scene)
    mesh = build_mesh(scene)
    obj = bpy.data.objects.new(scene["mesh"]["name"], mesh)
    target.collection.objects.link(obj)
    for number, packed in enumerate(scene["mesh"].get("style_groups") or []):
        group = obj.vertex_groups.new(name=f"celviewer style {number}")
        group.add(_array(packed, "<i4", 1).ravel().tolist(), 1.0, "REPLACE")
    lights = build_lights(scene, target.collection)
    for look in scene["materials"]:
        material = bpy.data.materials.new(look["name"])
        _ensure_tree(material)
        build_fill(material, scene, look, images, lights)
        mesh.materials.append(material)
    hull = scene["hull"]
    if hull is not None:
        for look in scene["materials"]:
            material = bpy.data.materials.new(f"{look['name']} outline")
            _ensure_tree(material)
            build_hull_material(material, look["outline"])
            mesh.materials.append(material)
        solidify = obj.modifiers.new("celviewer outline", "SOLIDIFY")
        solidify.thickness = hull["thickness"]
        solidify.offset = 1.0  # outward, beyond the surface
        solidify.use_flip_normals = True
        solidify.use_rim = False
        solidify.material_offset = len(scene["materials"])
    camera = build_camera(scene)
    target.collection.objects.link(camera)
    target.camera = camera
    if scene["lines"]:
        build_line_art(scene, target, obj)
    if scene.get("boundary"):
        build_boundary(scene["boundary"], target, list(mesh.materials))
    build_render_settings(scene, target)
    return target


def _ensure_tree(material: Any) -> None:
    if material.node_tree is None:
        material.use_nodes = True


def main(scene: dict[str, Any]) -> None:
    """Build the scene; after ``--`` on the command line, ``--samples N`` sets EEVEE's
    samples, ``--render FILE.png`` renders a still and ``--save FILE.blend`` saves."""
    import bpy

    target = build(scene)
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    for flag, value in zip(argv[::2], argv[1::2], strict=False):
        if flag == "--samples":
            target.eevee.taa_render_samples = int(value)
        elif flag == "--save":
            bpy.ops.wm.save_as_mainfile(filepath=value)
        elif flag == "--render":
            target.render.filepath = value
            bpy.ops.render.render(write_still=True, scene=target.name)
        else:
            raise SystemExit(f"unknown option {flag}: --samples N, --render FILE.png and "
                             "--save FILE.blend are known")
