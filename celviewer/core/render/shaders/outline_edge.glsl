// Screen-space thick edges. glLineWidth > 1 fails in forward-compatible contexts
// (every window moderngl-window opens, and all of macOS), so edges are expanded
// into quads here: exact widths in any context.

uniform vec2 u_viewport;
uniform float u_width;
// Pulls the lines slightly toward the camera so they win against the fill at
// the silhouette, where both have the same depth.
uniform float u_depth_bias;

#ifdef ALPHA_MASK
// The uv of each corner, so a MASK material's lines can stop at its holes: an edge's quad
// carries the uvs of the edge's ends across its width.
in vec2 v_uv_vertex[];
out vec2 v_uv;
vec2 emit_uv;

vec2 corner_uv(vec4 clip) {
    return clip == gl_in[0].gl_Position ? v_uv_vertex[0]
         : clip == gl_in[2].gl_Position ? v_uv_vertex[2] : v_uv_vertex[4];
}
#define EMIT_UV(clip) emit_uv = corner_uv(clip)
#else
#define EMIT_UV(clip)
#endif

vec2 to_screen(vec4 clip) {
    return (clip.xy / clip.w * 0.5 + 0.5) * u_viewport;
}

// Twice the signed screen area; positive for counter-clockwise (front-facing) triangles.
float signed_area(vec2 a, vec2 b, vec2 c) {
    return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
}

bool behind_camera(vec4 a, vec4 b, vec4 c) {
    return a.w <= 0.0 || b.w <= 0.0 || c.w <= 0.0;
}

void emit_screen(vec2 pixel, float ndc_depth) {
#ifdef ALPHA_MASK
    v_uv = emit_uv;
#endif
    gl_Position = vec4(pixel / u_viewport * 2.0 - 1.0, ndc_depth - u_depth_bias, 1.0);
    EmitVertex();
}

// A quad along edge a-b that extends u_width pixels to the side away from
// `inside` (a point of the triangle the edge belongs to), so the visible width
// of the line outside the silhouette is exactly u_width. Half a pixel reaches
// inward so the line meets the fill without a gap; the ends are extended to
// close the notches between consecutive edges.
void emit_edge(vec4 clip_a, vec4 clip_b, vec2 inside) {
    vec2 a = to_screen(clip_a);
    vec2 b = to_screen(clip_b);
    vec2 along = b - a;
    float len = length(along);
    if (len < 1e-6) {
        return;
    }
    along /= len;
    vec2 outward = vec2(-along.y, along.x);
    if (dot(outward, inside - a) > 0.0) {
        outward = -outward;
    }
    vec2 cap = along * (u_width * 0.5);
    vec2 outer = outward * u_width;
    vec2 inner = -outward * 0.5;
    float za = clip_a.z / clip_a.w;
    float zb = clip_b.z / clip_b.w;
    EMIT_UV(clip_a);
    emit_screen(a - cap + outer, za);
    emit_screen(a - cap + inner, za);
    EMIT_UV(clip_b);
    emit_screen(b + cap + outer, zb);
    emit_screen(b + cap + inner, zb);
    EndPrimitive();
}
