// The sky, the ground and the aerial perspective as the cloud and temporal passes (and the
// CPU reference) draw them from the sky's tables (csk_atmosphere.glsl). The callers read the
// tables themselves (texture units on the GPU, bilinear reads on the CPU); these functions
// say where and how to combine what they read.
// Shared source (see csk_noise.glsl for the rules of the common subset).
#ifndef CSK_SKY_GLSL
#define CSK_SKY_GLSL

// The azimuth between two directions' horizontal parts, 0..pi (0 when either is vertical).
real csk_azimuth_between(vec3 a, vec3 b) {
    real la = sqrt(a.x * a.x + a.z * a.z);
    real lb = sqrt(b.x * b.x + b.z * b.z);
    if (la < 1e-6 || lb < 1e-6) return 0.0;
    return acos(clamp((a.x * b.x + a.z * b.z) / (la * lb), -1.0, 1.0));
}

// Where the sky-view LUT holds the sky of direction `dir` (camera-local, unit), for the sun
// `sun`, from a camera whose horizon is `horizon` radians above the nadir
// (csk_horizon_from_nadir of its sky radius). The radiance there times the sun's radiance is
// the sky's.
vec2 csk_sky_view_coords(vec3 dir, vec3 sun, real horizon) {
    return csk_skyview_uv(horizon, dir.y, csk_azimuth_between(dir, sun));
}

// Whether `dir` sees the sun's disc (angular radius 0.27 degrees) above the ground: its
// radiance is then 20 times the sun's radiance (kept moderate so that error metrics are not
// dominated by a handful of pixels) times the transmittance LUT at (r, dir.y).
bool csk_sees_sun_disc(vec3 dir, vec3 sun, real r) {
    return dot(dir, sun) > 0.999989 && csk_atmo_ground_hit(r, dir.y) < 0.0;
}

// The aerial-perspective volume's coordinates for `distance` metres along the ray through
// screen position uv (slice centres at w = (k + 0.5) / N hold the slices' distances).
vec3 csk_aerial_coords(vec2 uv, real distance, real range) {
    return vec3(uv.x, uv.y, csk_aerial_w(distance, range) - 0.5 / real(CSK_AERIAL_SIZE));
}

// What the volume's read at csk_aerial_coords means at `distance`: in-scattered radiance
// (rgb, per unit of sun radiance) and transmittance (a), both fading to none nearer than the
// first slice.
vec4 csk_aerial_value(vec4 read, real distance, real range) {
    real fade = clamp(csk_aerial_w(distance, range) * real(CSK_AERIAL_SIZE), 0.0, 1.0);
    return vec4(read.x * fade, read.y * fade, read.z * fade, 1.0 - (1.0 - read.w) * fade);
}

// `radiance` seen through `aerial` (csk_aerial_value) with `coverage` of the pixel's light
// coming from that distance: premultiplied, so a cloud of opacity A gains A of the haze.
vec3 csk_apply_aerial(vec3 radiance, real coverage, vec4 aerial, real sun_radiance) {
    return radiance * aerial.w + vec3(aerial.x, aerial.y, aerial.z) * (sun_radiance * coverage);
}

// The ground (the planet where no host geometry is drawn), lit by the sun through the
// atmosphere (`sun_at_ground`: its radiance there) and the sky's light
// (`sky_irradiance_over_pi`), before the aerial perspective: a dark diffuse surface.
vec3 csk_ground_lit(vec3 sun, vec3 sun_at_ground, real sky_irradiance_over_pi) {
    vec3 albedo = vec3(0.06, 0.08, 0.045);
    return albedo * (sun_at_ground * (max(sun.y, 0.0) / CSK_ATMO_PI) + vec3(sky_irradiance_over_pi));
}

#endif // CSK_SKY_GLSL
