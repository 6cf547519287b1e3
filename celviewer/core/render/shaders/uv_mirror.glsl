// glTF's MIRRORED_REPEAT wrap, per axis: moderngl's textures switch only between repeat and
// clamp, so a mirrored axis is folded here into [0, 1] (0..1 forwards, 1..2 backwards, ...)
// and sampled with clamp to edge, which matches mirrored repeat at the folds. An axis whose
// u_uv_mirror is 0 keeps its coordinate bit for bit.
uniform vec2 u_uv_mirror;

vec2 mirror_uv(vec2 uv) {
    return mix(uv, 1.0 - abs(mod(uv, 2.0) - 1.0), u_uv_mirror);
}
