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

#ifdef UV_ANIMATION
// MToon's UV animation at this frame's time: the scroll (u, v) and the rotation's angle, in
// glTF's uv space (v down), each times the mask texture's blue channel.
uniform vec3 u_uv_animation;
#ifdef UV_MASK
uniform sampler2D u_uv_mask_map;
#endif
#endif

// The uvs every texture of the material samples but the matcap: the file's, moved by the UV
// animation (turned about the centre, then scrolled, as three-vrm and the specification do;
// the rotation turns counter-clockwise in glTF's v-down space, as KHR_texture_transform).
vec2 g_surface_uv = vec2(0.0);

void begin_surface_uv() {
    vec2 uv = v_uv;
#ifdef UV_ANIMATION
    float mask = 1.0;
#ifdef UV_MASK
    mask = texture(u_uv_mask_map, mirror_uv(uv * u_uv_transform.xy + u_uv_transform.zw)).b;
#endif
    vec2 gltf = vec2(uv.x, 1.0 - uv.y) - 0.5;
    float c = cos(u_uv_animation.z * mask);
    float s = sin(u_uv_animation.z * mask);
    gltf = vec2(c * gltf.x + s * gltf.y, -s * gltf.x + c * gltf.y) + 0.5
        + u_uv_animation.xy * mask;
    uv = vec2(gltf.x, 1.0 - gltf.y);
#endif
    g_surface_uv = uv;
}

// Where the pass samples its texture: the MTL transform, then a mirrored axis folded.
vec2 material_uv() {
    return mirror_uv(g_surface_uv * u_uv_transform.xy + u_uv_transform.zw);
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
