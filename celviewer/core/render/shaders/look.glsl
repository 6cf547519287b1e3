// The look terms beyond the article, each compiled in only when used (see
// core/render/look_terms.py):
//   LIGHT_COLORS  each light's colour x intensity scales its N.L per channel before the ramp
//                 lookup; "max" combines per channel, "sum" clamps (white lights of
//                 intensity 1 are the article's lights)
//   SHADE_COLOR   MToon's shade colour: the ramp value v mixes shade and lit colour
//                 (VRM MToon 1.0: mix(shadeColorFactor, baseColorFactor, shading))
//   HIGHLIGHT     a hard specular band where N.H >= 1 - size (Blinn half vector), per light,
//                 combined like the diffuse term (Unity Toon Shader's "high colour")
//   RIM           a band where N.V < width, faded toward the lit side by a light mix
//                 (MToon's rimColor and rimLightingMix)
//   VIEW_TERMS    HIGHLIGHT or RIM: the view vector is needed
//   SOFT_EDGES    the highlight's or the rim's edge is softened over some pixels

#ifdef LIGHT_COLORS
#if DIRECTIONAL_LIGHTS > 0
uniform vec3 u_directional_color[DIRECTIONAL_LIGHTS];
#endif
#if POSITIONAL_LIGHTS > 0
uniform vec3 u_positional_color[POSITIONAL_LIGHTS];
#endif

vec3 combine_rgb(vec3 total, vec3 shade) {
#ifdef COMBINE_SUM
    return total + shade;
#else
    return max(total, shade);
#endif
}

vec3 combined_shade_rgb(vec3 position, vec3 normal) {
    vec3 shade = vec3(0.0);
#if DIRECTIONAL_LIGHTS > 0
    for (int i = 0; i < DIRECTIONAL_LIGHTS; ++i) {
        shade = combine_rgb(shade, light_shading(dot(normal, u_directional[i]))
                                   * u_directional_color[i]);
    }
#endif
#if POSITIONAL_LIGHTS > 0
    for (int i = 0; i < POSITIONAL_LIGHTS; ++i) {
        shade = combine_rgb(shade, positional_shading(u_positional[i], position, normal)
                                   * u_positional_color[i]);
    }
#endif
    return clamp(shade, 0.0, 1.0);
}
#endif

#ifdef SHADE_COLOR
uniform vec4 u_shade_color;
#endif

// 1 at and above ``edge``, 0 below; with a softness, a ramp ``softness`` pixels wide. Only
// the SOFT_EDGES variant takes the derivative, which llvmpipe pays for on every pixel.
float band_from(float value, float edge, float softness) {
#ifdef SOFT_EDGES
    if (softness > 0.0) {
        float width = max(fwidth(value) * softness, 1e-6);
        return smoothstep(edge - 0.5 * width, edge + 0.5 * width, value);
    }
#endif
    return value >= edge ? 1.0 : 0.0;
}

#ifdef VIEW_TERMS
// xyz: the eye position (w = 1), or the unit direction toward an orthographic camera (w = 0).
uniform vec4 u_eye;

vec3 view_vector(vec3 position) {
    return u_eye.w > 0.5 ? normalize(u_eye.xyz - position) : u_eye.xyz;
}
#endif

#ifdef HIGHLIGHT
uniform vec4 u_highlight_color;
uniform float u_highlight_size;
uniform float u_highlight_softness;

float highlight_band(vec3 to_light, float lit, vec3 normal, vec3 view) {
    if (lit <= 0.0) {
        return 0.0;
    }
    float n_dot_h = dot(normal, normalize(to_light + view));
    return band_from(n_dot_h, 1.0 - u_highlight_size, u_highlight_softness);
}

// Per light, combined as the diffuse term is (the brightest, or the clamped sum).
float combined_highlight(vec3 position, vec3 normal, vec3 view) {
    float amount = 0.0;
#if DIRECTIONAL_LIGHTS > 0
    for (int i = 0; i < DIRECTIONAL_LIGHTS; ++i) {
        float lit = dot(normal, u_directional[i]);
        amount = combine_shades(amount, highlight_band(u_directional[i], lit, normal, view));
    }
#endif
#if POSITIONAL_LIGHTS > 0
    for (int i = 0; i < POSITIONAL_LIGHTS; ++i) {
        vec3 to_light = normalize(u_positional[i].xyz - position);
        float lit = positional_shade(u_positional[i], position, normal);
        amount = combine_shades(amount, highlight_band(to_light, lit, normal, view));
    }
#endif
    return clamp(amount, 0.0, 1.0);
}
#endif

#ifdef RIM
uniform vec4 u_rim_color;
uniform float u_rim_width;
uniform float u_rim_softness;
uniform float u_rim_light_mix;

// MToon: rim * lerp(1, lighting, rimLightingMix); here "lighting" is whether a light reaches.
float rim_amount(float n_dot_v, float reach) {
    float band = 1.0 - band_from(n_dot_v, u_rim_width, u_rim_softness);
    return band * mix(1.0, reach > 0.0 ? 1.0 : 0.0, u_rim_light_mix);
}
#endif
