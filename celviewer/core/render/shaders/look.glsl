// The look terms beyond the article, each compiled in only when used (see
// core/render/look_terms.py):
//   LIGHT_COLORS  each light's colour x intensity scales its N.L per channel before the ramp
//                 lookup; "max" combines per channel, "sum" clamps (white lights of
//                 intensity 1 are the article's lights); the uniforms are lighting.glsl's
//   SHADE_COLOR   MToon's shade colour: the ramp value v mixes shade and lit colour
//                 (VRM MToon 1.0: mix(shadeColorFactor, baseColorFactor, shading))
//   HIGHLIGHT     a hard specular band where N.H >= 1 - size (Blinn half vector), per light,
//                 combined like the diffuse term and gone in the light's cast shadow
//                 (Unity Toon Shader's "high colour"; lighting.glsl's gather_lights)
//   RIM           a band where N.V < width, faded toward the lit side by a light mix
//                 (MToon's rimColor and rimLightingMix)
//   VIEW_TERMS    HIGHLIGHT or RIM: the view vector is needed
//   SOFT_EDGES    the highlight's or the rim's edge is softened over some pixels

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
