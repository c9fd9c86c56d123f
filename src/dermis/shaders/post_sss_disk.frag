// post_sss_disk.frag: one-pass screen-space subsurface scattering by importance-sampled disk
// taps (dermis's ssss_disk mode), after Golubev (2018).
//
// Input: the linear HDR diffuse light (Lambert irradiance times albedo, before tone mapping);
// only skin pixels (CLASS_SKIN) are blurred and only skin is gathered.
// Samples, per pixel: N taps in the view plane of the centre pixel, at radii
// r_i = P^-1((i + 0.5) / N) (stratified; u_inverse_cdf, texel centres at (j + 0.5) / n) of the
// disk density p(r) = mean_c R_c(r) / A_c (all three channels' normalised profiles mixed, so
// every channel's weight stays bounded; dermis.render.tables.sss_tables), azimuths
// phi_i = i * golden angle + a per-pixel rotation (interleaved gradient noise, Jimenez 2014), so
// the pattern is a sunflower spiral (Vogel 1979) turned differently at every pixel: banding
// becomes fine noise. N grows with the footprint: N = clamp(ceil(pi (r_90 / pixel)^2), 4,
// u_max_samples), one tap per pixel of the disk holding 90 % of the density (radius r_90); a
// pixel whose r_max covers under half a pixel keeps its own light.
// Weights: each tap's view-space position P_i is rebuilt from linear depth
// (common_screen_space.glsl) and weighted, per channel, by the profile at the 3-D distance to
// the centre over the density it was drawn with, times the surface area it stands for:
//     w_ci = R_c(|P_i - P_c|) / A_c / p(r_i) * (z_i / z_c)^2 / max(|N_i . V_i|, SSSS_MIN_COSINE),
// the area of its piece of the view plane carried to its own depth and onto the surface
// (N_i: interpolated normal, rotated into view space by u_view_rotation; V_i towards the eye);
// result = sum_i w_ci C_i / sum_i w_ci. Taps off skin, off screen or further than r_max from the
// centre in 3-D are dropped: that is the only silhouette guard. R_c / A_c comes from
// u_profile_table (texel centres at r = r_max ((i + 0.5) / n)^2, read at u = sqrt(r / r_max)).
// Defaults, the same for every scene: r_max holds 99 % of the widest channel's reflectance,
// u_max_samples = 64, u_sss_width = 1 (the profile's own mm; it scales every radius).
//
// Sources: Golubev (2018), "Efficient screen-space subsurface scattering using Burley's
// normalized diffusion in real-time", SIGGRAPH Advances in Real-Time Rendering (Unity HDRP);
// Vogel (1979), "A better way to construct the sunflower head", Mathematical Biosciences 44;
// Jimenez (2014), "Next generation post processing in Call of Duty: Advanced Warfare", SIGGRAPH
// Advances in Real-Time Rendering (interleaved gradient noise).

#define SSSS_GOLDEN_ANGLE 2.399963229728653
// Smallest |N . V| of the area factor: taps seen at grazing angles count as if at 84 degrees.
#define SSSS_MIN_COSINE 0.1
#define SSSS_MIN_SAMPLES 4

#include "common_screen_space.glsl"

uniform sampler2D u_color;            // linear diffuse light
uniform sampler2D u_gbuffer_blurred;  // xyz = interpolated normal (world)
uniform sampler2D u_profile_table;    // R_c(r) / A_c, 1/mm^2
uniform sampler2D u_inverse_cdf;      // r (mm) at CDF (j + 0.5) / n
uniform mat3 u_view_rotation;         // world -> view rotation, for the normals
uniform float u_radius_max;           // r_max, mm (times u_sss_width)
uniform float u_footprint_radius;     // r_90, mm (times u_sss_width)
uniform float u_sss_width;            // scale of every radius, 1 = the profile's own mm
uniform int u_max_samples;

in vec2 v_uv;
layout(location = 0) out vec4 o_color;

vec3 profile_at(float r) {
    return texture(u_profile_table, vec2(sqrt(clamp(r / u_radius_max, 0.0, 1.0)), 0.5)).rgb;
}

float interleaved_gradient_noise(vec2 pixel) {
    return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

void main() {
    vec4 centre = texture(u_color, v_uv);
    if (!is_skin(v_uv)) {
        o_color = centre;
        return;
    }
    float depth = linear_depth(v_uv);
    float pixel_mm = mm_per_pixel(depth);
    if (u_radius_max < 0.5 * pixel_mm) {
        o_color = centre;
        return;
    }
    vec3 pc = view_position(v_uv, depth);
    float footprint = u_footprint_radius / pixel_mm;
    int samples = int(clamp(ceil(3.14159265358979 * footprint * footprint), float(SSSS_MIN_SAMPLES),
                            float(u_max_samples)));
    float rotation = 6.283185307179586 * interleaved_gradient_noise(gl_FragCoord.xy);
    vec2 to_uv = uv_per_mm(depth);
    vec3 sum = vec3(0.0);
    vec3 total = vec3(0.0);
    for (int i = 0; i < samples; ++i) {
        float r = texture(u_inverse_cdf, vec2((float(i) + 0.5) / float(samples), 0.5)).r * u_sss_width;
        float phi = float(i) * SSSS_GOLDEN_ANGLE + rotation;
        vec2 uv = v_uv + r * vec2(cos(phi), sin(phi)) * to_uv;
        float z;
        vec3 tap_color;
        if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))
            || !surface_tap(u_color, uv, u_radius_max, z, tap_color)) {
            continue;
        }
        vec3 p = view_position(uv, z);
        float d = length(p - pc);
        if (d > u_radius_max) {
            continue;
        }
        vec3 n = normalize(u_view_rotation * texture(u_gbuffer_blurred, uv).xyz);
        float cosine = max(abs(dot(n, normalize(-p))), SSSS_MIN_COSINE);
        vec3 density = profile_at(r);
        float pdf = (density.r + density.g + density.b) / 3.0;
        vec3 w = profile_at(d) / max(pdf, 1e-30) * (z / depth) * (z / depth) / cosine;
        sum += w * tap_color;
        total += w;
    }
    o_color = vec4(all(greaterThan(total, vec3(0.0))) ? sum / total : centre.rgb, centre.a);
}
