// lighting.frag: one light's contribution, added (blend ONE, ONE) into separate diffuse and
// specular HDR targets so that the SSS blur only ever touches diffuse light.
//
// Inputs: the G-buffer (gbuffer.frag), the light's uniforms (common_shadow.glsl and below), the
// skin material (generated MATERIAL_UNIFORMS). Slot SKIN_SURFACE selects the shading model: a
// surface_*.glsl file providing vec3 skin_diffuse(SkinSurface, SkinLight).
// Outputs (linear radiance, before exposure and tone mapping):
//   0 diffuse  = albedo * (skin_diffuse + translucency) on skin, a = 1; albedo * Lambert on opaque
//                (non-skin) surfaces, a = 0: no scattering model, no transmitted light
//   1 specular = skin_specular (common_specular.glsl)
// Options: TRANSLUCENCY 1 adds common_translucency.glsl's transmitted light; PENUMBRA 1 scatters
// skin's shadow edges with Penner's penumbra LUT (common_shadow.glsl) into SkinLight.diffuse_shadow.
// Shadows: soft, from the light's size (common_shadow.glsl); curvature biases the wide filters.
// Attenuation: spot and point lights fall off as 1 / d^2 (d in mm); spot lights also by
// smoothstep(cos_outer, cos_inner, cos angle).

#ifndef TRANSLUCENCY
#define TRANSLUCENCY 0
#endif

#include SKIN_SURFACE
#include "common_specular.glsl"
#include "common_shadow.glsl"
#include "common_translucency.glsl"

uniform sampler2D u_gbuffer_albedo;
uniform sampler2D u_gbuffer_normal;
uniform sampler2D u_gbuffer_position;
uniform sampler2D u_gbuffer_blurred;
uniform vec3 u_camera_position;
uniform vec3 u_light_radiance;     // colour * intensity (directional: at any distance; else at 1 mm)
uniform vec2 u_spot_cos;           // (cos outer half-angle, cos inner half-angle)
uniform int u_casts_shadow;
uniform float u_shadow_bias;       // mm

in vec2 v_uv;
layout(location = 0) out vec4 o_diffuse;
layout(location = 1) out vec4 o_specular;

void main() {
    vec4 albedo = texture(u_gbuffer_albedo, v_uv);
    int material_class = int(albedo.a + 0.5);
    if (material_class != DERMIS_CLASS_SKIN && material_class != DERMIS_CLASS_OPAQUE) {
        o_diffuse = vec4(0.0);
        o_specular = vec4(0.0);
        return;
    }
    vec4 normal = texture(u_gbuffer_normal, v_uv);
    vec4 position = texture(u_gbuffer_position, v_uv);

    SkinSurface s;
    s.position = position.xyz;
    s.normal = normalize(normal.xyz);
    vec4 blurred = texture(u_gbuffer_blurred, v_uv);
    s.normal_blurred = normalize(blurred.xyz);
    s.view = normalize(u_camera_position - position.xyz);
    s.albedo = albedo.rgb;
    s.curvature = normal.w;
    s.roughness = u_roughness;
    s.specular = u_specular * blurred.w;  // the specular map's texel (1 without a map)

    SkinLight l;
    vec3 radiance = u_light_radiance;
    if (u_light_type == DERMIS_LIGHT_DIRECTIONAL) {
        l.direction = -u_light_axis;
    } else {
        vec3 to_light = u_light_position - s.position;
        float d2 = dot(to_light, to_light);
        l.direction = to_light * inversesqrt(d2);
        radiance /= d2;
        if (u_light_type == DERMIS_LIGHT_SPOT) {
            radiance *= smoothstep(u_spot_cos.x, u_spot_cos.y, dot(-l.direction, u_light_axis));
        }
    }
    l.radiance = radiance;
    bool skin = material_class == DERMIS_CLASS_SKIN;
    vec2 soft = vec2(1.0, 0.0);
    if (u_casts_shadow != 0) {
        soft = dermis_shadow_soft(s.position, s.normal_blurred, l.direction, u_shadow_bias, s.curvature);
    }
    l.shadow = soft.x;
    l.diffuse_shadow = vec3(soft.x);
#if PENUMBRA
    if (skin && u_casts_shadow != 0) {
        l.diffuse_shadow = dermis_shadow_penumbra_scattered(s.position, s.normal_blurred, l.direction, u_shadow_bias,
                                                     s.curvature, soft);
    }
#endif
    vec3 diffuse = skin ? skin_diffuse(s, l) : dermis_saturate(dot(s.normal, l.direction)) * l.radiance * l.shadow;
#if TRANSLUCENCY
    if (skin && u_casts_shadow != 0) {
        diffuse += skin_translucency(s, l);
    }
#endif
    o_diffuse = vec4(s.albedo * diffuse, skin ? 1.0 : 0.0);
    o_specular = vec4(skin_specular(s, l), 0.0);
}
