// The cloud model of Loboda et al. 2025 (docs/cloud-model.md): density from the weather
// map and the noise volumes, Henyey-Greenstein single scattering with ambient light, the
// per-step integration, and the analytic sky behind the clouds.
//
// Shared source: GLSL (float) in the passes, C++ (double) in the CPU reference and the
// tests. See csk_noise.glsl for the rules of the common subset.

#ifndef CSK_CLOUD_MODEL_GLSL
#define CSK_CLOUD_MODEL_GLSL

const real CSK_PI = 3.14159265358979323846;

real csk_saturate(real x) {
    return clamp(x, 0.0, 1.0);
}

// Profile that rises over [rise0, rise1] and falls over [fall0, fall1] of the layer.
real csk_profile(real h, real rise0, real rise1, real fall0, real fall1) {
    return smoothstep(rise0, rise1, h) * (1.0 - smoothstep(fall0, fall1, h));
}

// Vertical density gradient of a cloud type (0 stratus, 0.5 stratocumulus, 1 cumulus)
// at height fraction h in [0, 1] of the cloud layer.
real csk_height_gradient(real h, real type) {
    real stratus = csk_profile(h, 0.0, 0.07, 0.12, 0.22);
    real stratocumulus = csk_profile(h, 0.0, 0.15, 0.30, 0.55);
    real cumulus = csk_profile(h, 0.0, 0.12, 0.60, 0.95);
    real t = csk_saturate(type);
    return t < 0.5 ? mix(stratus, stratocumulus, t * 2.0) : mix(stratocumulus, cumulus, t * 2.0 - 1.0);
}

// The cheap density (paper section 3.3): the base noise's Perlin-Worley remapped by its
// Worley fBm, shaped by the type's height gradient, then cut by the weather coverage.
// `coverage` is the weather map's R times the coverage multiplier; `h` the height
// fraction. Zero outside the layer and where coverage is zero.
real csk_base_density(vec4 base_noise, real coverage, real type, real h) {
    if (h <= 0.0 || h >= 1.0 || coverage <= 0.0) return 0.0;
    real fbm = dot(vec3(base_noise.y, base_noise.z, base_noise.w), vec3(0.625, 0.25, 0.125));
    // remap(perlin_worley, fbm - 1, 1, 0, 1): the fBm raises the threshold.
    real shape = (base_noise.x - (fbm - 1.0)) / (2.0 - fbm);
    shape *= csk_height_gradient(h, type);
    // remap(shape, 1 - c, 1, 0, 1) * c simplifies to shape - (1 - c).
    return max(shape + min(coverage, 1.0) - 1.0, 0.0);
}

// The expensive density: the detail noise erodes the base density's edges, wispy near the
// layer bottom and billowy above. Only called where the base density is above zero.
real csk_detailed_density(real base_density, vec4 detail_noise, real h, real erosion) {
    real fbm = dot(vec3(detail_noise.x, detail_noise.y, detail_noise.z), vec3(0.625, 0.25, 0.125));
    real modifier = mix(fbm, 1.0 - fbm, csk_saturate(h * 10.0));
    real threshold = min(modifier * erosion, 0.999);
    return max((base_density - threshold) / (1.0 - threshold), 0.0);
}

// Henyey-Greenstein phase function, normalised over the sphere (1/sr).
real csk_phase_hg(real cos_theta, real g) {
    real g2 = g * g;
    real denom = max(1.0 + g2 - 2.0 * g * cos_theta, 1e-12);
    return (1.0 - g2) / (4.0 * CSK_PI * denom * sqrt(denom));
}

// Source radiance at a point of density `density` lit by the sun through light
// transmittance `light_transmittance` (paper eqs 1-2): L_sun T f_p + L_ambient (1 - e^-rho).
vec3 csk_source_radiance(real density, real light_transmittance, real phase, real sun_radiance,
                         real ambient) {
    real radiance = sun_radiance * light_transmittance * phase + ambient * (1.0 - exp(-density));
    return vec3(radiance);
}

// One march step of length ds through extinction sigma (1/m) with source radiance S,
// updating the accumulated radiance L and transmittance T.
//  analytic: the exact integral over the step for constant sigma and S,
//            L += T S (1 - e^(-sigma ds)); bounded by S however long the step.
//  paper:    eqs 3-4, rectangle rule with the end-of-step transmittance,
//            T *= e^(-sigma ds); L += S sigma T ds.
// Both converge to L = integral of T(s) sigma(s) S(s) ds as ds -> 0.
void csk_integrate_step(CSK_INOUT(vec3) radiance, CSK_INOUT(real) transmittance, real sigma,
                        vec3 source, real ds, bool analytic) {
    real step_transmittance = exp(-sigma * ds);
    if (analytic) {
        radiance += transmittance * (1.0 - step_transmittance) * source;
        transmittance *= step_transmittance;
    } else {
        transmittance *= step_transmittance;
        radiance += source * (sigma * transmittance * ds);
    }
}

// Analytic sky gradient (no sun glow, no disc) at elevation sine `elevation`, for a sun
// whose elevation sine is `sun_y`.
vec3 csk_sky_gradient(real elevation, real sun_y, real sun_radiance) {
    real day = smoothstep(-0.12, 0.25, sun_y);
    real dusk = (1.0 - smoothstep(0.0, 0.35, abs(sun_y + 0.02))) * smoothstep(-0.2, 0.0, sun_y);
    vec3 zenith = mix(vec3(0.004, 0.006, 0.014), vec3(0.16, 0.32, 0.75), day);
    vec3 horizon = mix(vec3(0.010, 0.012, 0.020), vec3(0.62, 0.72, 0.88), day);
    horizon = mix(horizon, vec3(0.95, 0.48, 0.22), 0.6 * dusk);
    return mix(horizon, zenith, pow(max(elevation, 0.0), 0.45)) * (sun_radiance / 20.0);
}

// Analytic sky behind the clouds: the gradient, a glow around the sun and the sun disc.
// `dir` and `sun` are unit vectors in the camera's local frame (y up).
vec3 csk_sky_radiance(vec3 dir, vec3 sun, real sun_radiance) {
    real cos_sun = dot(dir, sun);
    real glow_weight = 0.08 * csk_phase_hg(cos_sun, 0.8) * smoothstep(-0.1, 0.05, sun.y);
    vec3 radiance = csk_sky_gradient(dir.y, sun.y, sun_radiance) +
                    vec3(1.0, 0.75, 0.5) * (glow_weight * sun_radiance / 20.0);
    // Sun disc, angular radius 0.27 degrees. Its radiance is kept moderate so that error
    // metrics are not dominated by a handful of pixels.
    if (cos_sun > 0.999989) radiance += vec3(20.0 * sun_radiance);
    return radiance;
}

// The ground (the planet surface where no host geometry is drawn): a diffuse surface lit by
// the sun and the sky, fading into the horizon haze with distance `dist` (m).
vec3 csk_ground_radiance(vec3 sun, real sun_radiance, real ambient, real dist) {
    vec3 albedo = vec3(0.06, 0.08, 0.045);
    real irradiance = sun_radiance * max(sun.y, 0.0) * 0.2 + ambient * 0.3;
    vec3 haze = csk_sky_gradient(0.0, sun.y, sun_radiance);
    return mix(haze, albedo * irradiance, exp(-dist / 40000.0));
}

#endif // CSK_CLOUD_MODEL_GLSL
