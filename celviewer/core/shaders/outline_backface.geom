#version 330 core

// The article's outline (2.4.2): the wireframe of the back-facing triangles,
// depth-tested against the filled mesh, so only edges where a back face meets
// a front face (silhouettes and folds) survive.

#include "outline_edge.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 12) out;

void main() {
    vec4 c0 = gl_in[0].gl_Position;
    vec4 c1 = gl_in[1].gl_Position;
    vec4 c2 = gl_in[2].gl_Position;
    if (behind_camera(c0, c1, c2)) {
        return;
    }
    vec2 s0 = to_screen(c0);
    vec2 s1 = to_screen(c1);
    vec2 s2 = to_screen(c2);
    if (signed_area(s0, s1, s2) > 0.0) {
        return;
    }
    emit_edge(c0, c1, s2);
    emit_edge(c1, c2, s0);
    emit_edge(c2, c0, s1);
}
