#version 330 core

// The inverted hull: the back faces of a copy of the mesh pushed out along the
// smooth (welded) normals, so split normals at creases leave no cracks.

uniform mat4 u_view_projection;
uniform bool u_screen_units;
uniform float u_width;        // pixels, when u_screen_units
uniform float u_world_width;  // unit-sphere units otherwise
uniform vec2 u_viewport;

in vec3 in_position;
in vec3 in_smooth_normal;
#if defined(ALPHA_MASK) || defined(MTOON_UV)
in vec2 in_uv;
out vec2 v_uv;
#endif

#ifdef MTOON_OUTLINE
// MToon's outline (VRMC_materials_mtoon-1.0, "Outline"): the hull pushed out by
// outlineWidthFactor, in metres of the model (world: u_model_scale unit-sphere units a metre)
// or as a share of the picture's height (screen: an offset that grows with the distance, so
// its projection is the factor times the height), times the width texture's green channel.
uniform bool u_world_factor;
uniform float u_width_factor;
uniform float u_model_scale;
uniform float u_projection_y;   // the projection's [1][1]: cot(fov / 2), or 1 / half height
#ifdef OUTLINE_WIDTH_MAP
uniform sampler2D u_outline_width_map;
#endif
#endif

void main() {
#if defined(ALPHA_MASK) || defined(MTOON_UV)
    v_uv = in_uv;
#endif
#ifdef MTOON_OUTLINE
    vec3 offset = in_smooth_normal * u_width_factor;
#ifdef OUTLINE_WIDTH_MAP
    offset *= textureLod(u_outline_width_map, in_uv, 0.0).g;
#endif
    if (u_world_factor) {
        offset *= u_model_scale;
    } else {
        // w / P[1][1] is half the view's height at the vertex's depth: the factor is a
        // share of the whole height (three-vrm draws 1.0's factor as a share of half)
        offset *= 2.0 * (u_view_projection * vec4(in_position, 1.0)).w / u_projection_y;
    }
    gl_Position = u_view_projection * vec4(in_position + offset, 1.0);
    return;
#endif
    if (!u_screen_units) {
        gl_Position = u_view_projection * vec4(in_position + in_smooth_normal * u_world_width, 1.0);
        return;
    }
    vec4 clip = u_view_projection * vec4(in_position, 1.0);
    vec4 clip_tip = u_view_projection * vec4(in_position + in_smooth_normal * 0.01, 1.0);
    vec2 screen_dir = clip_tip.xy / clip_tip.w - clip.xy / clip.w;
    float len = length(screen_dir * u_viewport);
    if (len > 1e-8) {
        // NDC spans 2 units over the viewport: u_width pixels = 2 * u_width / viewport.
        clip.xy += (screen_dir * u_viewport / len) * (2.0 * u_width / u_viewport) * clip.w;
    }
    gl_Position = clip;
}
