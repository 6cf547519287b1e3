// The MToon terms (VRMC_materials_mtoon-1.0), each compiled in only when a material's look
// uses it (core/render/look_terms.py):
//   SHADE_MULTIPLY  the shade colour times the lit colour (Unity Toon Shader's "base map as
//                   1st shade map"); without it the shade colour stands alone (MToon)
//   LINEAR_MIX      the ramp mixes the shade and lit colours in linear light, as MToon's
//                   lerp(shadeColorTerm, baseColorTerm, shading) (mesh.frag)
//   SHADE_MAP       the shade colour times a texture (MToon's shadeMultiplyTexture)
//   SECOND_SHADE    a second shade colour below a position along the ramp (Unity Toon
//                   Shader's 2nd shade)
//   SHIFT_MAP       the texture's red channel x scale added to N.L (shadingShiftTexture)
//   NORMAL_MAP      glTF's tangent-space normal map; TANGENTS: the file's tangents, else a
//                   frame from the screen derivatives of the position and uvs
//   FRESNEL_RIM     MToon's parametric rim: colour x saturate(1 - N.V + lift) ^ power
//   MATCAP          a matcap texture by the normal as seen (MToon's matcapTexture x factor)
//   RIM_MAP         the rim (fresnel and matcap) times a texture (rimMultiplyTexture)
//   EMISSIVE        glTF's emissive colour (x EMISSIVE_MAP, its emissiveTexture)
//   AMBIENT         a flat ambient light: MToon's global illumination, equalized
//   ADDITIVE        any of the four above: they add light, so they are added in linear light
//                   (the colours and textures are sRGB-encoded, as the picture is)

vec3 srgb_to_linear(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(0.04045, c));
}

vec3 linear_to_srgb(vec3 c) {
    c = max(c, 0.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

#ifdef SHADE_MAP
uniform sampler2D u_shade_map;
#endif
#ifdef SECOND_SHADE
uniform vec4 u_second_shade_color;
uniform float u_second_shade_position;
#endif

#if defined(SHADE_COLOR)
// The colour the unlit side takes: the shade colour (or, below its position, the second
// one), times the shade texture, or times the lit colour where the mode multiplies.
vec3 shade_colour(vec3 lit, float along) {
    vec3 colour = u_shade_color.rgb;
#ifdef SECOND_SHADE
    if (along < u_second_shade_position) {
        colour = u_second_shade_color.rgb;
    }
#endif
#ifdef SHADE_MAP
    colour *= texture(u_shade_map, material_uv()).rgb;
#elif defined(SHADE_MULTIPLY)
    colour *= lit;
#endif
    return colour;
}
#endif

#ifdef SHIFT_MAP
uniform sampler2D u_shift_map;
uniform float u_shift_scale;
#endif

float shading_shift() {
#ifdef SHIFT_MAP
    return texture(u_shift_map, material_uv()).r * u_shift_scale;
#else
    return 0.0;
#endif
}

#ifdef NORMAL_MAP
uniform sampler2D u_normal_map;
uniform float u_normal_scale;
#ifdef TANGENTS
in vec4 v_tangent;
#endif

// The surface normal bent by the normal map. Green is +v of the uvs (glTF: +Y up in the
// image), in the frame of the file's tangents or, without them, the frame that maps the
// uvs' screen derivatives onto the position's (a cotangent frame).
vec3 mapped_normal(vec3 normal, vec3 position, bool front) {
    vec3 sampled = texture(u_normal_map, material_uv()).xyz * 2.0 - 1.0;
    sampled.xy *= u_normal_scale;
#ifdef TANGENTS
    vec3 tangent = normalize(v_tangent.xyz - normal * dot(normal, v_tangent.xyz));
    vec3 bitangent = cross(normal, tangent) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
    if (!front) {
        tangent = -tangent;
        bitangent = -bitangent;
    }
#else
    vec3 dp_x = dFdx(position);
    vec3 dp_y = dFdy(position);
    vec2 duv_x = dFdx(g_surface_uv);
    vec2 duv_y = dFdy(g_surface_uv);
    vec3 across_y = cross(dp_y, normal);
    vec3 across_x = cross(normal, dp_x);
    vec3 tangent = across_y * duv_x.x + across_x * duv_y.x;
    vec3 bitangent = across_y * duv_x.y + across_x * duv_y.y;
    float size = max(dot(tangent, tangent), dot(bitangent, bitangent));
    if (size <= 0.0) {
        return normal;  // the uvs do not change across the pixel: nothing to map
    }
    float inverse = inversesqrt(size);
    tangent *= inverse;
    bitangent *= inverse;
#endif
    return normalize(tangent * sampled.x + bitangent * sampled.y + normal * sampled.z);
}
#endif

#ifdef FRESNEL_RIM
uniform vec4 u_fresnel_color;   // linear
uniform float u_rim_power;
uniform float u_rim_lift;
#endif
#ifdef MATCAP
uniform sampler2D u_matcap_map;
uniform vec3 u_matcap_color;    // linear
#endif
#ifdef RIM_MAP
uniform sampler2D u_rim_map;
#endif
#ifdef AMBIENT
uniform float u_ambient;
#endif
#if defined(FRESNEL_RIM) || defined(MATCAP)
uniform float u_fresnel_light_mix;

// One more light into the rim's mix, combined as the shade's lights are.
vec3 with_light(vec3 total, vec3 light) {
#ifdef COMBINE_SUM
    return total + light;
#else
    return max(total, light);
#endif
}

// The light a point receives, for the rim's lighting mix: every light that reaches it (a
// positional light within its radius; a directional light everywhere), by its colour where
// lights are coloured, combined as the shade is, plus the ambient light (three-vrm and
// UniVRM's reading of the specification's "lighting").
vec3 received_light(vec3 position) {
    vec3 total = vec3(0.0);
#if DIRECTIONAL_LIGHTS > 0
    for (int i = 0; i < DIRECTIONAL_LIGHTS; ++i) {
#ifdef LIGHT_COLORS
        vec3 light = u_directional_color[i];
#else
        vec3 light = vec3(1.0);
#endif
        total = with_light(total, light);
    }
#endif
#if POSITIONAL_LIGHTS > 0
    for (int i = 0; i < POSITIONAL_LIGHTS; ++i) {
        float reach = length(u_positional[i].xyz - position) <= u_positional[i].w ? 1.0 : 0.0;
#ifdef LIGHT_COLORS
        vec3 light = reach * u_positional_color[i];
#else
        vec3 light = vec3(reach);
#endif
        total = with_light(total, light);
    }
#endif
#if CAST_LIGHTS > 0
    // the casting lights (lighting.glsl's u_cast: their colour x intensity, white without
    // LIGHT_COLORS), by whether they reach; their shadows leave the rim's mix alone
    for (int i = 0; i < CAST_LIGHTS; ++i) {
        bool reaches = u_cast[i].w < 0.5 || length(u_cast[i].xyz - position) <= u_cast_radius[i];
#ifdef LIGHT_COLORS
        vec3 light = reaches ? u_cast_color[i] : vec3(0.0);
#else
        vec3 light = vec3(reaches ? 1.0 : 0.0);
#endif
        total = with_light(total, light);
    }
#endif
#ifdef AMBIENT
    total += vec3(u_ambient);
#endif
    return total;
}

// MToon's rim: the parametric rim and the matcap, times the rim texture, mixed with the
// light received; in linear light.
vec3 mtoon_rim(vec3 normal, vec3 view, vec3 position) {
    vec3 rim = vec3(0.0);
#ifdef FRESNEL_RIM
    float fresnel = clamp(1.0 - dot(normal, view) + u_rim_lift, 0.0, 1.0);
    rim += u_fresnel_color.rgb * u_fresnel_color.a * pow(fresnel, max(u_rim_power, 1e-5));
#endif
#ifdef MATCAP
    // The specification's frame: x across the view, level with the world's horizon; y up.
    vec3 across = normalize(vec3(view.z, 0.0, -view.x) + vec3(1e-8, 0.0, 0.0));
    vec3 up = cross(view, across);
    vec2 matcap_uv = 0.5 + 0.495 * vec2(dot(across, normal), dot(up, normal));
    rim += u_matcap_color * srgb_to_linear(texture(u_matcap_map, matcap_uv).rgb);
#endif
#ifdef RIM_MAP
    rim *= srgb_to_linear(texture(u_rim_map, material_uv()).rgb);
#endif
    return rim * mix(vec3(1.0), received_light(position), u_fresnel_light_mix);
}
#endif

#ifdef EMISSIVE
uniform vec3 u_emissive;        // linear
#ifdef EMISSIVE_MAP
uniform sampler2D u_emissive_map;
#endif

vec3 emission() {
#ifdef EMISSIVE_MAP
    return u_emissive * srgb_to_linear(texture(u_emissive_map, material_uv()).rgb);
#else
    return u_emissive;
#endif
}
#endif
