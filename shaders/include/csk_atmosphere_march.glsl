// The marches of the physically based sky (csk_atmosphere.glsl): the multiple-scattering
// texel, and the in-scattered radiance along a ray (the sky-view LUT's texels, the aerial-
// perspective volume's slices, and the brute-force checks). The including code defines how
// the two tables are read, as functions of the physical parameters:
//   vec3 CSK_SAMPLE_TRANSMITTANCE(real r, real mu)        transmittance to the top
//   vec3 CSK_SAMPLE_MULTISCATTERING(real r, real mu_sun)  Psi_ms
// (the GLSL passes: their LUTs; the CPU: its tables, or the integrals themselves).
//
// Shared source (see csk_noise.glsl for the rules of the common subset).

#ifndef CSK_ATMOSPHERE_MARCH_GLSL
#define CSK_ATMOSPHERE_MARCH_GLSL

// Transmittance toward the sun at radius r: zero in the planet's shadow.
vec3 csk_sun_transmittance(real r, real mu_sun) {
    if (csk_atmo_ground_hit(r, mu_sun) >= 0.0) return vec3(0.0);
    return CSK_SAMPLE_TRANSMITTANCE(r, mu_sun);
}

// Psi_ms at (r, mu_sun) (Hillaire 2020, section 5.5): the second-order light L_2 gathered
// from 64 directions around the point, each marched `steps` times with isotropic
// scattering and closed by the lit ground, over 1 - f_ms, the fraction an isotropic
// scattering sends back (the geometric series of higher orders).
vec3 csk_multiscattering_texel(real r, real mu_sun, int steps) {
    vec3 sun = vec3(sqrt(max(1.0 - mu_sun * mu_sun, 0.0)), mu_sun, 0.0);
    vec3 second_order = vec3(0.0);
    vec3 transfer = vec3(0.0);
    const real isotropic = 1.0 / (4.0 * CSK_ATMO_PI);
    for (int k = 0; k < 64; ++k) {
        vec3 dir = csk_sphere_direction(k);
        real mu = dir.y;
        real ground = csk_atmo_ground_hit(r, mu);
        real span = ground >= 0.0 ? ground : max(csk_atmo_sphere_exit(r, mu, CSK_ATMO_TOP), 0.0);
        real dt = span / real(steps);
        vec3 throughput = vec3(1.0);
        vec3 light = vec3(0.0);
        vec3 fms = vec3(0.0);
        for (int i = 0; i < steps; ++i) {
            real t = (real(i) + 0.5) * dt;
            vec3 p = vec3(dir.x * t, r + dir.y * t, dir.z * t);
            real ri = length(p);
            real h = ri - CSK_ATMO_BOTTOM;
            vec3 scattering = csk_rayleigh_scattering() * csk_rayleigh_density(h) +
                              vec3(csk_mie_scattering() * csk_mie_density(h));
            vec3 extinction = max(csk_atmo_extinction(h), vec3(1e-30));
            vec3 step_transmittance = exp(-extinction * dt);
            vec3 integral = throughput * (vec3(1.0) - step_transmittance) / extinction; // of T over the step
            real mu_s = dot(p, sun) / ri;
            light += integral * scattering * csk_sun_transmittance(ri, mu_s) * isotropic;
            fms += integral * scattering;
            throughput *= step_transmittance;
        }
        if (ground >= 0.0) {
            vec3 q = vec3(dir.x * ground, r + dir.y * ground, dir.z * ground);
            real mu_g = dot(q, sun) / length(q);
            light += throughput * csk_sun_transmittance(CSK_ATMO_BOTTOM, mu_g) * max(mu_g, 0.0) *
                     (CSK_ATMO_GROUND_ALBEDO / CSK_ATMO_PI);
        }
        second_order += light;
        transfer += fms * isotropic;
    }
    // Uniform directions: the integral over the sphere of X p_u is the mean of X (4 pi p_u = 1):
    // L_2 gathers the arriving radiance isotropically, f_ms the transfer of a unit source.
    second_order *= 1.0 / 64.0;
    transfer *= 4.0 * CSK_ATMO_PI / 64.0;
    return second_order / max(vec3(1.0) - transfer, vec3(1e-6));
}

// In-scattered sky radiance per unit of sun radiance along the ray from the camera at radius
// r (on the local vertical, +y) in direction `dir` toward `sun` (both unit, camera-local,
// y up), over at most `t_max` metres (and never past the ground or the atmosphere), in
// `steps` steps; the ray's transmittance over the same span goes to `transmittance`.
// Single scattering with Rayleigh and Mie phases plus Psi_ms (Hillaire 2020, eq. 11),
// integrated analytically over each step.
// The ray's length inside the atmosphere, to the ground or the top.
real csk_sky_ray_length(real r, real mu) {
    real ground = csk_atmo_ground_hit(r, mu);
    return ground >= 0.0 ? ground : max(csk_atmo_sphere_exit(r, mu, CSK_ATMO_TOP), 0.0);
}

// The march of csk_sky_inscatter over [t0, t1] of the ray, continuing `radiance` and
// `throughput` (the transmittance from the camera to t0), and `sun_part`: the share of
// `radiance` that the sun's light scattered once gives (what a cloud's shadow on the air takes
// away: the light shafts, csk_sky_pass.glsl).
void csk_sky_inscatter_segment_split(real r, vec3 dir, vec3 sun, real t0, real t1, int steps,
                                     CSK_INOUT(vec3) radiance, CSK_INOUT(vec3) sun_part,
                                     CSK_INOUT(vec3) throughput) {
    real dt = max(t1 - t0, 0.0) / real(steps);
    real cos_theta = dot(dir, sun);
    real phase_r = csk_phase_rayleigh(cos_theta);
    real phase_m = csk_phase_hg(cos_theta, CSK_MIE_G);
    for (int i = 0; i < steps; ++i) {
        real t = t0 + (real(i) + 0.5) * dt;
        vec3 p = vec3(dir.x * t, r + dir.y * t, dir.z * t);
        real ri = length(p);
        real h = ri - CSK_ATMO_BOTTOM;
        real mu_s = dot(p, sun) / ri;
        vec3 rayleigh = csk_rayleigh_scattering() * csk_rayleigh_density(h);
        vec3 mie = vec3(csk_mie_scattering() * csk_mie_density(h));
        vec3 extinction = max(csk_atmo_extinction(h), vec3(1e-30));
        vec3 single = (rayleigh * phase_r + mie * phase_m) * csk_sun_transmittance(ri, mu_s);
        vec3 source = single + (rayleigh + mie) * CSK_SAMPLE_MULTISCATTERING(ri, mu_s);
        vec3 step_transmittance = exp(-extinction * dt);
        radiance += throughput * source * (vec3(1.0) - step_transmittance) / extinction;
        sun_part += throughput * single * (vec3(1.0) - step_transmittance) / extinction;
        throughput *= step_transmittance;
    }
}

void csk_sky_inscatter_segment(real r, vec3 dir, vec3 sun, real t0, real t1, int steps, CSK_INOUT(vec3) radiance,
                               CSK_INOUT(vec3) throughput) {
    vec3 sun_part = vec3(0.0);
    csk_sky_inscatter_segment_split(r, dir, sun, t0, t1, steps, radiance, sun_part, throughput);
}

vec3 csk_sky_inscatter(real r, vec3 dir, vec3 sun, real t_max, int steps, CSK_INOUT(vec3) transmittance) {
    vec3 radiance = vec3(0.0);
    transmittance = vec3(1.0);
    // Steps growing with the square of their index: short where the air is dense near the
    // camera, long toward the thin top of a ray that may run hundreds of kilometres.
    real span = min(csk_sky_ray_length(r, dir.y), t_max);
    real t0 = 0.0;
    for (int i = 0; i < steps; ++i) {
        real f = (real(i) + 1.0) / real(steps);
        real t1 = span * f * f;
        csk_sky_inscatter_segment(r, dir, sun, t0, t1, 1, radiance, transmittance);
        t0 = t1;
    }
    return radiance;
}

// The sky-view LUT's texel at uv for a camera at radius r and a sun at elevation sine
// sun.y (the sky depends on the azimuth from the sun only).
vec3 csk_sky_view_texel(real r, vec3 sun, vec2 uv) {
    vec2 za = csk_skyview_params(r, uv);
    real sin_zenith = sqrt(max(1.0 - za.x * za.x, 0.0));
    vec3 dir = vec3(sin_zenith * cos(za.y), za.x, sin_zenith * sin(za.y));
    real mu_s = clamp(sun.y, -1.0, 1.0);
    vec3 sun_local = vec3(sqrt(max(1.0 - mu_s * mu_s, 0.0)), mu_s, 0.0);
    vec3 transmittance = vec3(1.0);
    return csk_sky_inscatter(r, dir, sun_local, 1e9, int(CSK_SKY_VIEW_STEPS), transmittance);
}

// Slice k of the aerial-perspective volume along `dir`, marched on from slice k - 1 (whose
// in-scattered radiance and transmittance `radiance` and `throughput` hold, zero and one
// before slice 0): in-scattered radiance (rgb, per unit of sun radiance) and the mean
// transmittance (a) over the first csk_aerial_distance((k + 1) / N, range) metres (never
// past the ground or the atmosphere).
// `sun_part` continues the single-scattered sun's share of the radiance likewise.
vec4 csk_aerial_slice_split(real r, vec3 dir, vec3 sun, uint k, real range, CSK_INOUT(vec3) radiance,
                            CSK_INOUT(vec3) sun_part, CSK_INOUT(vec3) throughput) {
    real n = real(CSK_AERIAL_SIZE);
    real span = csk_sky_ray_length(r, dir.y);
    real t0 = min(csk_aerial_distance(real(k) / n, range), span);
    real t1 = min(csk_aerial_distance((real(k) + 1.0) / n, range), span);
    csk_sky_inscatter_segment_split(r, dir, sun, t0, t1, int(CSK_AERIAL_STEPS_PER_SLICE), radiance, sun_part,
                                    throughput);
    return vec4(radiance, (throughput.x + throughput.y + throughput.z) / 3.0);
}

vec4 csk_aerial_slice(real r, vec3 dir, vec3 sun, uint k, real range, CSK_INOUT(vec3) radiance,
                      CSK_INOUT(vec3) throughput) {
    vec3 sun_part = vec3(0.0);
    return csk_aerial_slice_split(r, dir, sun, k, range, radiance, sun_part, throughput);
}

#endif // CSK_ATMOSPHERE_MARCH_GLSL
