#version 330
// Light gizmos are 2D shapes built on the CPU in viewport pixels (y down):
// thick lines as quads, handles as discs or rings on billboards. No
// glLineWidth: wide lines fail in forward-compatible contexts.
uniform vec2 u_viewport;
in vec2 in_position;
// xy: offset from the shape's centre line or centre, in pixels;
// z: half width of a line or radius of a disc; w: half width of a ring, 0 otherwise.
in vec4 in_shape;
in vec4 in_color;
out vec4 v_shape;
out vec4 v_color;
void main() {
    v_shape = in_shape;
    v_color = in_color;
    vec2 ndc = vec2(in_position.x / u_viewport.x * 2.0 - 1.0, 1.0 - in_position.y / u_viewport.y * 2.0);
    gl_Position = vec4(ndc, 0.0, 1.0);
}
