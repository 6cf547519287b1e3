#version 330 core
// Variants (#defines inserted by the renderer, see MeshVariant in renderer.py):
//   LIT             cel shading (2.2 - 2.3); without it, flat colours (2.1)
//   TEXTURED        the ramp value modulates the texture (3.1)
//   PER_VERTEX      the shade was computed on the CPU at the vertices and is
//                   interpolated, then looked up per pixel, as the article does
//                   with its 1D texture
//   VERTEX_COLOR    the mesh's own colours are the albedo
//   BAND_SOFTNESS   neighbouring ramp texels blend at band edges
//   DIRECTIONAL_LIGHTS, POSITIONAL_LIGHTS, COMBINE_SUM: see lighting.glsl

#include "lighting.glsl"

uniform vec4 u_base_color;
uniform sampler2D u_ramp;
uniform int u_ramp_size;
uniform sampler2D u_texture;

#include "material.glsl"
// Width in pixels over which neighbouring ramp texels blend at a band edge.
uniform float u_band_softness;

#ifdef POSITION_VARYING
in vec3 v_position;
#endif
#if defined(LIT) && !defined(PER_VERTEX)
in vec3 v_normal;
#endif
#ifdef PER_VERTEX
in float v_shade;
#endif
#ifdef VERTEX_COLOR
in vec4 v_color;
#endif

out vec4 f_color;

vec3 ramp_texel(int index) {
    return texelFetch(u_ramp, ivec2(index, 0), 0).rgb;
}

vec3 ramp_tone(float shade) {
    vec3 tone = ramp_texel(ramp_index(shade, u_ramp_size));
#ifdef BAND_SOFTNESS
    // Position along the ramp in texels; edges sit at whole numbers. Only this
    // variant takes the derivative, which llvmpipe pays for.
    float along = clamp(shade, 0.0, 1.0) * float(u_ramp_size);
    float blend_width = fwidth(along) * u_band_softness;
    float edge = floor(along + 0.5);
    if (edge >= 1.0 && edge <= float(u_ramp_size - 1)) {
        float t = smoothstep(-0.5, 0.5, (along - edge) / max(blend_width, 1e-6));
        tone = mix(ramp_texel(int(edge) - 1), ramp_texel(int(edge)), t);
    }
#endif
    return tone;
}

void main() {
#ifdef VERTEX_COLOR
    vec3 albedo = material_vertex_color(v_color.rgb);
    float alpha = material_alpha(u_texture, v_color.a);
#else
    vec3 albedo = u_base_color.rgb;
    float alpha = material_alpha(u_texture, 1.0);
#endif
#ifdef LIT
#ifdef PER_VERTEX
    float shade = v_shade;
#else
    // The inside of an open mesh faces away: light it as seen.
    vec3 normal = normalize(gl_FrontFacing ? v_normal : -v_normal);
#ifdef POSITION_VARYING
    float shade = combined_shade(v_position, normal);
#else
    float shade = combined_shade(vec3(0.0), normal);
#endif
#endif
    vec3 tone = material_tone(ramp_tone(shade));
#ifdef TEXTURED
    // glTF: base colour = factor x texture x vertex colour
#ifdef VERTEX_COLOR
    albedo = texture(u_texture, material_uv()).rgb * u_material_color.rgb * v_color.rgb;
#else
    albedo = texture(u_texture, material_uv()).rgb * u_material_color.rgb;
#endif
#endif
    albedo *= tone;
#endif
    f_color = vec4(albedo, alpha);
}
