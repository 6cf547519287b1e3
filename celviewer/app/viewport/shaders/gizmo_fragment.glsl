#version 330
// One-pixel anti-aliased edges from the distance to the shape's edge.
in vec4 v_shape;
in vec4 v_color;
out vec4 out_color;
void main() {
    float distance = length(v_shape.xy);
    float coverage = v_shape.w > 0.0
        ? clamp(v_shape.w - abs(distance - v_shape.z) + 0.5, 0.0, 1.0)
        : clamp(v_shape.z - distance + 0.5, 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    out_color = vec4(v_color.rgb, v_color.a * coverage);
}
