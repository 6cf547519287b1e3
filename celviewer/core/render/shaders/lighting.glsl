// Sharp lighting (2.2 - 2.3, 6): the shade coordinate d = max(dot(N, L), 0) per light,
// combined over lights, then turned into a ramp texel index.
//
// The light counts are compile-time constants (DIRECTIONAL_LIGHTS, POSITIONAL_LIGHTS,
// defined by the renderer), so the loops unroll and no light pays for a kind test.

#if DIRECTIONAL_LIGHTS + POSITIONAL_LIGHTS > MAX_LIGHTS
#error more lights than shading/lights.py packs
#endif

#if DIRECTIONAL_LIGHTS > 0
// Unit directions toward the lights.
uniform vec3 u_directional[DIRECTIONAL_LIGHTS];
#endif
#if POSITIONAL_LIGHTS > 0
// xyz: position; w: radius (2.3.2): a point outside the sphere gets nothing.
uniform vec4 u_positional[POSITIONAL_LIGHTS];
#endif

float combine_shades(float total, float shade) {
#ifdef COMBINE_SUM
    return total + shade;
#else
    return max(total, shade);
#endif
}

float positional_shade(vec4 light, vec3 position, vec3 normal) {
    vec3 to_light = light.xyz - position;
    float dist = length(to_light);
    if (dist > light.w) {
        return 0.0;
    }
    // A point exactly at the light has no direction: treat it as fully lit.
    return dist > 0.0 ? max(dot(normal, to_light / dist), 0.0) : 1.0;
}

float combined_shade(vec3 position, vec3 normal) {
    float shade = 0.0;
#if DIRECTIONAL_LIGHTS > 0
    for (int i = 0; i < DIRECTIONAL_LIGHTS; ++i) {
        shade = combine_shades(shade, max(dot(normal, u_directional[i]), 0.0));
    }
#endif
#if POSITIONAL_LIGHTS > 0
    for (int i = 0; i < POSITIONAL_LIGHTS; ++i) {
        shade = combine_shades(shade, positional_shade(u_positional[i], position, normal));
    }
#endif
    return clamp(shade, 0.0, 1.0);
}

// The one index formula (celviewer.core.ramp.ramp_index): i = min(floor(d * N), N - 1).
// texelFetch reads that texel exactly, so there is no filtering and no wrap at d = 1.
int ramp_index(float shade, int count) {
    return clamp(int(floor(clamp(shade, 0.0, 1.0) * float(count))), 0, count - 1);
}
