#version 330 core

// Line types beside the silhouette (core/render/lines.py): one GL_LINES_ADJACENCY
// primitive per edge, (opposite vertex of face 1, a, b, opposite vertex of face 2),
// with face 1 = (a, b, c1) and face 2 = (b, a, c2) in their winding. Facing is tested
// in screen space as the silhouette does, then the edge becomes a quad of exactly
// u_width pixels with square caps, so consecutive edges join without gaps.

#include "outline_edge.glsl"

// LINE_CREASE: both faces face the camera; LINE_MATERIAL: either does; LINE_BOUNDARY:
// always, the quad outside the face as the silhouette draws open edges; LINE_INTERSECTION:
// always. The codes are generated (core/render/shader_constants.py).
uniform int u_kind;

layout(lines_adjacency) in;
layout(triangle_strip, max_vertices = 12) out;

void emit_centred(vec4 clip_a, vec4 clip_b) {
    vec2 a = to_screen(clip_a);
    vec2 b = to_screen(clip_b);
    vec2 along = b - a;
    float len = length(along);
    float za = clip_a.z / clip_a.w;
    float zb = clip_b.z / clip_b.w;
    if (len < 1e-6) {
        along = vec2(1.0, 0.0);  // an edge seen end-on still draws its square dot
    } else {
        along /= len;
        // The caps continue the edge's depth slope: depth held at za over the cap would tilt
        // the whole quad behind the surface near the nearer end (seen on a box's corners).
        float slope = (zb - za) * (u_width * 0.5) / len;
        za -= slope;
        zb += slope;
    }
    float fringe = u_aa_pass != AA_PASS_OFF ? 0.5 : 0.0;  // outline_edge.glsl
    vec2 half_side = vec2(-along.y, along.x) * (u_width * 0.5 + fringe);
    vec2 cap = along * (u_width * 0.5 + fringe);
    vec2 at_plus = vec2(-fringe, u_width + fringe);
    vec2 at_start = vec2(-fringe, len + u_width + fringe);
    emit_screen(a - cap + half_side, za, vec4(at_plus, at_start));
    emit_screen(a - cap - half_side, za, vec4(at_plus.yx, at_start));
    emit_screen(b + cap + half_side, zb, vec4(at_plus, at_start.yx));
    emit_screen(b + cap - half_side, zb, vec4(at_plus.yx, at_start.yx));
    EndPrimitive();
}

void main() {
    vec4 c1 = gl_in[0].gl_Position;
    vec4 a = gl_in[1].gl_Position;
    vec4 b = gl_in[2].gl_Position;
    vec4 c2 = gl_in[3].gl_Position;
    if (a.w <= 0.0 || b.w <= 0.0) {
        return;
    }
    if (u_kind == LINE_INTERSECTION) {
        emit_centred(a, b);
        return;
    }
    if (u_kind == LINE_BOUNDARY) {
        if (c1.w > 0.0) {
            emit_edge(a, b, c1);
        }
        return;
    }
    if (c1.w <= 0.0 || c2.w <= 0.0) {
        return;
    }
    vec2 sa = to_screen(a);
    vec2 sb = to_screen(b);
    bool front1 = signed_area(sa, sb, to_screen(c1)) > 0.0;
    bool front2 = signed_area(sb, sa, to_screen(c2)) > 0.0;
    if ((u_kind == LINE_CREASE && front1 && front2)
        || (u_kind == LINE_MATERIAL && (front1 || front2))) {
        emit_centred(a, b);
    }
}
