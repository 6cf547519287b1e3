// Screen-space thick edges. glLineWidth > 1 fails in forward-compatible contexts
// (every window moderngl-window opens, and all of macOS), so edges are expanded
// into quads here: exact widths in any context.

uniform vec2 u_viewport;
uniform float u_width;
// Pulls the lines slightly toward the camera so they win against the fill at
// the silhouette, where both have the same depth.
uniform float u_depth_bias;
// Analytic anti-aliasing (core/render/edge_aa.py): AA_PASS_OFF, the quads as they always
// were; AA_PASS_COVERAGE and AA_PASS_COLOUR are its two passes, whose quads reach half a
// pixel further (emit_edge_covered).
uniform int u_aa_pass;
// NDC depth pulled off the strip of an anti-aliased edge quad whose pixels the edge crosses
// (their centres within half a pixel of it): there an MSAA picture sees the line through
// the samples on the edge's own side, while the one depth test at a pixel centre may meet
// a surface just in front of the edge (a plate set into a recess behind its rim) and drop
// the pixel: a dashed line.
uniform float u_straddle_pull;
// Pixels from the quad's line's sides, positive inside: x, y across (outer and inner side),
// z, w along (the starting and the ending cap); outline.frag turns them into the share of
// the pixel the line covers.
noperspective out vec4 v_sides;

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

void emit_screen(vec2 pixel, float ndc_depth, vec4 sides) {
    v_sides = sides;
#ifdef ALPHA_MASK
    v_uv = emit_uv;
#endif
    gl_Position = vec4(pixel / u_viewport * 2.0 - 1.0, ndc_depth - u_depth_bias, 1.0);
    EmitVertex();
}

// NDC depth at screen point p of the plane through three screen points with depths.
float plane_depth(vec2 p, vec3 a, vec3 b, vec3 c) {
    vec2 ab = b.xy - a.xy, ac = c.xy - a.xy;
    float det = ab.x * ac.y - ac.x * ab.y;
    if (abs(det) < 1e-6) {
        return a.z;
    }
    vec2 d = p - a.xy;
    float u = (d.x * ac.y - ac.x * d.y) / det;
    float v = (ab.x * d.y - d.x * ab.y) / det;
    return a.z + u * (b.z - a.z) + v * (c.z - a.z);
}

// The anti-aliased quad (both passes of edge_aa.py): what a pixel sees of the line is
// 0 .. u_width across (the fill's own silhouette at 0 hides the inner half pixel, as in
// an MSAA picture) and u_width longer than the edge; the quad reaches half a pixel beyond
// that on every side so partly covered pixels get a fragment. The inner half pixel lies
// over the fill of the edge's own triangle, which near a silhouette is far nearer the
// camera than the edge (a grazing surface), so that strip takes the triangle's depth
// (an MSAA picture resolves the same pixels per sample).
void emit_edge_covered(vec4 clip_a, vec4 clip_b, vec3 own_a, vec3 own_b, vec3 own_c,
                       vec2 along, vec2 outward, float len) {
    vec2 a = own_a.xy, b = own_b.xy;
    vec2 cap = along * (u_width * 0.5 + 0.5);
    vec2 outer = outward * (u_width + 0.5);
    vec2 straddle = outward * 0.5;
    vec2 inner = -outward * 0.5;
    vec2 across_outer = vec2(-0.5, u_width + 0.5);  // (to the outer side, to the fill's)
    vec2 across_straddle = vec2(u_width - 0.5, 0.5);
    vec2 across_edge = vec2(u_width, 0.0);
    vec2 across_inner = vec2(u_width + 0.5, -0.5);
    vec2 at_start = vec2(-0.5, len + u_width + 0.5);  // (to the starting cap, to the ending)
    float pull = u_straddle_pull;
    EMIT_UV(clip_a);
    emit_screen(a - cap + outer, own_a.z, vec4(across_outer, at_start));
    emit_screen(a - cap + straddle, own_a.z, vec4(across_straddle, at_start));
    EMIT_UV(clip_b);
    emit_screen(b + cap + outer, own_b.z, vec4(across_outer, at_start.yx));
    emit_screen(b + cap + straddle, own_b.z, vec4(across_straddle, at_start.yx));
    EndPrimitive();
    EMIT_UV(clip_a);
    emit_screen(a - cap + straddle, own_a.z - pull, vec4(across_straddle, at_start));
    emit_screen(a - cap, own_a.z - pull, vec4(across_edge, at_start));
    EMIT_UV(clip_b);
    emit_screen(b + cap + straddle, own_b.z - pull, vec4(across_straddle, at_start.yx));
    emit_screen(b + cap, own_b.z - pull, vec4(across_edge, at_start.yx));
    EndPrimitive();
    EMIT_UV(clip_a);
    emit_screen(a - cap, own_a.z - pull, vec4(across_edge, at_start));
    emit_screen(a - cap + inner, plane_depth(a - cap + inner, own_a, own_b, own_c) - pull,
                vec4(across_inner, at_start));
    EMIT_UV(clip_b);
    emit_screen(b + cap, own_b.z - pull, vec4(across_edge, at_start.yx));
    emit_screen(b + cap + inner, plane_depth(b + cap + inner, own_a, own_b, own_c) - pull,
                vec4(across_inner, at_start.yx));
    EndPrimitive();
}

// A quad along edge a-b that extends u_width pixels to the side away from
// `clip_inside` (the third corner of the triangle the edge belongs to), so the visible width
// of the line outside the silhouette is exactly u_width. Half a pixel reaches
// inward so the line meets the fill without a gap; the ends are extended to
// close the notches between consecutive edges.
void emit_edge(vec4 clip_a, vec4 clip_b, vec4 clip_inside) {
    vec2 inside = to_screen(clip_inside);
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
    float za = clip_a.z / clip_a.w;
    float zb = clip_b.z / clip_b.w;
    if (u_aa_pass != AA_PASS_OFF) {
        emit_edge_covered(clip_a, clip_b, vec3(a, za), vec3(b, zb),
                          vec3(inside, clip_inside.z / clip_inside.w), along, outward, len);
        return;
    }
    vec2 cap = along * (u_width * 0.5);
    vec2 outer = outward * u_width;
    vec2 inner = -outward * 0.5;
    EMIT_UV(clip_a);
    emit_screen(a - cap + outer, za, vec4(0.0));
    emit_screen(a - cap + inner, za, vec4(0.0));
    EMIT_UV(clip_b);
    emit_screen(b + cap + outer, zb, vec4(0.0));
    emit_screen(b + cap + inner, zb, vec4(0.0));
    EndPrimitive();
}
