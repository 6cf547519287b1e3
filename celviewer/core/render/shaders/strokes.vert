#version 330 core

// Strokes (core/render/strokes.py): each edge's two points with the width each is drawn at
// (taper and width curve applied on the CPU) and, for one-sided lines, the point of its face
// the quad faces away from.

uniform mat4 u_view_projection;

in vec3 in_position;
in float in_width;
in vec3 in_inside;

out float v_width_vertex;
out vec4 v_inside_clip;

void main() {
    gl_Position = u_view_projection * vec4(in_position, 1.0);
    v_width_vertex = in_width;
    v_inside_clip = u_view_projection * vec4(in_inside, 1.0);
}
