// The material of the current pass (core/render/materials.py draws one pass per material):
// its base colour, where its texture is sampled and its alpha test (its shade colour is
// look.glsl's u_shade_color, which the renderer sets per pass).
// Variants: USES_UV (the pass samples the texture), ALPHA_TEXTURE (alpha comes from the
// texture too), ALPHA_MASK (discard below the cut-off), ALPHA_BLEND (the alpha is output).

uniform vec4 u_material_color;   // glTF baseColorFactor, MTL Kd with d as alpha
uniform vec4 u_uv_transform;     // MTL -s (xy) and -o (zw)
uniform float u_alpha_cutoff;
// What the file's vertex colours are multiplied by in cel and flat modes: the base colour
// factor (glTF: base colour = factor x vertex colour), or white where the vertex colours are
// the materials' own colours spread over the vertices.
uniform vec4 u_vertex_factor;

#ifdef USES_UV
#include "uv_mirror.glsl"
in vec2 v_uv;

// Where the pass samples its texture: the MTL transform, then a mirrored axis folded.
vec2 material_uv() {
    return mirror_uv(v_uv * u_uv_transform.xy + u_uv_transform.zw);
}
#endif

// The fragment's alpha as glTF defines it (factor x texture x vertex colour); a MASK
// material discards the fragment here when it is below the cut-off.
float material_alpha(sampler2D base, float vertex_alpha) {
    float alpha = u_material_color.a * vertex_alpha;
#ifdef ALPHA_TEXTURE
    alpha *= texture(base, material_uv()).a;
#endif
#ifdef ALPHA_MASK
    if (alpha < u_alpha_cutoff) {
        discard;
    }
    return 1.0;
#elif defined(ALPHA_BLEND)
    return alpha;
#else
    return 1.0;
#endif
}

vec3 material_vertex_color(vec3 color) {
    return color * u_vertex_factor.rgb;
}
