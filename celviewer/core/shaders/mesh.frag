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
// Width in pixels over which neighbouring ramp texels blend at a band edge;
// 0 keeps the article's hard edges.
uniform float u_band_softness;

in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
in float v_shade;

out vec4 f_color;

vec3 ramp_texel(int index) {
    return texelFetch(u_ramp, ivec2(index, 0), 0).rgb;
}

vec3 ramp_tone(float shade) {
    // Position along the ramp in texels; edges sit at whole numbers.
    vec3 tone = ramp_texel(ramp_index(shade, u_ramp_size));
    // A uniform condition keeps fwidth in uniform control flow; hard edges skip
    // the derivative, which llvmpipe pays for.
    if (u_band_softness > 0.0) {
        float along = clamp(shade, 0.0, 1.0) * float(u_ramp_size);
        float blend_width = fwidth(along) * u_band_softness;
        float edge = floor(along + 0.5);
        if (edge >= 1.0 && edge <= float(u_ramp_size - 1)) {
            float t = smoothstep(-0.5, 0.5, (along - edge) / max(blend_width, 1e-6));
            tone = mix(ramp_texel(int(edge) - 1), ramp_texel(int(edge)), t);
        }
    }
    return tone;
}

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
    vec3 tone = ramp_tone(shade);
    if (u_mode == MODE_TEXTURED) {
        // 3.1: the ramp value modulates the real texture.
        albedo = texture(u_texture, v_uv).rgb;
    }
    f_color = vec4(albedo * tone, 1.0);
}
