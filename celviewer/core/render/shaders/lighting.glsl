// Sharp lighting (2.2 - 2.3, 6): each light's shading value from d = N.L (the ramp domain's
// mapping: max(d, 0), the article's, or half-Lambert), multiplied by its shadow term where it casts one,
// combined over the lights, then turned into a ramp texel index.
//
// The light counts are compile-time constants (DIRECTIONAL_LIGHTS, POSITIONAL_LIGHTS: the
// lights that cast no shadow; CAST_LIGHTS: those that do, of either kind), so the loops
// unroll and no light pays for a kind test. How lights combine (COMBINE_SUM, COMBINE_MERGED,
// COMBINE_KEY; none: the brightest, the article's max):
//   max     per point the brightest light's value (per channel with LIGHT_COLORS)
//   sum     the values added, clamped, banded once
//   merged  one light: the lights' directions weighted by their brightness (colour x
//           intensity, its largest channel), so two lights never add band edges; its shadow
//           is the lights' shadows weighted alike
//   key     the light of the largest value x brightness decides the band; every light's
//           colour, weighted by its value, only tints it (ONE_BAND: one ramp lookup and a tint)
// LIGHT_COLORS: each light's colour x intensity scales its value (max and sum: per channel,
// each channel its own ramp lookup); without it every light is white of intensity 1.
//
// HALF_LAMBERT: the ramp domain is N.L * 0.5 + 0.5 (MToon's and lilToon's) instead of the
// article's max(N.L, 0); g_shading_shift (MToon's shading shift texture x scale, in units of
// N.L) is added to N.L first. Either way a shadow term multiplies the mapped value.

#if DIRECTIONAL_LIGHTS + POSITIONAL_LIGHTS + CAST_LIGHTS > MAX_LIGHTS
#error more lights than shading/lights.py packs
#endif


#if DIRECTIONAL_LIGHTS > 0
// Unit directions toward the lights.
uniform vec3 u_directional[DIRECTIONAL_LIGHTS];
#ifdef LIGHT_COLORS
uniform vec3 u_directional_color[DIRECTIONAL_LIGHTS];
#endif
#endif
#if POSITIONAL_LIGHTS > 0
// xyz: position; w: radius (2.3.2): a point outside the sphere gets nothing.
uniform vec4 u_positional[POSITIONAL_LIGHTS];
#ifdef LIGHT_COLORS
uniform vec3 u_positional_color[POSITIONAL_LIGHTS];
#endif
#endif
#include "cast_lights.glsl"
#if CAST_LIGHTS > 0
#ifdef SHADOW_AT_VERTICES
// each cast light's shadow term at the vertices (mesh.vert), interpolated
in float v_cast_shadow[CAST_LIGHTS];
#endif

// Cast light ``i``'s shadow term at this pixel: looked up here, or a draft map's from the
// vertices (cast_lights.glsl).
float cast_term(int i, vec3 position, vec3 normal, vec3 to_light, float distance) {
#ifdef SHADOW_AT_VERTICES
    return v_cast_shadow[i];
#else
    return cast_shadow(i, position, normal, to_light, distance);
#endif
}
#endif

// Added to every light's N.L before the domain mapping (0 without a shading shift texture).
float g_shading_shift = 0.0;

// The ramp domain's mapping of N.L to a light's shading value.
float ramp_domain(float n_dot_l) {
#ifdef HALF_LAMBERT
    return clamp((n_dot_l + g_shading_shift) * 0.5 + 0.5, 0.0, 1.0);
#else
    return max(n_dot_l + g_shading_shift, 0.0);
#endif
}

// The one place a light's shadow term reaches its shading value: after the ramp domain's
// mapping, before the lights are combined (three-vrm's MToon: shading *= shadow), so a
// shadowed point falls into the ramp's darkest band under any domain, with no overlay.
float shadowed(float shading, float shadow) {
    return shading * shadow;
}

float brightness(vec3 rgb) {
    return max(max(rgb.r, rgb.g), rgb.b);
}

// What the lights reaching a point add up to.
struct LightSum {
    float shade;      // max, sum: the combined value; key: the key light's value x brightness
    vec3 rgb;         // coloured max, sum: per channel; key: the values x colours, summed
    vec3 direction;   // merged: the directions toward the lights, brightness-weighted
    vec3 color;       // merged: the colours, brightness-weighted
    float weight;     // merged: the brightnesses
    float shadow;     // merged: the shadow terms, brightness-weighted
    float highlight;  // the highlight bands (look.glsl), combined as the values
};

LightSum no_light() {
    return LightSum(0.0, vec3(0.0), vec3(0.0), vec3(0.0), 0.0, 0.0, 0.0);
}

float combine_shades(float total, float shade) {
#ifdef COMBINE_SUM
    return total + shade;
#else
    return max(total, shade);
#endif
}

// One light reaching the point: ``value`` its shading value (the domain's mapping of N.L),
// ``shadow`` its shadow term, ``rgb`` its colour x intensity.
void add_value(inout LightSum sum, vec3 to_light, float value, float shadow, vec3 rgb) {
#ifdef COMBINE_MERGED
    float weight = brightness(rgb);
    sum.direction += weight * to_light;
    sum.color += weight * rgb;
    sum.weight += weight;
    sum.shadow += weight * shadow;
#else
    float shaded_value = shadowed(value, shadow);
#ifdef COMBINE_KEY
    sum.shade = max(sum.shade, shaded_value * brightness(rgb));
    sum.rgb += shaded_value * rgb;
#elif defined(COMBINE_SUM)
    sum.shade += shaded_value;
    sum.rgb += shaded_value * rgb;
#else
    sum.shade = max(sum.shade, shaded_value);
    sum.rgb = max(sum.rgb, shaded_value * rgb);
#endif
#endif
}

#ifdef HIGHLIGHT
void add_highlight(inout LightSum sum, vec3 to_light, float lit, float shadow, vec3 normal,
                   vec3 view) {
    sum.highlight = combine_shades(sum.highlight,
                                   highlight_band(to_light, lit, normal, view) * shadow);
}
#endif

// A point light's unit vector from ``position`` and whether it reaches it (2.3.2); at the
// light itself there is no direction: fully lit.
bool point_light(vec3 light, float radius, vec3 position, vec3 normal, out vec3 to_light,
                 out float n_dot_l, out float distance) {
    vec3 offset = light - position;
    distance = length(offset);
    to_light = distance > 0.0 ? offset / distance : normal;
    n_dot_l = distance > 0.0 ? dot(normal, to_light) : 1.0;
    return distance <= radius;
}

// Every light at a point: ``position`` and ``normal`` in world space, ``view`` toward the eye
// (for the highlight). The lights that cast no shadow, then those that do.
LightSum gather_lights(vec3 position, vec3 normal, vec3 view) {
    LightSum sum = no_light();
#if DIRECTIONAL_LIGHTS > 0
    for (int i = 0; i < DIRECTIONAL_LIGHTS; ++i) {
#ifdef LIGHT_COLORS
        vec3 rgb = u_directional_color[i];
#else
        vec3 rgb = vec3(1.0);
#endif
        float n_dot_l = dot(normal, u_directional[i]);
        add_value(sum, u_directional[i], ramp_domain(n_dot_l), 1.0, rgb);
#ifdef HIGHLIGHT
        add_highlight(sum, u_directional[i], n_dot_l, 1.0, normal, view);
#endif
    }
#endif
#if POSITIONAL_LIGHTS > 0
    for (int i = 0; i < POSITIONAL_LIGHTS; ++i) {
#ifdef LIGHT_COLORS
        vec3 rgb = u_positional_color[i];
#else
        vec3 rgb = vec3(1.0);
#endif
        vec3 to_light;
        float n_dot_l, distance;
        if (point_light(u_positional[i].xyz, u_positional[i].w, position, normal, to_light,
                        n_dot_l, distance)) {
            add_value(sum, to_light, ramp_domain(n_dot_l), 1.0, rgb);
#ifdef HIGHLIGHT
            add_highlight(sum, to_light, max(n_dot_l, 0.0), 1.0, normal, view);
#endif
        }
    }
#endif
#if CAST_LIGHTS > 0 && !defined(PER_VERTEX)
    for (int i = 0; i < CAST_LIGHTS; ++i) {
        vec3 to_light = u_cast[i].xyz;
        float n_dot_l = dot(normal, to_light);
        float distance = 1.0;
        bool reaches = true;
        if (u_cast[i].w > 0.5) {
            reaches = point_light(u_cast[i].xyz, u_cast_radius[i], position, normal, to_light,
                                  n_dot_l, distance);
        }
        if (reaches) {
            float shadow = cast_term(i, position, normal, to_light, distance);
            add_value(sum, to_light, ramp_domain(n_dot_l), shadow, u_cast_color[i]);
#ifdef HIGHLIGHT
            add_highlight(sum, to_light, n_dot_l, shadow, normal, view);
#endif
        }
    }
#endif
    return sum;
}

#if CAST_LIGHTS > 0 && defined(PER_VERTEX)
// The per-vertex path: the casting lights' values were computed at the vertices (``values``,
// interpolated; merged: each light's share of the weight) and only their shadows are looked
// up here. ``sum`` holds what the other lights gave at the vertices (shade_terms).
void gather_cast_values(inout LightSum sum, vec4 values, vec3 position, vec3 normal) {
    for (int i = 0; i < CAST_LIGHTS; ++i) {
        float distance;
        vec3 to_light = cast_direction(i, position, normal, distance);
        float shadow = values[i] > 0.0 ? cast_term(i, position, normal, to_light, distance)
                                       : 1.0;
#ifdef COMBINE_MERGED
        sum.shadow -= values[i] * (1.0 - shadow);
#else
        add_value(sum, to_light, values[i], shadow, u_cast_color[i]);
#endif
    }
}
#endif

// The band coordinate (and the tint) of what the lights add up to: ``shade`` one value,
// ``rgb`` per channel (coloured max and sum) or the tint (ONE_BAND with LIGHT_COLORS).
void finish_lights(LightSum sum, vec3 normal, out float shade, out vec3 rgb) {
#ifdef COMBINE_MERGED
    float length_sum = length(sum.direction);
    float value = 0.0;
    rgb = vec3(1.0);
    if (sum.weight > 0.0 && length_sum > 0.0) {
        vec3 color = sum.color / sum.weight;
        value = shadowed(ramp_domain(dot(normal, sum.direction / length_sum)),
                         sum.shadow / sum.weight) * brightness(color);
        rgb = color / max(brightness(color), 1e-6);
    }
    shade = clamp(value, 0.0, 1.0);
#elif defined(COMBINE_KEY)
    shade = clamp(sum.shade, 0.0, 1.0);
    float strongest = brightness(sum.rgb);
    rgb = strongest > 0.0 ? sum.rgb / strongest : vec3(1.0);
#else
    shade = clamp(sum.shade, 0.0, 1.0);
    rgb = clamp(sum.rgb, 0.0, 1.0);
#endif
}

#ifdef PER_VERTEX
// The per-vertex path: ``vertex_shade`` and ``vertex_rgb`` are what the CPU combined at the
// vertices (core/shading/policies.py: the lights that cast no shadow; merged: every light,
// unshadowed, with its tint), ``cast_values`` the casting lights' own values there.
void vertex_lights(float vertex_shade, vec3 vertex_rgb, vec4 cast_values, vec3 position,
                   vec3 normal, out float shade, out vec3 rgb) {
    LightSum sum = no_light();
    sum.shade = vertex_shade;
    sum.rgb = vertex_rgb;
    sum.shadow = 1.0;
#if CAST_LIGHTS > 0
    gather_cast_values(sum, cast_values, position, normal);
#endif
#ifdef COMBINE_MERGED
    shade = clamp(shadowed(vertex_shade, sum.shadow), 0.0, 1.0);
    rgb = vertex_rgb;
#else
    finish_lights(sum, normal, shade, rgb);
#endif
}
#endif

// The one index formula (celviewer.core.ramp.ramp_index): i = min(floor(d * N), N - 1).
// texelFetch reads that texel exactly, so there is no filtering and no wrap at d = 1.
int ramp_index(float shade, int count) {
    return clamp(int(floor(clamp(shade, 0.0, 1.0) * float(count))), 0, count - 1);
}
