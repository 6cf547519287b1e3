#version 330 core
// One program per configuration: the renderer inserts the #defines of a
// MeshVariant (programs.py) after the version line, so each variant fetches and
// interpolates only what its fragment shader reads. On llvmpipe the vertex stage
// runs on one thread, and at a million triangles every varying counts.

uniform mat4 u_view_projection;

in vec3 in_position;
#ifdef EDGE_BUFFERS
uniform mat4 u_view;
out vec3 v_view_position;
#endif
#ifdef POSITION_VARYING
out vec3 v_position;
#endif
#if defined(LIT) && (!defined(PER_VERTEX) || CAST_LIGHTS > 0) && !defined(FACE_NORMALS)
in vec3 in_normal;
out vec3 v_normal;
#ifdef TANGENTS
in vec4 in_tangent;
out vec4 v_tangent;
#endif
#endif
#ifdef PER_VERTEX
#ifdef LIGHT_COLORS
in vec3 in_shade_rgb;
out vec3 v_shade_rgb;
#endif
#if !defined(LIGHT_COLORS) || defined(ONE_BAND)
in float in_shade;
out float v_shade;
#endif
#if CAST_LIGHTS > 0
in vec4 in_light_values;
out vec4 v_light_values;
#endif
#ifdef VIEW_TERMS
in vec2 in_view_terms;
out vec2 v_view_terms;
#endif
#endif
#ifdef USES_UV
in vec2 in_uv;
out vec2 v_uv;
#endif
#ifdef VERTEX_COLOR
in vec4 in_color;
out vec4 v_color;
#endif

#if CAST_LIGHTS > 0 && defined(SHADOW_AT_VERTICES)
// A draft shadow map is looked up here, once a vertex (cast_lights.glsl).
#include "cast_lights.glsl"
out float v_cast_shadow[CAST_LIGHTS];
#endif

void main() {
#if CAST_LIGHTS > 0 && defined(SHADOW_AT_VERTICES)
#ifdef FACE_NORMALS
    vec3 normal = vec3(0.0);  // the bias then moves the point toward the light alone
#else
    vec3 normal = normalize(in_normal);
#endif
    for (int i = 0; i < CAST_LIGHTS; ++i) {
        float distance;
        vec3 to_light = cast_direction(i, in_position, normal, distance);
        v_cast_shadow[i] = cast_shadow(i, in_position, normal, to_light, distance);
    }
#endif
#if defined(LIT) && (!defined(PER_VERTEX) || CAST_LIGHTS > 0) && !defined(FACE_NORMALS)
    v_normal = in_normal;
#ifdef TANGENTS
    v_tangent = in_tangent;
#endif
#endif
#ifdef PER_VERTEX
#ifdef LIGHT_COLORS
    v_shade_rgb = in_shade_rgb;
#endif
#if !defined(LIGHT_COLORS) || defined(ONE_BAND)
    v_shade = in_shade;
#endif
#if CAST_LIGHTS > 0
    v_light_values = in_light_values;
#endif
#ifdef VIEW_TERMS
    v_view_terms = in_view_terms;
#endif
#endif
#ifdef USES_UV
    v_uv = in_uv;
#endif
#ifdef VERTEX_COLOR
    v_color = in_color;
#endif
#ifdef POSITION_VARYING
    v_position = in_position;
#endif
#ifdef EDGE_BUFFERS
    v_view_position = (u_view * vec4(in_position, 1.0)).xyz;
#endif
    gl_Position = u_view_projection * vec4(in_position, 1.0);
}
