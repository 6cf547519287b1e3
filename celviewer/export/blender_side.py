"""The Blender side of ``celviewer export --to blender``: the program every exported script
carries after its ``SCENE`` description (``export/blender.py`` writes both). It runs inside
Blender or the ``bpy`` module, never in celviewer, so it imports nothing of celviewer's and
only the standard library, ``bpy`` and the numpy that Blender ships.

Every material computes celviewer's shading in nodes, not through Blender's lights: each
light's N.L from its direction or position (a positional light's radius is a hard cutoff),
the lights combined by celviewer's rule, a ColorRamp with the bands celviewer draws, then the
base colour or texture, the shade colour, highlight and rim. All of that is arithmetic on
display (sRGB-encoded) values, as celviewer's shader does; one node group turns the result
into linear light for an Emission shader, and the Standard view transform turns it back, so
a colour of 32/255 comes out as 32/255.
"""

from __future__ import annotations

import base64
import math
import sys
import zlib
from typing import Any


def _array(text: str, dtype: str, width: int) -> Any:
    import numpy as np

    return np.frombuffer(zlib.decompress(base64.b64decode(text)), dtype=dtype).reshape(-1, width)


class Nodes:
    """A material's node tree with small helpers that create and link nodes in one call."""

    def __init__(self, tree: Any) -> None:
        self.tree = tree
        self.column = 0

    def node(self, kind: str, **settings: Any) -> Any:
        node = self.tree.nodes.new(kind)
        for name, value in settings.items():
            setattr(node, name, value)
        self.column += 1
        node.location = (180.0 * (self.column % 12), -160.0 * (self.column // 12))
        return node

    def link(self, output: Any, node: Any, socket: int | str) -> None:
        self.tree.links.new(output, node.inputs[socket])

    def feed(self, node: Any, socket: int | str, value: Any) -> None:
        """Link ``value`` into the socket if it is a node's output, else set it."""
        if hasattr(value, "links"):
            self.link(value, node, socket)
        else:
            node.inputs[socket].default_value = value

    def math(self, operation: str, a: Any, b: Any = 0.0, clamp: bool = False) -> Any:
        node = self.node("ShaderNodeMath", operation=operation, use_clamp=clamp)
        self.feed(node, 0, a)
        self.feed(node, 1, b)
        return node.outputs[0]

    def vector(self, operation: str, a: Any, b: Any = (0.0, 0.0, 0.0),
               c: Any = (0.0, 0.0, 0.0)) -> Any:
        node = self.node("ShaderNodeVectorMath", operation=operation)
        self.feed(node, 0, a)
        self.feed(node, 1, b)
        if operation == "MULTIPLY_ADD":
            self.feed(node, 2, c)
        return node.outputs["Value" if operation in ("DOT_PRODUCT", "LENGTH") else "Vector"]

    def scale(self, xyz: Any, factor: Any) -> Any:
        node = self.node("ShaderNodeVectorMath", operation="SCALE")
        self.feed(node, 0, xyz)
        self.feed(node, "Scale", factor)
        return node.outputs["Vector"]

    def constant(self, xyz: Any) -> Any:
        node = self.node("ShaderNodeCombineXYZ")
        for i in range(3):
            node.inputs[i].default_value = float(xyz[i])
        return node.outputs[0]

    def channel(self, rgb: Any, index: int) -> Any:
        node = self.node("ShaderNodeSeparateXYZ")
        self.link(rgb, node, 0)
        return node.outputs[index]

    def ramp(self, value: Any, ramp: dict[str, Any]) -> Any:
        node = self.node("ShaderNodeValToRGB")
        band = node.color_ramp
        band.interpolation = ramp["interpolation"].upper()
        stops = ramp["stops"]  # sorted by position
        while len(band.elements) > 1:
            band.elements.remove(band.elements[-1])
        # Blender keeps the elements sorted by position: each new one is put in its place
        first = band.elements[0]
        first.position = float(stops[0][0])
        first.color = (*stops[0][1], 1.0)
        for position, colour in stops[1:]:
            band.elements.new(float(position)).color = (*colour, 1.0)
        self.feed(node, 0, value)
        return node.outputs["Color"]


def _srgb_to_linear_group() -> Any:
    """A node group that turns a display (sRGB-encoded) colour into linear light, channel by
    channel with the sRGB curve's two pieces, so the Standard view transform gives it back."""
    import bpy

    name = "celviewer sRGB to linear"
    if name in bpy.data.node_groups:
        return bpy.data.node_groups[name]
    group = bpy.data.node_groups.new(name, "ShaderNodeTree")
    group.interface.new_socket("Color", in_out="INPUT", socket_type="NodeSocketVector")
    group.interface.new_socket("Color", in_out="OUTPUT", socket_type="NodeSocketVector")
    nodes = Nodes(group)
    inside = nodes.node("NodeGroupInput")
    outside = nodes.node("NodeGroupOutput")
    combine = nodes.node("ShaderNodeCombineXYZ")
    for i in range(3):
        c = nodes.channel(inside.outputs[0], i)
        low = nodes.math("DIVIDE", c, 12.92)
        high = nodes.math("POWER", nodes.math("DIVIDE", nodes.math("ADD", c, 0.055), 1.055), 2.4)
        is_low = nodes.math("LESS_THAN", c, 0.04045)
        mixed = nodes.math("ADD", high, nodes.math("MULTIPLY", is_low,
                                                   nodes.math("SUBTRACT", low, high)))
        nodes.link(mixed, combine, i)
    nodes.link(combine.outputs[0], outside, 0)
    return group


def srgb_to_linear(value: float) -> float:
    return value / 12.92 if value < 0.04045 else ((value + 0.055) / 1.055) ** 2.4


class Lighting:
    """What the scene's lights give one point: the band coordinate (``shade``, or ``rgb`` per
    channel with coloured lights), whether any light reaches (``reach``) and the highlight."""

    def __init__(self, nodes: Nodes, scene: dict[str, Any], look: dict[str, Any]) -> None:
        geometry = nodes.node("ShaderNodeNewGeometry")
        self.normal = geometry.outputs["Normal"]
        self.position = geometry.outputs["Position"]
        # toward the viewer, for the perspective and the orthographic camera alike
        self.view = geometry.outputs["Incoming"]
        self.nodes = nodes
        tinted, summed = scene["tinted"], scene["combine"] == "sum"
        shade: Any = 0.0
        rgb: Any = (0.0, 0.0, 0.0)
        highlight: Any = 0.0
        for light in scene["lights"]:
            to_light, n_dot_l, reaches = self._light(light)
            value = self._domain(n_dot_l, look["half_lambert"])
            if reaches is not None:
                value = nodes.math("MULTIPLY", value, reaches)
            if tinted:
                scaled = nodes.scale(light["color"], value)
                rgb = nodes.vector("ADD" if summed else "MAXIMUM", rgb, scaled)
            else:
                shade = nodes.math("ADD" if summed else "MAXIMUM", shade, value)
            if look["highlight"]:
                band = self._highlight(to_light, n_dot_l, look["highlight"]["size"])
                if reaches is not None:
                    band = nodes.math("MULTIPLY", band, reaches)
                highlight = nodes.math("ADD" if summed else "MAXIMUM", highlight, band)
        if tinted:
            rgb = nodes.vector("MINIMUM", nodes.vector("MAXIMUM", rgb, (0.0, 0.0, 0.0)),
                               (1.0, 1.0, 1.0))
            self.rgb = rgb
            self.reach = nodes.math("MAXIMUM", nodes.math("MAXIMUM", nodes.channel(rgb, 0),
                                                          nodes.channel(rgb, 1)),
                                    nodes.channel(rgb, 2))
        else:
            self.shade = nodes.math("MAXIMUM", shade, 0.0, clamp=True)
            self.reach = self.shade
        self.highlight = nodes.math("MAXIMUM", highlight, 0.0, clamp=True)

    def _light(self, light: dict[str, Any]) -> tuple[Any, Any, Any]:
        nodes = self.nodes
        if light["kind"] == "directional":
            to_light = light["vector"]
            return to_light, nodes.vector("DOT_PRODUCT", self.normal, to_light), None
        offset = nodes.vector("SUBTRACT", light["vector"], self.position)
        distance = nodes.vector("LENGTH", offset)
        to_light = nodes.vector("NORMALIZE", offset)
        # the article's radius (2.3.2): a point outside the sphere gets nothing
        reaches = nodes.math("LESS_THAN", distance, light["radius"] * (1.0 + 1e-6) + 1e-9)
        return to_light, nodes.vector("DOT_PRODUCT", self.normal, to_light), reaches

    def _domain(self, n_dot_l: Any, half_lambert: bool) -> Any:
        if half_lambert:
            return self.nodes.math("ADD", self.nodes.math("MULTIPLY", n_dot_l, 0.5), 0.5,
                                   clamp=True)
        return self.nodes.math("MAXIMUM", n_dot_l, 0.0)

    def _highlight(self, to_light: Any, n_dot_l: Any, size: float) -> Any:
        nodes = self.nodes
        half = nodes.vector("NORMALIZE", nodes.vector("ADD", to_light, self.view))
        n_dot_h = nodes.vector("DOT_PRODUCT", self.normal, half)
        inside = nodes.math("GREATER_THAN", n_dot_h, 1.0 - size - 1e-7)
        return nodes.math("MULTIPLY", inside, nodes.math("GREATER_THAN", n_dot_l, 0.0))


def _albedo(nodes: Nodes, look: dict[str, Any], images: list[Any]) -> Any:
    """The lit colour before the ramp: the texture x factor, the vertex colours x factor, or
    the base colour (display values)."""
    albedo = look["albedo"]
    if look["texture"] is not None:
        texture = nodes.node("ShaderNodeTexImage", image=images[look["texture"]["image"]],
                             interpolation=look["texture"]["interpolation"],
                             extension=look["texture"]["extension"])
        scale, offset = look["texture"]["uv_scale"], look["texture"]["uv_offset"]
        if tuple(scale) != (1.0, 1.0) or tuple(offset) != (0.0, 0.0):
            coordinates = nodes.node("ShaderNodeUVMap")
            placed = nodes.vector("MULTIPLY_ADD", coordinates.outputs[0], (*scale, 1.0),
                                  (*offset, 0.0))
            nodes.link(placed, texture, "Vector")
        colour = nodes.vector("MULTIPLY", texture.outputs["Color"], albedo)
        if look["vertex_colors"]:
            colour = nodes.vector("MULTIPLY", colour, _vertex_colors(nodes))
        return colour
    if look["vertex_colors"]:
        return nodes.vector("MULTIPLY", _vertex_colors(nodes), albedo)
    return nodes.constant(albedo)


def _vertex_colors(nodes: Nodes) -> Any:
    return nodes.node("ShaderNodeVertexColor", layer_name="celviewer colors").outputs["Color"]


def _mix_toward(nodes: Nodes, colour: Any, target: Any, amount: Any) -> Any:
    """``colour`` moved toward ``target`` by ``amount`` (GLSL's mix)."""
    toward = nodes.vector("SUBTRACT", target, colour)
    return nodes.vector("MULTIPLY_ADD", amount, toward, colour)


def build_fill(material: Any, scene: dict[str, Any], look: dict[str, Any],
               images: list[Any]) -> None:
    """The node tree of one celviewer material: its shading as an Emission shader."""
    tree = material.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    nodes = Nodes(tree)
    lit = _albedo(nodes, look, images)
    colour = lit
    if look["mode"] != "flat":
        lighting = Lighting(nodes, scene, look)
        if scene["tinted"]:
            tones = [nodes.channel(nodes.ramp(nodes.channel(lighting.rgb, i), look["ramp"]), i)
                     for i in range(3)]
            combine = nodes.node("ShaderNodeCombineXYZ")
            for i, tone_channel in enumerate(tones):
                nodes.link(tone_channel, combine, i)
            tone = combine.outputs[0]
        else:
            tone = nodes.ramp(lighting.shade, look["ramp"])
        shade = look["shade"]
        if shade is not None:
            shade_colour = nodes.constant(shade["color"])
            if shade["second_color"] is not None:
                below = nodes.math("LESS_THAN", lighting.reach, shade["second_position"])
                shade_colour = _mix_toward(nodes, shade_colour, nodes.constant(
                    shade["second_color"]), below)
            if shade["multiply"]:
                shade_colour = nodes.vector("MULTIPLY", shade_colour, lit)
            colour = nodes.vector("MULTIPLY_ADD", tone, nodes.vector(
                "SUBTRACT", lit, shade_colour), shade_colour)
        else:
            colour = nodes.vector("MULTIPLY", lit, tone)
        if look["highlight"]:
            amount = nodes.math("MULTIPLY", lighting.highlight, look["highlight"]["alpha"])
            colour = _mix_toward(nodes, colour, nodes.constant(look["highlight"]["color"]),
                                 amount)
        if look["rim"]:
            rim = look["rim"]
            n_dot_v = nodes.vector("DOT_PRODUCT", lighting.normal, lighting.view)
            band = nodes.math("LESS_THAN", n_dot_v, rim["width"])
            reached = nodes.math("GREATER_THAN", lighting.reach, 0.0)
            # MToon's rimLightingMix: mix(1, reached, light_mix)
            mix = nodes.math("ADD", nodes.math("MULTIPLY", reached, rim["light_mix"]),
                             1.0 - rim["light_mix"])
            amount = nodes.math("MULTIPLY", nodes.math("MULTIPLY", band, mix), rim["alpha"])
            colour = _mix_toward(nodes, colour, nodes.constant(rim["color"]), amount)
    group = nodes.node("ShaderNodeGroup", node_tree=_srgb_to_linear_group())
    nodes.link(colour, group, 0)
    linear = group.outputs[0]
    if look["mode"] != "flat" and look["ambient"] > 0.0:
        # celviewer adds ambient light in linear light: K x the lit colour
        lit_linear = nodes.node("ShaderNodeGroup", node_tree=_srgb_to_linear_group())
        nodes.link(lit, lit_linear, 0)
        linear = nodes.vector("MULTIPLY_ADD", lit_linear.outputs[0],
                              (look["ambient"],) * 3, linear)
    if any(look["emissive"]):
        linear = nodes.vector("ADD", linear, tuple(look["emissive"]))
    emission = nodes.node("ShaderNodeEmission")
    nodes.link(linear, emission, "Color")
    emission.inputs["Strength"].default_value = 1.0
    output = nodes.node("ShaderNodeOutputMaterial")
    nodes.link(emission.outputs[0], output, "Surface")


def build_hull_material(material: Any, colour: tuple[float, ...] | None) -> None:
    """The inverted hull's material: the outline colour on the hull's faces that face away
    from the camera, nothing on those that face it (so the fill shows through them), or
    nothing at all for a material without an outline."""
    tree = material.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    nodes = Nodes(tree)
    output = nodes.node("ShaderNodeOutputMaterial")
    clear = nodes.node("ShaderNodeBsdfTransparent")
    if colour is None:
        nodes.link(clear.outputs[0], output, "Surface")
        return
    emission = nodes.node("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (*(srgb_to_linear(c) for c in colour[:3]), 1.0)
    geometry = nodes.node("ShaderNodeNewGeometry")
    mix = nodes.node("ShaderNodeMixShader")
    # the hull's normals are flipped: its faces toward the camera are "back" faces
    nodes.link(geometry.outputs["Backfacing"], mix, 0)
    nodes.link(emission.outputs[0], mix, 1)
    nodes.link(clear.outputs[0], mix, 2)
    nodes.link(mix.outputs[0], output, "Surface")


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
        layer = pencil.layers.new(line["kind"])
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
        modifier.use_loose = modifier.use_edge_mark = modifier.use_light_contour = False
        modifier.use_shadow = False
        if line["kind"] == "crease":
            # Line Art's threshold is the angle between the faces (180: flat); celviewer's
            # crease angle is how far their normals turn
            modifier.crease_threshold = math.pi - math.radians(line["crease_angle"])
            modifier.use_crease_on_smooth = True
            modifier.use_crease_on_sharp = True
        # a stroke's radius in world units; measured, a radius r draws r / (world units a
        # pixel) pixels wide at that depth
        modifier.radius = line["width"]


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


def build_lights(scene: dict[str, Any], collection: Any) -> None:
    """The lights as Blender objects, where an artist expects them; the materials read their
    values from their own nodes (celviewer's lighting is not Blender's)."""
    import bpy
    from mathutils import Vector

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
    for look in scene["materials"]:
        material = bpy.data.materials.new(look["name"])
        _ensure_tree(material)
        build_fill(material, scene, look, images)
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
    build_lights(scene, target.collection)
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
