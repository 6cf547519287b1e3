#version 330 core
// Variants (#defines inserted by the renderer, see MeshVariant in programs.py):
//   LIT             cel shading (2.2 - 2.3); without it, flat colours (2.1)
//   TEXTURED        the ramp value modulates the texture (3.1)
//   PER_VERTEX      the shade was computed on the CPU at the vertices and is
//                   interpolated, then looked up per pixel, as the article does
//                   with its 1D texture (the casting lights' shadows are looked up per pixel)
//   VERTEX_COLOR    the mesh's own colours are the albedo
//   BAND_SOFTNESS   neighbouring ramp texels blend at band edges
//   FACE_NORMALS    no vertex normals: each face is lit by its own plane (a first picture)
//   DIRECTIONAL_LIGHTS, POSITIONAL_LIGHTS, CAST_LIGHTS, COMBINE_SUM, COMBINE_MERGED,
//   COMBINE_KEY, ONE_BAND, HALF_LAMBERT: see lighting.glsl; SHADOW_SOFT: see shadow.glsl
//   PER_VERTEX_SHIFT: the ramp coordinate's change per unit of N.L (the shading shift
//                   texture's share on the per-vertex path)
//   LIGHT_COLORS, SHADE_COLOR, HIGHLIGHT, RIM, VIEW_TERMS: see look.glsl
//   UV_ANIMATION, UV_MASK: see material.glsl; the MToon terms: see mtoon.glsl
//   SURFACES_WRITE  also keeps the surface under each pixel (the lit normal, the position and
//                   window depth, the base colour before lighting and the material) in the
//                   target's kept-surface buffers (core/render/relight.py)
//   SURFACES_READ   a light drag's relight: one full-screen pass that reads those buffers in
//                   place of the varyings and runs the same lighting code below

#include "look.glsl"
#include "lighting.glsl"

uniform vec4 u_base_color;
uniform sampler2D u_ramp;
uniform int u_ramp_size;
uniform sampler2D u_texture;

#include "material.glsl"
#include "mtoon.glsl"
// Width in pixels over which neighbouring ramp texels blend at a band edge.
uniform float u_band_softness;

#if defined(POSITION_VARYING) && !defined(SURFACES_READ)
in vec3 v_position;
#endif
#if defined(LIT) && (!defined(PER_VERTEX) || CAST_LIGHTS > 0) && !defined(FACE_NORMALS) \
    && !defined(SURFACES_READ)
in vec3 v_normal;
#endif
#ifdef PER_VERTEX
#ifdef LIGHT_COLORS
in vec3 v_shade_rgb;
#endif
#if !defined(LIGHT_COLORS) || defined(ONE_BAND)
in float v_shade;
#endif
#if CAST_LIGHTS > 0
// the casting lights' values at the vertices (lighting.glsl's vertex_lights)
in vec4 v_light_values;
#endif
#ifdef VIEW_TERMS
// x: the largest N.H over the lights reaching the vertex; y: N.V (lights.vertex_view_terms).
in vec2 v_view_terms;
#endif
#endif
#ifdef VERTEX_COLOR
in vec4 v_color;
#endif

layout(location = 0) out vec4 f_color;
#if defined(EDGE_BUFFERS) || defined(SURFACES_WRITE) || defined(SURFACES_READ)
uniform float u_material_id;
#endif
#ifdef SURFACES_WRITE
layout(location = 1) out vec4 f_kept_position;  // xyz; w: the window depth
layout(location = 2) out vec4 f_kept_normal;    // xyz: the normal lit; w: the material's id
layout(location = 3) out vec4 f_kept_albedo;    // the base colour before lighting, alpha
#endif
#ifdef SURFACES_READ
uniform sampler2D u_kept_position;
uniform sampler2D u_kept_normal;
uniform sampler2D u_kept_albedo;
#endif
#ifdef EDGE_BUFFERS
// The buffers screen-space edges read (core/render/screen_edges.py): the face's view-space
// normal (from the derivatives of the position, so every variant has one) with the view
// depth in w, and the material's index + 1.
in vec3 v_view_position;
layout(location = 1) out vec4 f_normal;
layout(location = 2) out vec4 f_material;
#endif

vec3 ramp_texel(int index) {
    return texelFetch(u_ramp, ivec2(index, 0), 0).rgb;
}

vec3 ramp_tone(float shade) {
    int index = ramp_index(shade, u_ramp_size);
    vec3 tone = ramp_texel(index);
#ifdef BAND_SOFTNESS
    // Position along the ramp in texels; edges sit at whole numbers. Only this
    // variant takes the derivative, which llvmpipe pays for.
    float along = clamp(shade, 0.0, 1.0) * float(u_ramp_size);
    float blend_width = fwidth(along) * u_band_softness;
    // The ramp's second row: the band edges below and above this texel, and how far a
    // blend reaches from an edge (half a texel of the ramp's own grid; stops.DrawnRamp).
    vec3 edges = texelFetch(u_ramp, ivec2(index, 1), 0).rgb;
    float edge = along - edges.x < edges.y - along ? edges.x : edges.y;
    if (edge >= 1.0 && edge <= float(u_ramp_size - 1) && abs(along - edge) <= edges.z) {
        float t = smoothstep(-0.5, 0.5, (along - edge) / max(blend_width, 1e-6));
        tone = mix(ramp_texel(int(edge) - 1), ramp_texel(int(edge)), t);
    }
#endif
    return tone;
}

void main() {
#ifdef SURFACES_READ
    // The surface the fill kept at this pixel; another material's pixels are its own pass's.
    ivec2 texel = ivec2(gl_FragCoord.xy);
    vec4 kept_normal = texelFetch(u_kept_normal, texel, 0);
    if (kept_normal.w != u_material_id) {
        discard;
    }
    vec4 kept_position = texelFetch(u_kept_position, texel, 0);
    vec4 kept_albedo = texelFetch(u_kept_albedo, texel, 0);
    gl_FragDepth = kept_position.w;  // what the blended materials drawn after it test
    vec3 albedo = kept_albedo.rgb;
    float alpha = kept_albedo.a;
#else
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
#ifdef TEXTURED
    // glTF: base colour = factor x texture x vertex colour
#ifdef VERTEX_COLOR
    albedo = texture(u_texture, material_uv()).rgb * u_material_color.rgb * v_color.rgb;
#else
    albedo = texture(u_texture, material_uv()).rgb * u_material_color.rgb;
#endif
#endif
#endif
#ifdef LIT
#ifdef SURFACES_READ
    vec3 normal = kept_normal.xyz;
    vec3 position = kept_position.xyz;
#else
#if defined(PER_VERTEX) && CAST_LIGHTS == 0
    vec3 normal = vec3(0.0);
#elif defined(FACE_NORMALS)
    // The plane of the face under the pixel, turned toward the camera (as the inside of an
    // open mesh is lit as seen).
    vec3 normal = normalize(cross(dFdx(v_position), dFdy(v_position)));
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
#ifdef SURFACES_WRITE
    f_kept_position = vec4(position, gl_FragCoord.z);
    f_kept_normal = vec4(normal, u_material_id);
    f_kept_albedo = vec4(albedo, alpha);
#endif
    g_shading_shift = shading_shift();
#ifdef SHADOW_SOFT
    shadow_pixel = length(fwidth(position));
#endif
    // ``shade``: the band coordinate; ``rgb``: per channel (coloured max and sum) or the tint
    float shade;
    vec3 rgb;
#ifdef PER_VERTEX
    // the CPU's values are in the ramp's domain already: the shift moves them along it
    float vertex_shift = g_shading_shift * PER_VERTEX_SHIFT;
#ifdef LIGHT_COLORS
    vec3 vertex_rgb = clamp(v_shade_rgb + vec3(vertex_shift), 0.0, 1.0);
#else
    vec3 vertex_rgb = vec3(0.0);
#endif
#if !defined(LIGHT_COLORS) || defined(ONE_BAND)
    float vertex_shade = clamp(v_shade + vertex_shift, 0.0, 1.0);
#else
    float vertex_shade = 0.0;
#endif
#if CAST_LIGHTS > 0 && defined(COMBINE_MERGED)
    vec4 cast_values = v_light_values;  // the lights' shares of the weight, not values
#elif CAST_LIGHTS > 0
    vec4 cast_values = clamp(v_light_values + vec4(vertex_shift), 0.0, 1.0);
#else
    vec4 cast_values = vec4(0.0);
#endif
    vertex_lights(vertex_shade, vertex_rgb, cast_values, position, normal, shade, rgb);
#else
#ifdef HIGHLIGHT
    LightSum lights = gather_lights(position, normal, view_vector(position));
#else
    LightSum lights = gather_lights(position, normal, vec3(0.0));
#endif
    finish_lights(lights, normal, shade, rgb);
#endif
#if defined(LIGHT_COLORS) && !defined(ONE_BAND)
    // Each channel takes its own texel: one ramp, three coordinates.
    vec3 tone = vec3(ramp_tone(rgb.r).r, ramp_tone(rgb.g).g, ramp_tone(rgb.b).b);
    float reach = brightness(rgb);
#else
    vec3 tone = ramp_tone(shade);
#ifdef LIGHT_COLORS
    // one band for every channel; the lights' colours only tint it
    tone = mix(ramp_texel(0), tone, rgb);
#endif
    float reach = shade;
#endif
    vec3 lit = albedo;
#if defined(SHADE_COLOR) && defined(LINEAR_MIX)
    albedo = linear_to_srgb(mix(srgb_to_linear(shade_colour(lit, reach)), srgb_to_linear(lit),
                                tone));
#elif defined(SHADE_COLOR)
    albedo = mix(shade_colour(lit, reach), lit, tone);
#else
    albedo *= tone;
#endif
#ifdef HIGHLIGHT
#ifdef PER_VERTEX
    float highlight = band_from(v_view_terms.x, 1.0 - u_highlight_size, u_highlight_softness);
#if CAST_LIGHTS > 0
    highlight *= reach > 0.0 ? 1.0 : 0.0;  // not where every light is shadowed
#endif
#else
    float highlight = clamp(lights.highlight, 0.0, 1.0);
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
#ifdef EDGE_BUFFERS
    vec3 facing = cross(dFdx(v_view_position), dFdy(v_view_position));
    f_normal = vec4(facing / max(length(facing), 1e-20), -v_view_position.z);
    f_material = vec4(u_material_id, 0.0, 0.0, 1.0);
#endif
}
