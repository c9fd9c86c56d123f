// post_sss_separable.frag: one direction of the separable subsurface-scattering blur.
//
// Run twice (u_direction = (1, 0), then (0, 1)) on the linear HDR diffuse light only, before
// tone mapping; specular stays in its own target. Kernel: u_kernel[i] = (r, g, b weight,
// offset in mm), centre tap first, baked on the CPU by dermis.bake.kernel.bake_kernel (Jimenez's
// calculateKernel layout, 11, 17 or 25 taps). Each offset becomes a texture-space step through the
// projection: step = offset * u_sss_width / (2 * depth * tan(fovy / 2)) * (1 / aspect, 1), so the
// blur keeps a constant width in mm on the surface at every distance.
// Follow surface: a tap whose linear depth differs from the centre's is pulled back to the centre
// colour, s = saturate(u_follow_surface * |depth_c - depth_i|) (u_follow_surface in 1/mm; Jimenez
// et al. write it 300 * dpw * sssWidth, constants folded here into one per-mm parameter); taps
// that land off skin are treated the same way, which avoids grey outlines.
// Source: Jimenez, Zsolnai, Jarabo, Freude, Auzinger, Wu, von der Pahlen, Wimmer & Gutierrez
// (2015), "Separable Subsurface Scattering", Computer Graphics Forum 34(6); Jimenez et al.
// (2012) SeparableSSS.h, SSSSBlurPS.

#define SSSS_MAX_TAPS 25

uniform sampler2D u_color;            // linear diffuse light
uniform sampler2D u_gbuffer_albedo;   // a = material class, 1 = skin (the only class blurred)
uniform sampler2D u_gbuffer_position; // w = linear depth, mm
uniform vec4 u_kernel[SSSS_MAX_TAPS];
uniform int u_kernel_taps;
uniform vec2 u_direction;
uniform float u_tan_half_fovy;
uniform float u_aspect;            // width / height
uniform float u_sss_width;         // scale of the kernel offsets, 1 = the profile's own mm
uniform float u_follow_surface;    // 1/mm

in vec2 v_uv;
layout(location = 0) out vec4 o_color;

bool is_skin(vec2 uv) {
    return abs(texture(u_gbuffer_albedo, uv).a - 1.0) < 0.5;
}

void main() {
    vec4 centre = texture(u_color, v_uv);
    if (!is_skin(v_uv)) {
        o_color = centre;
        return;
    }
    float depth = texture(u_gbuffer_position, v_uv).w;
    vec2 step_uv = u_direction * u_sss_width / (2.0 * depth * u_tan_half_fovy) * vec2(1.0 / u_aspect, 1.0);
    vec3 sum = centre.rgb * u_kernel[0].rgb;
    for (int i = 1; i < u_kernel_taps; ++i) {
        vec2 uv = v_uv + u_kernel[i].a * step_uv;
        vec4 tap = texture(u_color, uv);
        float tap_depth = texture(u_gbuffer_position, uv).w;
        float s = !is_skin(uv) ? 1.0 : clamp(u_follow_surface * abs(depth - tap_depth), 0.0, 1.0);
        sum += u_kernel[i].rgb * mix(tap.rgb, centre.rgb, s);
    }
    o_color = vec4(sum, centre.a);
}
