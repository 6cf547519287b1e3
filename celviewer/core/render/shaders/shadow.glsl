// Cast shadows (issue 24): the shadow term of a casting light at a surface point, read from
// that light's tiles in the shadow atlas (core/render/shadow_maps.py: one tile for a
// directional light or a positional light seen from outside the mesh, six for a cube).
// Compiled in with CAST_LIGHTS > 0; SHADOW_SOFT filters the edge over u_shadow_softness
// pixels of the picture (a disc of that many pixels' worth of shadow-map texels).
//
// Acne and leaks: the point looked up is moved off its surface before the test, along its
// normal by u_shadow_bias texels (the normal offset) and toward the light by as many texels
// times the slope (tan of the angle between normal and light, capped), the depth error of
// one texel of a sloped surface. A texel's world size is the tile's (a perspective tile's
// grows with the distance from the light), so the bias holds at any map size and distance.

#if CAST_LIGHTS > 0
uniform sampler2DShadow u_shadow_atlas;
// world -> (atlas u, atlas v, depth, w) of each tile (the tile's viewport folded in)
uniform mat4 u_shadow_matrix[MAX_SHADOW_TILES];
// the tile's rectangle in the atlas, inset by half a texel: u0, v0, u1, v1
uniform vec4 u_shadow_rect[MAX_SHADOW_TILES];
// x: the world size of one of the tile's texels (a perspective tile: at unit distance);
// y: 1 for a perspective tile
uniform vec2 u_shadow_texel[MAX_SHADOW_TILES];
// one atlas texel in atlas coordinates
uniform vec2 u_shadow_step;
uniform float u_shadow_bias;
uniform float u_shadow_softness;
// The world size of the pixel being shaded (SHADOW_SOFT: mesh.frag sets it, once, where
// derivatives are defined).
float shadow_pixel = 0.0;
// VRM 0.x MToon's _ReceiveShadowRate: how much of the shadow this material takes
uniform float u_shadow_receive;

// The steepest slope the bias follows: past it (grazing light) the point is nearly unlit
// anyway, and a larger push would lift shadows off the surfaces they fall on.
const float SHADOW_SLOPE_CAP = 4.0;

#ifdef SHADOW_SOFT
// A Poisson disc of radius 1 (12 taps); each tap is a bilinear 2x2 comparison.
const vec2 SHADOW_DISC[12] = vec2[](
    vec2(-0.326, -0.406), vec2(-0.840, -0.074), vec2(-0.696, 0.457), vec2(-0.203, 0.621),
    vec2(0.962, -0.195), vec2(0.473, -0.480), vec2(0.519, 0.767), vec2(0.185, -0.893),
    vec2(0.507, 0.064), vec2(0.896, 0.412), vec2(-0.322, -0.933), vec2(-0.792, -0.598));
#endif

// The cube face (shadow_maps.CUBE_AXES order) a direction from the light falls on.
int cube_face(vec3 from_light) {
    vec3 size = abs(from_light);
    if (size.x >= size.y && size.x >= size.z) {
        return from_light.x >= 0.0 ? 0 : 1;
    }
    if (size.y >= size.z) {
        return from_light.y >= 0.0 ? 2 : 3;
    }
    return from_light.z >= 0.0 ? 4 : 5;
}

// 1 lit, 0 in shadow, between at a soft edge. ``to_light``: unit vector toward the light;
// ``distance``: to a positional light (1 for a directional one).
float tile_shadow(int tile, vec3 position, vec3 normal, vec3 to_light, float distance) {
    vec2 texel_size = u_shadow_texel[tile];
    float texel = texel_size.x * (texel_size.y > 0.5 ? distance : 1.0);
    float cosine = clamp(abs(dot(normal, to_light)), 1e-3, 1.0);
    float slope = min(sqrt(1.0 - cosine * cosine) / cosine, SHADOW_SLOPE_CAP);
    float reach = u_shadow_bias * texel;
#ifdef SHADOW_SOFT
    // the filter's radius in the tile's texels (at most a tile's eighth), and the slope's
    // error grows with it: it compares depths that far away
    float radius = min(u_shadow_softness * shadow_pixel / texel,
                       0.125 / max(u_shadow_step.x, u_shadow_step.y));
    float spread = 1.0 + radius;
#else
    float spread = 1.0;
#endif
    vec3 moved = position + normal * reach + to_light * (reach * slope * spread);
    vec4 clip = u_shadow_matrix[tile] * vec4(moved, 1.0);
    if (clip.w <= 0.0) {
        return 1.0;
    }
    vec3 coord = clip.xyz / clip.w;
    if (coord.z >= 1.0) {
        return 1.0;  // past the far plane: beyond the light's radius
    }
    vec4 rect = u_shadow_rect[tile];
#ifdef SHADOW_SOFT
    float lit = 0.0;
    for (int k = 0; k < 12; ++k) {
        vec2 at = clamp(coord.xy + SHADOW_DISC[k] * u_shadow_step * radius, rect.xy, rect.zw);
        lit += texture(u_shadow_atlas, vec3(at, coord.z));
    }
    return lit / 12.0;
#else
    // hard, as toon shadows are: the bilinear comparison thresholded, so the edge runs
    // smoothly between texels instead of in their steps
    float lit = texture(u_shadow_atlas, vec3(clamp(coord.xy, rect.xy, rect.zw), coord.z));
    return lit >= 0.5 ? 1.0 : 0.0;
#endif
}

// The shadow term of a casting light whose tiles start at ``tiles.x`` (``tiles.y`` of them:
// one, or CUBE_FACES for a cube), taken by the material as much as it receives shadows.
float light_shadow(ivec2 tiles, vec3 position, vec3 normal, vec3 to_light, vec3 from_light,
                   float distance) {
    int tile = tiles.x + (tiles.y == CUBE_FACES ? cube_face(from_light) : 0);
    return mix(1.0, tile_shadow(tile, position, normal, to_light, distance), u_shadow_receive);
}
#endif
