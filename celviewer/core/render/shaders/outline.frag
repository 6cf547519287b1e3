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

#ifdef EDGE_QUADS
// Analytic anti-aliasing (edge_aa.py, outline_edge.glsl): AA_PASS_COVERAGE writes the pixel's
// uncovered share into the alpha channel (blended with MIN, so overlapping quads keep the
// largest coverage); AA_PASS_COLOUR mixes the line colour in by that share and sets alpha
// back to 1, so a pixel several quads cross is coloured once.
uniform int u_aa_pass;
noperspective in vec4 v_sides;

// An edge of the fill (a silhouette, an open boundary), not a line centred on its surface:
// the quad's inner side is the fill's own edge.
uniform bool u_fill_edge;

float coverage() {
    // a pixel-wide box: the share of it between the two sides, across and along. At the
    // fill's edge, a pixel whose centre is outside the fill was not drawn by the fill (no
    // MSAA gives it the fill's share): the line covers that share too, or the background
    // shows through between the fill and the line, a light dash wherever a slanting edge
    // passes just inside a pixel centre.
    float inner = u_fill_edge && v_sides.y >= 0.0 ? 0.5 : min(v_sides.y, 0.5);
    vec2 inside = clamp(vec2(min(v_sides.x, 0.5) + inner,
                             min(v_sides.z, 0.5) + min(v_sides.w, 0.5)), 0.0, 1.0);
    return inside.x * inside.y;
}
#endif

#ifdef LIGHTING_MIX
// MToon's outlineLightingMixFactor: the outline colour times the surface's lit colour (its
// colour, times its texture where it has one: the outline is not shaded itself).
uniform float u_lighting_mix;
uniform vec4 u_surface_color;
#ifdef MTOON_UV
uniform sampler2D u_surface_texture;
in vec2 v_uv;
#endif
#endif

out vec4 f_color;

void main() {
#ifdef LIGHTING_MIX
    vec3 surface = u_surface_color.rgb;
#ifdef MTOON_UV
    surface *= texture(u_surface_texture, v_uv).rgb;
#endif
    f_color = vec4(u_outline_color.rgb * mix(vec3(1.0), surface, u_lighting_mix), 1.0);
    return;
#endif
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
#ifdef EDGE_QUADS
    if (u_aa_pass == AA_PASS_COVERAGE) {
        float covered = coverage();
        if (covered <= 0.0) {
            discard;
        }
        f_color = vec4(0.0, 0.0, 0.0, 1.0 - covered);
        return;
    }
    if (u_aa_pass == AA_PASS_COLOUR) {
        f_color = vec4(u_outline_color.rgb, 1.0);
        return;
    }
#endif
    f_color = u_outline_color;
}
