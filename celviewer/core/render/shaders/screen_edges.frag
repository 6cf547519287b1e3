#version 330 core

// Screen-space edges, step 1 (core/render/screen_edges.py): a pixel is on an edge where it
// and its right or upper neighbour differ: one of them shows the mesh and the other not
// (the silhouette), the view depth jumps by more than u_depth_share of the nearer depth, the
// normals turn by more than the angle whose cosine is u_normal_cos, or (u_materials) the
// material changes. The buffers are read as they were drawn, sample 0 of each pixel, never
// multisample-resolved (a resolved normal or material index is a blend of two surfaces).
// Writes the nearer surface's material's line colour, its width / 64 in alpha (0: none).

#ifdef MULTISAMPLED
uniform sampler2DMS u_normal;
uniform sampler2DMS u_material;
#else
uniform sampler2D u_normal;
uniform sampler2D u_material;
#endif
// row 0: each material's line colour by index + 1 (alpha: width / 64; 0: draws none)
uniform sampler2D u_colours;
uniform float u_depth_share;
uniform float u_normal_cos;
uniform bool u_materials;
uniform ivec2 u_size;

out vec4 f_color;

vec4 normal_at(ivec2 p) {
    return texelFetch(u_normal, p, 0);
}

float material_at(ivec2 p) {
    return texelFetch(u_material, p, 0).r;
}

// The nearer side's material where p and q are two sides of an edge, else -1.
float edge(ivec2 p, ivec2 q) {
    float mp = material_at(p);
    float mq = material_at(q);
    if (mp < 0.5 && mq < 0.5) {
        return -1.0;
    }
    if (mp < 0.5 || mq < 0.5) {
        return max(mp, mq);
    }
    vec4 np = normal_at(p);
    vec4 nq = normal_at(q);
    float nearer = np.w <= nq.w ? mp : mq;
    if (abs(np.w - nq.w) > u_depth_share * min(np.w, nq.w)) {
        return nearer;
    }
    if (dot(np.xyz, nq.xyz) < u_normal_cos) {
        return nearer;
    }
    if (u_materials && abs(mp - mq) > 0.5) {
        return nearer;
    }
    return -1.0;
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 size = u_size;
    float found = -1.0;
    if (p.x + 1 < size.x) {
        found = edge(p, p + ivec2(1, 0));
    }
    if (found < 0.0 && p.y + 1 < size.y) {
        found = edge(p, p + ivec2(0, 1));
    }
    if (found < 0.0) {
        f_color = vec4(0.0);
        return;
    }
    f_color = texelFetch(u_colours, ivec2(int(found + 0.5), 0), 0);
}
