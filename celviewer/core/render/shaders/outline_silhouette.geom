#version 330 core

// The article's rule (2.4.1) taken literally: a line along every edge between a
// front-facing and a back-facing triangle (and along open boundaries), found
// with triangle adjacency instead of drawing every back face.

#include "outline_edge.glsl"

layout(triangles_adjacency) in;
layout(triangle_strip, max_vertices = 36) out;

// Set when boundary lines draw the open edges in a style of their own, or are off
// (core/render/lines.py).
uniform bool u_skip_open_edges;

// True when the neighbour across edge a-b (vertex n) faces away, or is missing:
// a missing neighbour is stored as the triangle's own opposite vertex.
bool silhouette_edge(vec2 a, vec2 n, vec2 b, vec4 clip_n, vec4 clip_own_opposite) {
    if (clip_n == clip_own_opposite) {
        return !u_skip_open_edges;
    }
    return clip_n.w <= 0.0 || signed_area(a, n, b) <= 0.0;
}

void main() {
    vec4 c0 = gl_in[0].gl_Position;
    vec4 n01 = gl_in[1].gl_Position;
    vec4 c1 = gl_in[2].gl_Position;
    vec4 n12 = gl_in[3].gl_Position;
    vec4 c2 = gl_in[4].gl_Position;
    vec4 n20 = gl_in[5].gl_Position;
    if (behind_camera(c0, c1, c2)) {
        return;
    }
    vec2 s0 = to_screen(c0);
    vec2 s1 = to_screen(c1);
    vec2 s2 = to_screen(c2);
    if (signed_area(s0, s1, s2) <= 0.0) {
        return;
    }
    if (silhouette_edge(s0, to_screen(n01), s1, n01, c2)) {
        emit_edge(c0, c1, c2);
    }
    if (silhouette_edge(s1, to_screen(n12), s2, n12, c0)) {
        emit_edge(c1, c2, c0);
    }
    if (silhouette_edge(s2, to_screen(n20), s0, n20, c1)) {
        emit_edge(c2, c0, c1);
    }
}
