#version 330 core

uniform mat4 u_view_projection;

in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in vec4 in_color;
in float in_shade;

out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
out float v_shade;

void main() {
    v_position = in_position;
    v_normal = in_normal;
    v_uv = in_uv;
    v_color = in_color;
    v_shade = in_shade;
    gl_Position = u_view_projection * vec4(in_position, 1.0);
}
