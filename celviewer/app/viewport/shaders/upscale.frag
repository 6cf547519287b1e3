#version 330
// A moving frame drawn at a reduced resolution (reduced_resolution.py), filtered up to the
// viewport's pixels.
uniform sampler2D u_frame;
uniform vec2 u_size;
out vec4 out_color;
void main() {
    out_color = texture(u_frame, gl_FragCoord.xy / u_size);
}
