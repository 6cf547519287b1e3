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
#ifdef ALPHA_MASK
in vec2 in_uv;
out vec2 v_uv;
#endif

void main() {
#ifdef ALPHA_MASK
    v_uv = in_uv;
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
