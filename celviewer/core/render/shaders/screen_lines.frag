#version 330 core

// Screen-space edges, step 2 (core/render/screen_edges.py): a pixel is drawn in a line's
// colour where an edge pixel of step 1 lies within (width - 1) / 2 pixels of it, the edge's
// own width (so a 1 px line is the edge pixels themselves, 3 px one pixel either side).

uniform sampler2D u_edges;
uniform int u_reach;  // the widest line's reach in pixels

out vec4 f_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(u_edges, 0);
    float best = 1e9;
    vec3 colour = vec3(0.0);
    for (int dy = -u_reach; dy <= u_reach; ++dy) {
        for (int dx = -u_reach; dx <= u_reach; ++dx) {
            ivec2 q = p + ivec2(dx, dy);
            if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) {
                continue;
            }
            vec4 e = texelFetch(u_edges, q, 0);
            if (e.a <= 0.0) {
                continue;
            }
            float distance = length(vec2(dx, dy));
            float reach = max(e.a * 64.0 - 1.0, 0.0) * 0.5 + 0.01;
            if (distance <= reach && distance < best) {
                best = distance;
                colour = e.rgb;
            }
        }
    }
    if (best > 1e8) {
        discard;
    }
    f_color = vec4(colour, 1.0);
}
