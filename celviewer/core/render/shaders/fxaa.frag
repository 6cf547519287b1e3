#version 330
// A short FXAA (after Lottes' FXAA 3.11 "console" variant): find pixels whose 3x3 luma
// contrast marks an edge, estimate the edge's direction from the four diagonal
// neighbours and blend along it. Every other pixel is copied exactly (texelFetch), so
// flat cel bands stay bit-identical and only edges change.
uniform sampler2D u_image;
out vec4 f_color;

const vec3 LUMA = vec3(0.299, 0.587, 0.114);
const float EDGE_MIN = 1.0 / 24.0;   // below this contrast nothing is an edge
const float EDGE_SCALE = 1.0 / 8.0;  // ... nor below this share of the local maximum
const float SPAN_MAX = 8.0;

float luma_at(ivec2 p, ivec2 size) {
    return dot(texelFetch(u_image, clamp(p, ivec2(0), size - 1), 0).rgb, LUMA);
}

void main() {
    ivec2 size = textureSize(u_image, 0);
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 centre = texelFetch(u_image, p, 0);
    float m = dot(centre.rgb, LUMA);
    float nw = luma_at(p + ivec2(-1, 1), size), ne = luma_at(p + ivec2(1, 1), size);
    float sw = luma_at(p + ivec2(-1, -1), size), se = luma_at(p + ivec2(1, -1), size);
    float n = luma_at(p + ivec2(0, 1), size), s = luma_at(p + ivec2(0, -1), size);
    float e = luma_at(p + ivec2(1, 0), size), w = luma_at(p + ivec2(-1, 0), size);
    float low = min(m, min(min(min(nw, ne), min(sw, se)), min(min(n, s), min(e, w))));
    float high = max(m, max(max(max(nw, ne), max(sw, se)), max(max(n, s), max(e, w))));
    if (high - low < max(EDGE_MIN, high * EDGE_SCALE)) {
        f_color = centre;
        return;
    }
    vec2 texel = 1.0 / vec2(size);
    vec2 uv = (vec2(p) + 0.5) * texel;
    vec2 direction = vec2(-((nw + ne) - (sw + se)), (nw + sw) - (ne + se));
    float reduce = max((nw + ne + sw + se) * (0.25 / 8.0), 1.0 / 128.0);
    float scale = 1.0 / (min(abs(direction.x), abs(direction.y)) + reduce);
    direction = clamp(direction * scale, -SPAN_MAX, SPAN_MAX) * texel;
    vec4 inner = 0.5 * (texture(u_image, uv - direction / 6.0)
                        + texture(u_image, uv + direction / 6.0));
    vec4 outer = 0.5 * inner + 0.25 * (texture(u_image, uv - direction * 0.5)
                                       + texture(u_image, uv + direction * 0.5));
    float outer_luma = dot(outer.rgb, LUMA);
    f_color = (outer_luma < low || outer_luma > high) ? inner : outer;
}
