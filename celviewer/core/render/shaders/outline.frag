#version 330 core

uniform vec4 u_outline_color;

out vec4 f_color;

void main() {
    f_color = u_outline_color;
}
