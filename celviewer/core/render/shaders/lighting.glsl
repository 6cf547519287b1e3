// Sharp lighting (2.2 - 2.3, 6): the shade coordinate d = max(dot(N, L), 0) per light,
// combined over lights, then turned into a ramp texel index.
//
// The light counts are compile-time constants (DIRECTIONAL_LIGHTS, POSITIONAL_LIGHTS,
// defined by the renderer), so the loops unroll and no light pays for a kind test.
//
// HALF_LAMBERT indexes the ramp by N.L * 0.5 + 0.5 instead (MToon's and lilToon's domain);
// g_shading_shift (MToon's shading shift texture x scale, in units of N.L) is added to N.L
// first. light_shading is the one per-light shading value: a shadow term multiplies it.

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

// Added to every light's N.L before the domain mapping (0 without a shading shift texture).
float g_shading_shift = 0.0;

// The shading value of one light whose N.L is ``n_dot_l``: the ramp's coordinate.
float light_shading(float n_dot_l) {
#ifdef HALF_LAMBERT
    return clamp((n_dot_l + g_shading_shift) * 0.5 + 0.5, 0.0, 1.0);
#else
    return max(n_dot_l + g_shading_shift, 0.0);
#endif
}

// N.L of a positional light (-2: out of its reach, 2.3.2: the sphere of its radius).
float positional_n_dot_l(vec4 light, vec3 position, vec3 normal) {
    vec3 to_light = light.xyz - position;
    float dist = length(to_light);
    if (dist > light.w) {
        return -2.0;
    }
    // A point exactly at the light has no direction: treat it as fully lit.
    return dist > 0.0 ? dot(normal, to_light / dist) : 1.0;
}

// max(N.L, 0) of a positional light, 0 out of its reach (the highlight and rim's "reaches").
float positional_shade(vec4 light, vec3 position, vec3 normal) {
    return max(positional_n_dot_l(light, position, normal), 0.0);
}

// A positional light's shading value: nothing where it does not reach.
float positional_shading(vec4 light, vec3 position, vec3 normal) {
    float n_dot_l = positional_n_dot_l(light, position, normal);
    return n_dot_l < -1.5 ? 0.0 : light_shading(n_dot_l);
}

float combined_shade(vec3 position, vec3 normal) {
    float shade = 0.0;
#if DIRECTIONAL_LIGHTS > 0
    for (int i = 0; i < DIRECTIONAL_LIGHTS; ++i) {
        shade = combine_shades(shade, light_shading(dot(normal, u_directional[i])));
    }
#endif
#if POSITIONAL_LIGHTS > 0
    for (int i = 0; i < POSITIONAL_LIGHTS; ++i) {
        shade = combine_shades(shade, positional_shading(u_positional[i], position, normal));
    }
#endif
    return clamp(shade, 0.0, 1.0);
}

// The one index formula (celviewer.core.ramp.ramp_index): i = min(floor(d * N), N - 1).
// texelFetch reads that texel exactly, so there is no filtering and no wrap at d = 1.
int ramp_index(float shade, int count) {
    return clamp(int(floor(clamp(shade, 0.0, 1.0) * float(count))), 0, count - 1);
}
