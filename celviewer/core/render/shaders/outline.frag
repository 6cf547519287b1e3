#version 330 core

uniform vec4 u_outline_color;
#ifdef ALPHA_MASK
// A MASK material's lines stop where its texture is cut out (material.glsl has the rule).
uniform sampler2D u_texture;
uniform vec4 u_material_color;
uniform vec4 u_uv_transform;
uniform float u_alpha_cutoff;
in vec2 v_uv;
#include "uv_mirror.glsl"
#endif

out vec4 f_color;

void main() {
#ifdef ALPHA_MASK
    // The nearest texel: a line is there or not, and a border edge (u = 0 or 1) must not
    // blend in the texels of the opposite side as a repeating texture's filter would.
    vec2 uv = mirror_uv(v_uv * u_uv_transform.xy + u_uv_transform.zw);
    uv = mix(uv, fract(uv), vec2(lessThan(uv, vec2(0.0))) + vec2(greaterThan(uv, vec2(1.0))));
    ivec2 size = textureSize(u_texture, 0);
    ivec2 texel = min(ivec2(uv * vec2(size)), size - 1);
    if (u_material_color.a * texelFetch(u_texture, texel, 0).a < u_alpha_cutoff) {
        discard;
    }
#endif
    f_color = u_outline_color;
}
