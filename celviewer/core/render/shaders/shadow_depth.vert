#version 330 core
// A shadow map's tile: the mesh's depth seen from a light (core/render/shadow_pass.py).
// ALPHA_MASK: a MASK material casts only where it is not cut out.

uniform mat4 u_light_view_projection;

in vec3 in_position;
#ifdef ALPHA_MASK
in vec2 in_uv;
out vec2 v_uv;
#endif

void main() {
#ifdef ALPHA_MASK
    v_uv = in_uv;
#endif
    gl_Position = u_light_view_projection * vec4(in_position, 1.0);
}
