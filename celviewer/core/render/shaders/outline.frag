#version 330 core

uniform vec4 u_outline_color;
#ifdef ALPHA_MASK
// A MASK material's lines stop where its texture is cut out (material.glsl has the rule).
uniform sampler2D u_texture;
uniform vec4 u_material_color;
uniform vec4 u_uv_transform;
uniform float u_alpha_cutoff;
in vec2 v_uv;
#endif

out vec4 f_color;

void main() {
#ifdef ALPHA_MASK
    vec2 uv = v_uv * u_uv_transform.xy + u_uv_transform.zw;
    if (u_material_color.a * texture(u_texture, uv).a < u_alpha_cutoff) {
        discard;
    }
#endif
    f_color = u_outline_color;
}
