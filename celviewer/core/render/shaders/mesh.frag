#version 330 core
// Variants (#defines inserted by the renderer, see MeshVariant in programs.py):
//   LIT             cel shading (2.2 - 2.3); without it, flat colours (2.1)
//   TEXTURED        the ramp value modulates the texture (3.1)
//   PER_VERTEX      the shade was computed on the CPU at the vertices and is
//                   interpolated, then looked up per pixel, as the article does
//                   with its 1D texture
//   VERTEX_COLOR    the mesh's own colours are the albedo
//   BAND_SOFTNESS   neighbouring ramp texels blend at band edges
//   DIRECTIONAL_LIGHTS, POSITIONAL_LIGHTS, COMBINE_SUM, HALF_LAMBERT: see lighting.glsl
//   LIGHT_COLORS, SHADE_COLOR, HIGHLIGHT, RIM, VIEW_TERMS: see look.glsl
//   UV_ANIMATION, UV_MASK: see material.glsl; the MToon terms: see mtoon.glsl

#include "lighting.glsl"
#include "look.glsl"

uniform vec4 u_base_color;
uniform sampler2D u_ramp;
uniform int u_ramp_size;
uniform sampler2D u_texture;

#include "material.glsl"
#include "mtoon.glsl"
// Width in pixels over which neighbouring ramp texels blend at a band edge.
uniform float u_band_softness;

#ifdef POSITION_VARYING
in vec3 v_position;
#endif
#if defined(LIT) && !defined(PER_VERTEX)
in vec3 v_normal;
#endif
#ifdef PER_VERTEX
#ifdef LIGHT_COLORS
in vec3 v_shade_rgb;
#else
in float v_shade;
#endif
#ifdef VIEW_TERMS
// x: the largest N.H over the lights reaching the vertex; y: N.V (lights.vertex_view_terms).
in vec2 v_view_terms;
#endif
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
#ifdef USES_UV
    begin_surface_uv();
#endif
#ifdef VERTEX_COLOR
    vec3 albedo = material_vertex_color(v_color.rgb);
    float alpha = material_alpha(u_texture, v_color.a);
#else
    vec3 albedo = u_base_color.rgb;
    float alpha = material_alpha(u_texture, 1.0);
#endif
#ifdef LIT
#if !defined(PER_VERTEX) || defined(VIEW_TERMS) || defined(NORMAL_MAP)
#ifdef PER_VERTEX
    vec3 normal = vec3(0.0);
#else
    // The inside of an open mesh faces away: light it as seen.
    vec3 normal = normalize(gl_FrontFacing ? v_normal : -v_normal);
#endif
#ifdef POSITION_VARYING
    vec3 position = v_position;
#else
    vec3 position = vec3(0.0);
#endif
#if defined(NORMAL_MAP) && !defined(PER_VERTEX)
    normal = mapped_normal(normal, position, gl_FrontFacing);
#endif
#endif
    g_shading_shift = shading_shift();
#ifdef LIGHT_COLORS
#ifdef PER_VERTEX
    vec3 shade = clamp(v_shade_rgb + vec3(g_shading_shift * PER_VERTEX_SHIFT), 0.0, 1.0);
#else
    vec3 shade = combined_shade_rgb(position, normal);
#endif
    // Each channel takes its own texel: one ramp, three coordinates.
    vec3 tone = vec3(ramp_tone(shade.r).r, ramp_tone(shade.g).g, ramp_tone(shade.b).b);
    float reach = max(max(shade.r, shade.g), shade.b);
#else
#ifdef PER_VERTEX
    float shade = clamp(v_shade + g_shading_shift * PER_VERTEX_SHIFT, 0.0, 1.0);
#else
    float shade = combined_shade(position, normal);
#endif
    vec3 tone = ramp_tone(shade);
    float reach = shade;
#endif
#ifdef TEXTURED
    // glTF: base colour = factor x texture x vertex colour
#ifdef VERTEX_COLOR
    albedo = texture(u_texture, material_uv()).rgb * u_material_color.rgb * v_color.rgb;
#else
    albedo = texture(u_texture, material_uv()).rgb * u_material_color.rgb;
#endif
#endif
    vec3 lit = albedo;
#ifdef SHADE_COLOR
    albedo = mix(shade_colour(lit, reach), lit, tone);
#else
    albedo *= tone;
#endif
#ifdef HIGHLIGHT
#ifdef PER_VERTEX
    float highlight = band_from(v_view_terms.x, 1.0 - u_highlight_size, u_highlight_softness);
#else
    float highlight = combined_highlight(position, normal, view_vector(position));
#endif
    albedo = mix(albedo, u_highlight_color.rgb, highlight * u_highlight_color.a);
#endif
#ifdef RIM
#ifdef PER_VERTEX
    float n_dot_v = v_view_terms.y;
#else
    float n_dot_v = dot(normal, view_vector(position));
#endif
    albedo = mix(albedo, u_rim_color.rgb, rim_amount(n_dot_v, reach) * u_rim_color.a);
#endif
#ifdef ADDITIVE
    // light added to the picture's colour, in linear light
    vec3 added = vec3(0.0);
#ifdef AMBIENT
    added += u_ambient * srgb_to_linear(lit);
#endif
#if (defined(FRESNEL_RIM) || defined(MATCAP)) && !defined(PER_VERTEX)
    added += mtoon_rim(normal, view_vector(position), position);
#endif
#ifdef EMISSIVE
    added += emission();
#endif
    albedo = linear_to_srgb(srgb_to_linear(albedo) + added);
#endif
#elif defined(EMISSIVE)
    albedo = linear_to_srgb(srgb_to_linear(albedo) + emission());
#endif
    f_color = vec4(albedo, alpha);
}
