#version 330 core

#include "lighting.glsl"

const int MODE_FLAT = 0;
const int MODE_CEL = 1;
const int MODE_TEXTURED = 2;

uniform int u_mode;
// Per-vertex path: the shade was computed on the CPU at the vertices and is
// interpolated, then looked up per pixel, as the article does with its 1D texture.
uniform bool u_per_vertex;
uniform bool u_has_vertex_color;
uniform vec4 u_base_color;
uniform sampler2D u_ramp;
uniform int u_ramp_size;
uniform sampler2D u_texture;

in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
in float v_shade;

out vec4 f_color;

void main() {
    vec3 albedo = u_has_vertex_color ? v_color.rgb : u_base_color.rgb;
    if (u_mode == MODE_FLAT) {
        f_color = vec4(albedo, 1.0);
        return;
    }
    float shade;
    if (u_per_vertex) {
        shade = v_shade;
    } else {
        // The inside of an open mesh faces away: light it as seen.
        vec3 normal = normalize(gl_FrontFacing ? v_normal : -v_normal);
        shade = combined_shade(v_position, normal);
    }
    vec3 tone = texelFetch(u_ramp, ivec2(ramp_index(shade, u_ramp_size), 0), 0).rgb;
    if (u_mode == MODE_TEXTURED) {
        // 3.1: the ramp value modulates the real texture.
        albedo = texture(u_texture, v_uv).rgb;
    }
    f_color = vec4(albedo * tone, 1.0);
}
