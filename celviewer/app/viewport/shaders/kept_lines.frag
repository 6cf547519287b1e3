#version 330
// The kept outline and lines of a light drag's view (kept_lines.py), laid over the fill:
// the layer was drawn over transparent black, so its alpha is the lines' coverage.
uniform sampler2D u_layer;
out vec4 out_color;
void main() {
    out_color = texelFetch(u_layer, ivec2(gl_FragCoord.xy), 0);
}
