#version 330 core

// The article's outline (2.4.2): the wireframe of the back-facing triangles,
// depth-tested against the filled mesh, so only edges where a back face meets
// a front face (silhouettes and folds) survive.
//
// Only the back faces beside such an edge draw (from triangle adjacency): a back
// face whose three neighbours face away too lies behind the fill, apart from a
// sliver within the line width of the silhouette that its neighbours' quads
// cover already. Emitting three quads for every back face made the outline cost
// five to ten plain draws at a million triangles on llvmpipe.

#include "outline_edge.glsl"

layout(triangles_adjacency) in;
layout(triangle_strip, max_vertices = 36) out;

// Edge a-b of a back face can show beside the fill when the neighbour across it
// (vertex n) faces the camera, or when there is none (stored as the own opposite vertex).
bool visible_edge(vec2 a, vec2 n, vec2 b, vec4 clip_n, vec4 clip_own_opposite) {
    if (clip_n == clip_own_opposite) {
        return true;
    }
    return clip_n.w <= 0.0 || signed_area(a, n, b) > 0.0;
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
    if (signed_area(s0, s1, s2) > 0.0) {
        return;
    }
    // A back face beside the silhouette draws its whole wireframe, as the article's does;
    // the other back faces (all neighbours back-facing) draw nothing.
    bool e01 = visible_edge(s0, to_screen(n01), s1, n01, c2);
    bool e12 = visible_edge(s1, to_screen(n12), s2, n12, c0);
    bool e20 = visible_edge(s2, to_screen(n20), s0, n20, c1);
    if (!(e01 || e12 || e20)) {
        return;
    }
    emit_edge(c0, c1, c2);
    emit_edge(c1, c2, c0);
    emit_edge(c2, c0, c1);
}
