// Sharp lighting (2.2 - 2.3, 6): the shade coordinate d = max(dot(N, L), 0) per light,
// combined over lights, then turned into a ramp texel index.

const int MAX_LIGHTS = 64;

uniform int u_light_count;
// xyz: unit direction toward a directional light, or a positional light's position.
// w: 0 for directional, 1 for positional.
uniform vec4 u_light_vector[MAX_LIGHTS];
// x: radius of a positional light (2.3.2); a point outside the sphere gets nothing.
uniform vec4 u_light_params[MAX_LIGHTS];
uniform bool u_combine_sum;

float light_shade(int i, vec3 position, vec3 normal) {
    vec4 light = u_light_vector[i];
    if (light.w == 0.0) {
        return max(dot(normal, light.xyz), 0.0);
    }
    vec3 to_light = light.xyz - position;
    float dist = length(to_light);
    if (dist > u_light_params[i].x) {
        return 0.0;
    }
    // A point exactly at the light has no direction: treat it as fully lit.
    return dist > 0.0 ? max(dot(normal, to_light / dist), 0.0) : 1.0;
}

float combined_shade(vec3 position, vec3 normal) {
    float shade = 0.0;
    for (int i = 0; i < u_light_count; ++i) {
        float s = light_shade(i, position, normal);
        shade = u_combine_sum ? shade + s : max(shade, s);
    }
    return clamp(shade, 0.0, 1.0);
}

// The one index formula (celviewer.core.ramp.ramp_index): i = min(floor(d * N), N - 1).
// texelFetch reads that texel exactly, so there is no filtering and no wrap at d = 1.
int ramp_index(float shade, int count) {
    return clamp(int(floor(clamp(shade, 0.0, 1.0) * float(count))), 0, count - 1);
}
