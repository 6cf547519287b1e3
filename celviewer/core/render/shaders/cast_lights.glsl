// The lights that cast a shadow (CAST_LIGHTS > 0), of either kind, and their shadow terms:
// read by lighting.glsl in the fragment stage and, for a draft map, by mesh.vert.
//
// SHADOW_AT_VERTICES: the frame's shadow map is a draft (a moving frame's, drawn where a
// light moved: core/render/shadow_pass.py), looked up at the vertices and the shadow term
// interpolated over each face: far fewer lookups than pixels on llvmpipe, and the still
// frame after the drag looks its whole map up per pixel again.

#include "shadow.glsl"

#if CAST_LIGHTS > 0
// xyz: direction toward the light (w = 0) or position (w = 1)
uniform vec4 u_cast[CAST_LIGHTS];
uniform float u_cast_radius[CAST_LIGHTS];
uniform vec3 u_cast_color[CAST_LIGHTS];
// the light's first tile in the shadow atlas and how many (1, or 6 for a cube)
uniform ivec2 u_cast_tiles[CAST_LIGHTS];

// Cast light ``i``'s shadow term at a point, ``to_light`` the unit vector toward it and
// ``distance`` the distance to a positional light (1 for a directional one).
float cast_shadow(int i, vec3 position, vec3 normal, vec3 to_light, float distance) {
    return light_shadow(u_cast_tiles[i], position, normal, to_light, -to_light, distance);
}

// The unit vector from ``position`` toward cast light ``i`` and its distance (1 for a
// directional light; at a positional light itself, ``normal``).
vec3 cast_direction(int i, vec3 position, vec3 normal, out float distance) {
    distance = 1.0;
    if (u_cast[i].w < 0.5) {
        return u_cast[i].xyz;
    }
    vec3 offset = u_cast[i].xyz - position;
    distance = length(offset);
    return distance > 0.0 ? offset / distance : normal;
}
#endif
