// The cloud model of Loboda et al. 2025 (docs/cloud-model.md): density from the weather
// map and the noise volumes, Henyey-Greenstein scattering of the sun with multiple-scattering
// octaves and ambient light (docs/lighting.md), and the per-step integration. The sky is
// csk_atmosphere.glsl's.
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

// The height fractions at which the types' profiles end: their cloud tops.
const real CSK_STRATUS_TOP = 0.22;
const real CSK_STRATOCUMULUS_TOP = 0.55;
const real CSK_CUMULUS_TOP = 0.95;

// Vertical density gradient of a cloud type (0 stratus, 0.5 stratocumulus, 1 cumulus)
// at height fraction h in [0, 1] of the cloud layer: the mix of the two types' profiles the
// type lies between (their (rise0, rise1, fall0, fall1) chosen without a branch: the type is
// the weather map's, different between neighbouring rays).
const vec4 CSK_STRATUS_PROFILE = vec4(0.0, 0.07, 0.12, CSK_STRATUS_TOP);
const vec4 CSK_STRATOCUMULUS_PROFILE = vec4(0.0, 0.15, 0.30, CSK_STRATOCUMULUS_TOP);
const vec4 CSK_CUMULUS_PROFILE = vec4(0.0, 0.12, 0.60, CSK_CUMULUS_TOP);
real csk_height_gradient(real h, real type) {
    real t = csk_saturate(type);
    bool lower = t < 0.5;
    vec4 a = lower ? CSK_STRATUS_PROFILE : CSK_STRATOCUMULUS_PROFILE;
    vec4 b = lower ? CSK_STRATOCUMULUS_PROFILE : CSK_CUMULUS_PROFILE;
    real from = csk_profile(h, a.x, a.y, a.z, a.w);
    real to = csk_profile(h, b.x, b.y, b.z, b.w);
    return mix(from, to, lower ? t * 2.0 : t * 2.0 - 1.0);
}

// The height fraction above which a cloud of `type` has no density (the higher of the two
// profiles csk_height_gradient mixes).
real csk_height_gradient_top(real type) {
    real t = csk_saturate(type);
    return t <= 0.0 ? CSK_STRATUS_TOP : t <= 0.5 ? CSK_STRATOCUMULUS_TOP : CSK_CUMULUS_TOP;
}

// The column of a sample from its own density (the column incidence's real-time form, 0.5.3):
// the detailed density integrated straight up from height fraction h to the top of the type's
// profile, in units of the layer's thickness, for a point whose cheap density is
// `base_density` under `coverage` (csk_base_density). The base noise changes little over a
// cloud's depth, so the column keeps the point's own shape (its density before the height
// gradient) and follows the gradient up, in CSK_PROFILE_COLUMN_SAMPLES evaluations of the
// profile and no texture read; the detail noise's erosion is taken at its mean
// (CSK_DETAIL_FBM_MEAN). A point at a cloud's edge gets the column of a cloud of its own
// faint shape, which ends where the gradient makes the shape fall below the coverage's cut.
const int CSK_PROFILE_COLUMN_SAMPLES = 4;
const real CSK_DETAIL_FBM_MEAN = 0.5;
real csk_profile_column(real base_density, real coverage, real type, real h, real erosion) {
    real c = min(coverage, 1.0);
    real top = csk_height_gradient_top(type);
    real gradient = csk_height_gradient(h, type);
    if (base_density <= 0.0 || gradient <= 0.0 || h >= top) return 0.0;
    real shape = min((base_density + 1.0 - c) / gradient, 1.0);
    real threshold = min(CSK_DETAIL_FBM_MEAN * erosion, 0.999);
    real dh = (top - h) / real(CSK_PROFILE_COLUMN_SAMPLES);
    real sum = 0.0;
    for (int i = 0; i < CSK_PROFILE_COLUMN_SAMPLES; ++i) { // the midpoint rule
        real rho = max(shape * csk_height_gradient(h + (real(i) + 0.5) * dh, type) + c - 1.0, 0.0);
        sum += max((rho - threshold) / (1.0 - threshold), 0.0);
    }
    return sum * dh;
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

// The octaves' loop (csk_sun_octaves, csk_sun_octaves_column): the first octave sees the
// optical depth `tau_first`, the others `tau_higher`.
vec2 csk_octaves_through(real tau_first, real tau_higher, real cos_theta, real g, vec4 octaves) {
    real first = 0.0;
    real higher = 0.0;
    real a = 1.0;
    real b = 1.0;
    real c = 1.0;
    int count = int(octaves.w);
    for (int i = 0; i < count; ++i) {
        real phase = csk_phase_hg(cos_theta, g * c);
        if (i == 0) {
            first = a * phase * exp(-b * tau_first);
        } else {
            higher += a * phase * exp(-b * tau_higher);
        }
        a *= octaves.x;
        b *= octaves.y;
        c *= octaves.z;
    }
    return vec2(first, higher);
}

// The sun's light scattered toward the viewer, per unit of sun radiance, at a point whose
// optical depth toward the sun is `tau`, for the cosine `cos_theta` between the view ray's
// direction and the sun's, its octaves apart: x the first (single scattering), y the sum of
// the others before their build-up weight (csk_sun_scattering; the sparse march's parts keep
// them apart). Single scattering is T f_p (paper eq. 1); multiple scattering is approximated
// by octaves (Wrenninge et al. 2013): octave i carries a^i of the light, sees b^i of the
// optical depth and scatters with anisotropy g c^i, where `octaves` = (a, b, c, count); a
// count of 1 is single scattering alone.
vec2 csk_sun_octaves(real tau, real cos_theta, real g, vec4 octaves) {
    return csk_octaves_through(tau, tau, cos_theta, g, octaves);
}

// The octaves with the column incidence (0.5.4's default; a model on trial in 0.5.3:
// csk_reference_lighting's column_incidence in the reference, CLOUDSKY_COLUMN_INCIDENCE in the
// real-time passes), for a point whose optical depth toward the sun is tau_own within its own
// layer and tau_beyond past it (other decks, the thin high layer), and whose own layer's
// optical depth straight up is `column`: the first octave as csk_sun_octaves through both;
// the others came into the layer through the nearer of its sunlit side and its top, and a
// deck's top receives the sun's light per unit area in proportion to the sine of its
// elevation, which the optical depth toward the sun alone leaves out: they see
// min(tau_own, column) + tau_beyond, times mu^p, mu = min(1, (column + floor) / (tau_own +
// floor)) (the floor: the ratio of two optical depths is undefined at a cloud's surface,
// where it fades to 1). The decks above dim the light a deck receives as a filter does; they
// do not change where it enters the deck.
const real CSK_INCIDENCE_FLOOR = 0.1;
// The exponent p of the presets (the cloud pass's, and the reference's unless told otherwise)
// for a cloud of coverage 1.
const real CSK_COLUMN_INCIDENCE_EXPONENT = 1.0;
// The presets' exponent at a point of weather coverage c (0.5.5): p c^3. Only a horizontally
// continuous deck (coverage 1) takes the sun through a flat top alone; broken cloud lets it in
// through its gaps and the sides of its cells, which the incidence leaves out (0.5.4's p = 1
// at every coverage made the broken stratocumulus deck of the truth set 0.74-0.85 of its
// truth, where 0.5.3 without the incidence had it 1.13-1.19). The power 3 was chosen on the
// truth set's fitting half among 0, 3, 4 and 8 (docs/lighting.md, "The incidence by coverage").
real csk_incidence_exponent(real coverage) {
    real c = csk_saturate(coverage);
    return CSK_COLUMN_INCIDENCE_EXPONENT * (c * c * c);
}
vec2 csk_sun_octaves_column(real tau_own, real tau_beyond, real column, real cos_theta, real g, vec4 octaves, real p) {
    real incidence = min(1.0, (column + CSK_INCIDENCE_FLOOR) / (tau_own + CSK_INCIDENCE_FLOOR));
    vec2 split = csk_octaves_through(tau_own + tau_beyond, min(tau_own, column) + tau_beyond, cos_theta, g, octaves);
    return vec2(split.x, split.y * pow(incidence, p));
}

// The same light with the octaves beyond the first weighted by `buildup`
// (csk_octave_buildup, 0 to CSK_BUILDUP_VIEW + CSK_BUILDUP_COVERAGE).
real csk_sun_scattering(real tau, real cos_theta, real g, vec4 octaves, real buildup) {
    vec2 split = csk_sun_octaves(tau, cos_theta, g, octaves);
    return split.x + split.y * buildup;
}

// The weight of the octaves beyond the first over one march step: how much of the light
// that scattered several times is there at the point. Fitted to Mitsuba 3 (docs/lighting.md)
// as the sum of two terms, both averaged over the step as its light is (the transmittance
// falls from `t_front` to `t_back`, the opacity o = 1 - T from o0 to o1), so that long steps
// do not darken the clouds (the front value alone made `high`'s 60 m steps 9% darker):
// - CSK_BUILDUP_VIEW times the square of the cloud's opacity in front of the point along the
//   view ray, (1 - T_view)^2 (its mean over the step (o0^2 + o0 o1 + o1^2) / 3): near the
//   surface the viewer sees, light that scattered several times has mostly escaped (the
//   diffuse field is weaker near a boundary);
// - CSK_BUILDUP_COVERAGE times the weather's coverage at the point (0..1) to the fourth power
//   times the opacity (mean (o0 + o1) / 2): how much cloud there is around the point, smooth
//   across neighbouring rays, still none at the surface. The field of light scattered many
//   times is smooth over a few mean free paths; the view opacity alone follows each ray's
//   own optical depth, which in thin cloud made the light too contrasted (about tau^3 where
//   the truth's is tau times a smooth field).
// With absorption 0 a closed slab of coverage 1 gives back 0.92 of the sun's flux
// (Lighting.SlabConservesEnergyWithinTheApproximationsBound).
const real CSK_BUILDUP_VIEW = 0.81;
const real CSK_BUILDUP_COVERAGE = 0.54;
real csk_octave_buildup(real t_front, real t_back, real coverage) {
    real o0 = 1.0 - t_front;
    real o1 = 1.0 - t_back;
    real c = csk_saturate(coverage);
    return CSK_BUILDUP_VIEW * (o0 * o0 + o0 * o1 + o1 * o1) * (1.0 / 3.0) +
           CSK_BUILDUP_COVERAGE * (c * c) * (c * c) * 0.5 * (o0 + o1);
}

// The same build-up for a step of a part of the ray whose own transmittance falls from
// `t_front` to `t_back`, behind an unknown transmittance x in front of the part: the
// coefficients (b0, b1, b2) of b0 + b1 x + b2 x^2 = csk_octave_buildup(x t_front, x t_back,
// coverage), so that the part's light can be completed once x is known (the sparse march's
// parts, temporal.comp).
vec3 csk_octave_buildup_terms(real t_front, real t_back, real coverage) {
    real c = csk_saturate(coverage);
    real c4 = (c * c) * (c * c);
    return vec3(CSK_BUILDUP_VIEW + CSK_BUILDUP_COVERAGE * c4,
                -(t_front + t_back) * (CSK_BUILDUP_VIEW + 0.5 * CSK_BUILDUP_COVERAGE * c4),
                CSK_BUILDUP_VIEW * (t_front * t_front + t_front * t_back + t_back * t_back) * (1.0 / 3.0));
}

// Ambient radiance scattered at a point of density `density` at height fraction h of the
// layer. `top.w` = 0: the paper's eq. 2, L_ambient (1 - e^-rho) with L_ambient = `paper_ambient`.
// Otherwise (ambient model sky) the in-scattered sky and ground light, from `bottom.rgb` at
// the layer's base to `top.rgb` at its top (csk_ambient_levels).
vec3 csk_ambient_radiance(real density, real h, vec4 top, vec4 bottom, real paper_ambient) {
    if (top.w == 0.0) return vec3(paper_ambient * (1.0 - exp(-density)));
    real f = csk_saturate(h);
    return mix(vec3(bottom.x, bottom.y, bottom.z), vec3(top.x, top.y, top.z), f);
}

// Source radiance at a point: the sun's scattered light (csk_sun_scattering times the sun's
// radiance at the layer, `sun_color`) plus the ambient light (csk_ambient_radiance).
vec3 csk_source_radiance(real sun_scattering, vec3 sun_color, vec3 ambient) {
    return sun_color * sun_scattering + ambient;
}

// The ambient levels of the ambient model sky (csk_ambient_radiance), from the irradiance
// of a horizontal surface under the sky at the layer (`sky_irradiance`) and on the ground
// (`ground_irradiance`: sun and sky; clouds' shadows not counted). At the layer's top a point
// sees the sky above and the cloud below, which sends back most of the sky's light: top =
// k_top E_sky / pi. At its base the cloud above lets little sky light through, and the ground
// sends up its reflection: bottom = k_base E_sky / pi + k_ground albedo E_ground / pi.
// `scale` is the `ambient` setting. The k are fitted to Mitsuba 3 lit by the same sky alone
// (docs/lighting.md, "The ambient levels refitted"): least squares of the ambient term's
// relative error over the truth set's fitting half (the term is linear in the three k), judged
// on its checking half: there the ambient term met its target on 5 of 9 scenes (2 with 0.3's
// 1.597 / 0.532 / 0.887, fitted to the total of four views with the octaves: the sky's light
// came out up to 1.5x too bright there).
void csk_ambient_levels(vec3 sky_irradiance, vec3 ground_irradiance, real ground_albedo, real scale,
                        CSK_INOUT(vec3) top, CSK_INOUT(vec3) bottom) {
    const real k_top = 1.448;
    const real k_base = 0.461;
    const real k_ground = 0.621;
    vec3 sky = sky_irradiance * (1.0 / CSK_PI);
    vec3 ground = ground_irradiance * (ground_albedo / CSK_PI);
    top = sky * (k_top * scale);
    bottom = (sky * k_base + ground * k_ground) * scale;
}

// The largest source radiance any sample of a ray can have: no shadow toward the sun, the
// octaves fully built up, the brightest ambient (the paper's with density 1, the densities
// being below 1). It bounds the radiance a reconstruction may carry per unit of opacity
// (temporal.comp).
vec3 csk_source_bound(real cos_theta, real g, vec4 octaves, vec3 sun_color, vec4 top, vec4 bottom,
                      real paper_ambient) {
    vec3 ambient = top.w == 0.0 ? vec3(paper_ambient * (1.0 - exp(-1.0)))
                                : max(vec3(top.x, top.y, top.z), vec3(bottom.x, bottom.y, bottom.z));
    return sun_color * csk_sun_scattering(0.0, cos_theta, g, octaves, CSK_BUILDUP_VIEW + CSK_BUILDUP_COVERAGE) + ambient;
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

// The thin high layer (cirrus, csk_settings.cirrus_*): a sheet at one altitude, crossed at a
// single point by a view ray. Its pattern is the base noise's Worley fBm (the G, B, A octaves)
// on the plane of the volume's height CSK_CIRRUS_NOISE_V, at the base noise's own frequency
// (a whole number of tiles per world period, like every field); `coverage` (0..1) of it is
// cloud, thickening as the square of how far above the threshold, to CSK_CIRRUS_MAX_OPACITY.
const real CSK_CIRRUS_MAX_OPACITY = 0.5;
const real CSK_CIRRUS_NOISE_V = 0.37;
const real CSK_CIRRUS_PHASE_G = 0.7; // ice crystals scatter forward
vec3 csk_cirrus_uvw(real x, real z, vec3 offset, real frequency) {
    return vec3((x + offset.x) * frequency, CSK_CIRRUS_NOISE_V, (z + offset.z) * frequency);
}
real csk_cirrus_opacity(vec4 noise, real coverage) {
    real fbm = dot(vec3(noise.y, noise.z, noise.w), vec3(0.625, 0.25, 0.125));
    real d = csk_saturate((fbm - (1.0 - coverage)) / max(coverage, 1e-3));
    return CSK_CIRRUS_MAX_OPACITY * d * d;
}
// The sheet's source radiance (its light per unit opacity): the sun through the ice's phase
// function, and the ambient of the layers' top (csk_ambient_radiance at h = 1).
vec3 csk_cirrus_source(real cos_sun, vec3 sun_color, vec4 top, vec4 bottom, real paper_ambient) {
    return csk_source_radiance(csk_phase_hg(cos_sun, CSK_CIRRUS_PHASE_G), sun_color,
                               csk_ambient_radiance(1.0, 1.0, top, bottom, paper_ambient));
}

#endif // CSK_CLOUD_MODEL_GLSL
