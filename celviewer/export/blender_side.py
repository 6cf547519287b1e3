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

from typing import Any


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


#: A sun's unit vector toward the light, its object's +Z axis in the world, from the world
#: rotation's XYZ Euler angles a, b, c (the third column of Rz(c) Ry(b) Rx(a)).
_SUN_AXIS = ("cos(c) * sin(b) * cos(a) + sin(c) * sin(a)",
             "sin(c) * sin(b) * cos(a) - cos(c) * sin(a)",
             "cos(b) * cos(a)")


def drive(socket: Any, expression: str, variables: list[tuple[str, Any, str]]) -> None:
    """Drive ``socket``'s value by ``expression`` of ``variables`` ((name, object, channel):
    a world-space transform channel such as ``ROT_X`` of an object, or a property of a
    light's data). The expressions are simple ones (arithmetic and trigonometry of the
    variables), which Blender evaluates itself, with Python scripts' auto-run off."""
    driver = socket.driver_add("default_value").driver
    driver.type = "SCRIPTED"
    for name, owner, channel in variables:
        variable = driver.variables.new()
        variable.name = name
        target = variable.targets[0]
        if channel.isupper():
            variable.type = "TRANSFORMS"
            target.id = owner
            target.transform_type = channel
            target.transform_space = "WORLD_SPACE"
            target.rotation_mode = "XYZ"
        else:
            variable.type = "SINGLE_PROP"
            target.id_type = "LIGHT"
            target.id = owner
            target.data_path = channel
    driver.expression = expression


def live_vector(nodes: Nodes, value: Any, obj: Any, expressions: tuple[str, str, str],
                channel: str) -> Any:
    """A vector node holding ``value`` now and driven by ``obj``'s world transform: its
    location (``LOC``: a, b, c are x, y, z) or its rotation (``ROT``: Euler angles)."""
    node = nodes.node("ShaderNodeCombineXYZ", label=f"{obj.name} {channel.lower()}")
    variables = [(name, obj, f"{channel}_{axis}") for name, axis in zip("abc", "XYZ",
                                                                        strict=True)]
    for i, expression in enumerate(expressions):
        node.inputs[i].default_value = float(value[i])
        drive(node.inputs[i], expression, variables if channel == "ROT"
              else [variables[i]])
    return node.outputs[0]


class Lighting:
    """What the scene's lights give one point: the band coordinate (``shade``, or ``rgb`` per
    channel with coloured lights), whether any light reaches (``reach``) and the highlight."""

    def __init__(self, nodes: Nodes, scene: dict[str, Any], look: dict[str, Any],
                 lights: list[Any]) -> None:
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
        for light, obj in zip(scene["lights"], lights, strict=True):
            to_light, n_dot_l, reaches = self._light(light, obj)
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

    def _light(self, light: dict[str, Any], obj: Any) -> tuple[Any, Any, Any]:
        """Toward the light, N.L and (a positional light) whether it reaches: read from the
        light object ``obj`` by drivers, so moving or turning it in Blender moves the bands."""
        nodes = self.nodes
        if light["kind"] == "directional":
            to_light = live_vector(nodes, light["vector"], obj, _SUN_AXIS, "ROT")
            return to_light, nodes.vector("DOT_PRODUCT", self.normal, to_light), None
        position = live_vector(nodes, light["vector"], obj, ("a", "b", "c"), "LOC")
        offset = nodes.vector("SUBTRACT", position, self.position)
        distance = nodes.vector("LENGTH", offset)
        to_light = nodes.vector("NORMALIZE", offset)
        radius = nodes.node("ShaderNodeValue", label="radius (the light's Custom Distance)")
        radius.outputs[0].default_value = light["radius"]
        drive(radius.outputs[0], "r", [("r", obj.data, "cutoff_distance")])
        # the article's radius (2.3.2): a point outside the sphere gets nothing
        limit = nodes.math("ADD", nodes.math("MULTIPLY", radius.outputs[0], 1.0 + 1e-6), 1e-9)
        reaches = nodes.math("LESS_THAN", distance, limit)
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
               images: list[Any], lights: list[Any]) -> None:
    """The node tree of one celviewer material: its shading as an Emission shader, lit by
    the light objects ``lights`` (one per ``scene["lights"]``)."""
    tree = material.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    nodes = Nodes(tree)
    lit = _albedo(nodes, look, images)
    colour = lit
    if look["mode"] != "flat":
        lighting = Lighting(nodes, scene, look, lights)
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
