#version 330 core
// Depth only; a MASK material's cut-out texels cast no shadow (material.glsl's rule).

#ifdef ALPHA_MASK
#define USES_UV
#define ALPHA_TEXTURE
uniform sampler2D u_texture;
#include "material.glsl"
#endif

void main() {
#ifdef ALPHA_MASK
    material_alpha(u_texture, 1.0);
#endif
}
