#version 330 core

// One edge of a stroke as a quad whose width runs from the width at its first point to the
// width at its second (core/render/strokes.py): a tapered stroke narrows to nothing at its
// ends. Centred on the edge (line types), or outside the face as the silhouette draws it
// (u_one_sided). The caps reach half the width at each end and continue the edge's depth
// slope, as lines.geom's, so the edges of a stroke join without gaps.

#include "outline_edge.glsl"

uniform bool u_one_sided;

layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;

in float v_width_vertex[];
in vec4 v_inside_clip[];

void main() {
    vec4 clip_a = gl_in[0].gl_Position;
    vec4 clip_b = gl_in[1].gl_Position;
    float wa = v_width_vertex[0];
    float wb = v_width_vertex[1];
    if (clip_a.w <= 0.0 || clip_b.w <= 0.0 || max(wa, wb) <= 0.0) {
        return;
    }
    vec2 a = to_screen(clip_a);
    vec2 b = to_screen(clip_b);
    vec2 along = b - a;
    float len = length(along);
    float za = clip_a.z / clip_a.w;
    float zb = clip_b.z / clip_b.w;
    float fringe = u_aa_pass != AA_PASS_OFF ? 0.5 : 0.0;  // outline_edge.glsl
    float cap_a = wa * 0.5 + fringe;
    float cap_b = wb * 0.5 + fringe;
    if (len < 1e-6) {
        along = vec2(1.0, 0.0);
    } else {
        along /= len;
        float slope = (zb - za) / len;
        za -= slope * cap_a;
        zb += slope * cap_b;
    }
    vec2 side = vec2(-along.y, along.x);
    float total = len + cap_a + cap_b - 2.0 * fringe;
    vec2 at_a = vec2(-fringe, total + fringe);  // (to the starting cap, to the ending)
    vec2 at_b = at_a.yx;
    if (u_one_sided) {
        vec2 inside = to_screen(v_inside_clip[0]);
        if (dot(side, inside - a) > 0.0) {
            side = -side;
        }
        // outer side at the width (plus the fringe), inner half a pixel into the fill (less
        // where the stroke narrows below a pixel, so a tapered end ends)
        float inner_a = 0.5 * min(wa, 1.0);
        float inner_b = 0.5 * min(wb, 1.0);
        emit_screen(a - along * cap_a + side * (wa + fringe), za,
                    vec4(-fringe, wa + fringe, at_a));
        emit_screen(a - along * cap_a - side * inner_a, za, vec4(wa + inner_a, -inner_a, at_a));
        emit_screen(b + along * cap_b + side * (wb + fringe), zb,
                    vec4(-fringe, wb + fringe, at_b));
        emit_screen(b + along * cap_b - side * inner_b, zb, vec4(wb + inner_b, -inner_b, at_b));
    } else {
        emit_screen(a - along * cap_a + side * (wa * 0.5 + fringe), za,
                    vec4(-fringe, wa + fringe, at_a));
        emit_screen(a - along * cap_a - side * (wa * 0.5 + fringe), za,
                    vec4(wa + fringe, -fringe, at_a));
        emit_screen(b + along * cap_b + side * (wb * 0.5 + fringe), zb,
                    vec4(-fringe, wb + fringe, at_b));
        emit_screen(b + along * cap_b - side * (wb * 0.5 + fringe), zb,
                    vec4(wb + fringe, -fringe, at_b));
    }
    EndPrimitive();
}
