#version 330 core

uniform mat4 u_view_projection;

in vec3 in_position;
#ifdef ALPHA_MASK
// the material's cut-out, carried to the edges (outline_edge.glsl)
in vec2 in_uv;
out vec2 v_uv_vertex;
#endif

void main() {
#ifdef ALPHA_MASK
    v_uv_vertex = in_uv;
#endif
    gl_Position = u_view_projection * vec4(in_position, 1.0);
}
