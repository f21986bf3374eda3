// The physically based sky after Hillaire 2020 ("A Scalable and Production Ready Sky and
// Atmosphere Rendering Technique"): an Earth-like atmosphere of Rayleigh and Mie scattering
// and ozone absorption over a 6360 km planet, lit by the sun, with multiple scattering
// through a transfer function. Three look-up tables (docs/lighting.md):
//   transmittance   (r, mu) -> transmittance to the top of the atmosphere, 256 x 64
//   multiple scatt. (r, mu_sun) -> Psi_ms, the isotropic multiple-scattering source, 32 x 32
//   sky view        (view zenith, azimuth from the sun) -> sky radiance at the camera, 192 x 108
// and an aerial-perspective volume per view (csk_aerial_*). Every texel is a function here;
// the passes (shaders/atmosphere_*.comp) and the CPU reference evaluate the same ones.
//
// The sky uses its own Earth-sized sphere (the layer's `planet_radius_m` may be a flat
// 1e12 m): only the camera's altitude above the ground is shared. Radiances are per unit of
// sun radiance (`sun_intensity` multiplies them).
//
// Shared source (see csk_noise.glsl for the rules of the common subset).

#ifndef CSK_ATMOSPHERE_GLSL
#define CSK_ATMOSPHERE_GLSL

const real CSK_ATMO_BOTTOM = 6360000.0; // planet radius of the sky (m)
const real CSK_ATMO_TOP = 6460000.0;    // top of the atmosphere (m)
const real CSK_RAYLEIGH_HEIGHT = 8000.0;
const real CSK_MIE_HEIGHT = 1200.0;
const real CSK_MIE_G = 0.8;
const real CSK_ATMO_GROUND_ALBEDO = 0.3; // the ground the multiple scattering sees
const real CSK_ATMO_PI = 3.14159265358979323846;

vec3 csk_rayleigh_scattering() {
    return vec3(5.802e-6, 13.558e-6, 33.1e-6);
}
real csk_mie_scattering() {
    return 3.996e-6;
}
real csk_mie_absorption() {
    return 4.40e-6;
}
vec3 csk_ozone_absorption() {
    return vec3(0.650e-6, 1.881e-6, 0.085e-6);
}

// Densities at altitude h (m) above the sky's ground.
real csk_rayleigh_density(real h) {
    return exp(-max(h, 0.0) / CSK_RAYLEIGH_HEIGHT);
}
real csk_mie_density(real h) {
    return exp(-max(h, 0.0) / CSK_MIE_HEIGHT);
}
real csk_ozone_density(real h) {
    return max(0.0, 1.0 - abs(h - 25000.0) / 15000.0);
}

vec3 csk_atmo_extinction(real h) {
    return csk_rayleigh_scattering() * csk_rayleigh_density(h) +
           vec3(csk_mie_scattering() + csk_mie_absorption()) * csk_mie_density(h) +
           csk_ozone_absorption() * csk_ozone_density(h);
}

// Rayleigh phase function (1/sr).
real csk_phase_rayleigh(real cos_theta) {
    return 3.0 / (16.0 * CSK_ATMO_PI) * (1.0 + cos_theta * cos_theta);
}

// Distance from radius r along direction cosine mu (to the local vertical) to the sphere of
// radius `radius`, the far crossing when the ray starts inside it; -1 when it misses.
real csk_atmo_sphere_exit(real r, real mu, real radius) {
    real disc = r * r * (mu * mu - 1.0) + radius * radius;
    if (disc < 0.0) return -1.0;
    return -r * mu + sqrt(disc);
}
// Distance to the ground along (r, mu), -1 when the ray does not hit it.
real csk_atmo_ground_hit(real r, real mu) {
    real disc = r * r * (mu * mu - 1.0) + CSK_ATMO_BOTTOM * CSK_ATMO_BOTTOM;
    if (mu >= 0.0 || disc < 0.0) return -1.0;
    return max(-r * mu - sqrt(disc), 0.0);
}

// --- transmittance LUT -----------------------------------------------------------------
// Bruneton and Neyret 2008's parametrisation: uv.x from the distance to the top (between
// its least and largest values for this r), uv.y from the distance to the horizon.
vec2 csk_transmittance_uv(real r, real mu) {
    real h = sqrt(CSK_ATMO_TOP * CSK_ATMO_TOP - CSK_ATMO_BOTTOM * CSK_ATMO_BOTTOM);
    real rho = sqrt(max(r * r - CSK_ATMO_BOTTOM * CSK_ATMO_BOTTOM, 0.0));
    real d = max(csk_atmo_sphere_exit(r, mu, CSK_ATMO_TOP), 0.0);
    real d_min = CSK_ATMO_TOP - r;
    real d_max = rho + h;
    return vec2((d - d_min) / max(d_max - d_min, 1e-6), rho / h);
}
// The inverse, at uv: (r, mu) in x and y.
vec2 csk_transmittance_params(vec2 uv) {
    real h = sqrt(CSK_ATMO_TOP * CSK_ATMO_TOP - CSK_ATMO_BOTTOM * CSK_ATMO_BOTTOM);
    real rho = h * uv.y;
    real r = sqrt(rho * rho + CSK_ATMO_BOTTOM * CSK_ATMO_BOTTOM);
    real d_min = CSK_ATMO_TOP - r;
    real d_max = rho + h;
    real d = d_min + uv.x * (d_max - d_min);
    real mu = d == 0.0 ? 1.0 : (h * h - rho * rho - d * d) / (2.0 * r * d);
    return vec2(r, clamp(mu, -1.0, 1.0));
}
// Transmittance from (r, mu) to the top of the atmosphere, `steps` midpoint samples of the
// extinction (the LUT's texels use CSK_TRANSMITTANCE_STEPS; the checks many more).
vec3 csk_transmittance_to_top(real r, real mu, int steps) {
    real span = max(csk_atmo_sphere_exit(r, mu, CSK_ATMO_TOP), 0.0);
    real dt = span / real(steps);
    vec3 depth = vec3(0.0);
    for (int i = 0; i < steps; ++i) {
        real t = (real(i) + 0.5) * dt;
        real ri = sqrt(r * r + t * t + 2.0 * r * mu * t);
        depth += csk_atmo_extinction(ri - CSK_ATMO_BOTTOM) * dt;
    }
    return exp(-depth);
}

// --- multiple scattering LUT --------------------------------------------------------------
// uv.x: the sun's zenith cosine mapped from [-1, 1]; uv.y: the altitude fraction.
vec2 csk_multiscattering_uv(real r, real mu_sun) {
    return vec2(clamp(0.5 + 0.5 * mu_sun, 0.0, 1.0),
                clamp((r - CSK_ATMO_BOTTOM) / (CSK_ATMO_TOP - CSK_ATMO_BOTTOM), 0.0, 1.0));
}

// One of the 64 directions (8 x 8, uniform on the sphere) of the multiple-scattering texel.
vec3 csk_sphere_direction(int i) {
    real u = (real(i - (i / 8) * 8) + 0.5) / 8.0;
    real v = (real(i / 8) + 0.5) / 8.0;
    real cos_theta = 1.0 - 2.0 * v;
    real sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
    real phi = 2.0 * CSK_ATMO_PI * u;
    return vec3(sin_theta * cos(phi), cos_theta, sin_theta * sin(phi));
}

// --- sky-view LUT ------------------------------------------------------------------------
// The horizon's angle above the nadir seen from radius r, where the LUT's rows split (the
// passes take it from the frame parameters, computed once in double precision).
real csk_horizon_from_nadir(real r) {
    real rho = sqrt(max(r * r - CSK_ATMO_BOTTOM * CSK_ATMO_BOTTOM, 0.0));
    return acos(clamp(rho / r, -1.0, 1.0));
}
// uv.x: azimuth from the sun's, |phi| in [0, pi], as sqrt(phi / pi) (finer near the sun);
// uv.y: the view's zenith angle, finer toward the horizon: [0, 0.5] from the zenith to the
// horizon, [0.5, 1] from the horizon (`beta` = csk_horizon_from_nadir above the nadir) to
// the nadir, each squared toward the horizon.
vec2 csk_skyview_uv(real beta, real cos_zenith, real azimuth) {
    real horizon_zenith = CSK_ATMO_PI - beta;
    real zenith = acos(clamp(cos_zenith, -1.0, 1.0));
    real v = 0.0;
    if (zenith < horizon_zenith) {
        real c = zenith / horizon_zenith;
        v = 0.5 * (1.0 - sqrt(max(1.0 - c, 0.0)));
    } else {
        real c = (zenith - horizon_zenith) / max(beta, 1e-6);
        v = 0.5 + 0.5 * sqrt(clamp(c, 0.0, 1.0));
    }
    return vec2(sqrt(clamp(abs(azimuth) / CSK_ATMO_PI, 0.0, 1.0)), v);
}
// The inverse: (cos zenith, azimuth) in x and y.
vec2 csk_skyview_params(real r, vec2 uv) {
    real beta = csk_horizon_from_nadir(r);
    real horizon_zenith = CSK_ATMO_PI - beta;
    real zenith = 0.0;
    if (uv.y < 0.5) {
        real c = 1.0 - 2.0 * uv.y; // sqrt(1 - zenith / horizon_zenith)
        zenith = horizon_zenith * (1.0 - c * c);
    } else {
        real c = 2.0 * uv.y - 1.0;
        zenith = horizon_zenith + beta * c * c;
    }
    return vec2(cos(zenith), uv.x * uv.x * CSK_ATMO_PI);
}

// The camera's radius for the sky: its altitude above the ground on the sky's sphere, kept
// inside the atmosphere (a camera above 100 km sees the sky as from its top).
real csk_atmo_camera_radius(real altitude) {
    return CSK_ATMO_BOTTOM + clamp(altitude, 1.0, CSK_ATMO_TOP - CSK_ATMO_BOTTOM - 1.0);
}

// --- aerial perspective ------------------------------------------------------------------
// The volume's slices: slice coordinate w in [0, 1] at distance (w^2) * range, finer near
// the camera.
real csk_aerial_distance(real w, real range) {
    return w * w * range;
}
real csk_aerial_w(real distance, real range) {
    return sqrt(clamp(distance / range, 0.0, 1.0));
}

#endif // CSK_ATMOSPHERE_GLSL
