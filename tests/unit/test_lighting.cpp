// The lighting model (docs/lighting.md): multiple-scattering octaves, the ambient model sky,
// and energy conservation of a slab of cloud rendered by the CPU reference.
#include "frame_setup.h"
#include "model/atmosphere.h"
#include "model/cloud_model.hpp"

#include "../../sample_sim/host/camera.h"

#include <cloudsky/cloudsky_reference.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <random>
#include <vector>

namespace m = csk::model;

namespace {

TEST(Lighting, OneOctaveIsSingleScattering) {
    for (double tau : {0.0, 0.3, 2.0, 9.0})
        for (double cos_theta : {-1.0, -0.2, 0.5, 1.0}) {
            const double one = m::csk_sun_scattering(tau, cos_theta, 0.5, m::vec4(0.5, 0.5, 0.5, 1.0), 0.3);
            EXPECT_DOUBLE_EQ(one, m::csk_phase_hg(cos_theta, 0.5) * std::exp(-tau));
        }
}

TEST(Lighting, OctavesAddLightWithinTheirGeometricBound) {
    const m::vec4 shape(0.5, 0.5, 0.5, 0.0);
    for (double tau : {0.0, 1.0, 5.0, 40.0}) {
        double previous = 0.0;
        for (int count = 1; count <= 8; ++count) {
            m::vec4 o = shape;
            o.w = count;
            const double s = m::csk_sun_scattering(tau, 0.3, 0.6, o, 1.0);
            EXPECT_GT(s, previous) << "tau " << tau << ", " << count << " octaves";
            previous = s;
            // At the surface the viewer sees (no buildup), only single scattering.
            EXPECT_DOUBLE_EQ(m::csk_sun_scattering(tau, 0.3, 0.6, o, 0.0), m::csk_phase_hg(0.3, 0.6) * std::exp(-tau));
        }
        // Octave i is at most a^i times the largest phase value and e^(-b^i tau): the sum is
        // bounded by the geometric series; deep inside, the higher octaves dominate.
        EXPECT_LE(previous, 2.0 * m::csk_phase_hg(1.0, 0.6));
    }
    const double deep_single = m::csk_sun_scattering(20.0, 0.0, 0.5, m::vec4(0.5, 0.5, 0.5, 1.0), 0.81);
    const double deep_multiple = m::csk_sun_scattering(20.0, 0.0, 0.5, m::vec4(0.5, 0.5, 0.5, 3.0), 0.81);
    EXPECT_GT(deep_multiple, 1e4 * deep_single) << "light reaches deep into the cloud through the octaves";
}

TEST(Lighting, OctaveBuildupIsTheStepsMeanOfTheViewAndCoverageTerms) {
    const double view = m::CSK_BUILDUP_VIEW, cover = m::CSK_BUILDUP_COVERAGE;
    // A thin step: the opacity in front squared, plus the coverage to the fourth power (clamped
    // to 0..1) times the opacity.
    EXPECT_NEAR(m::csk_octave_buildup(0.3, 0.3, 0.0), view * 0.49, 1e-12);
    EXPECT_NEAR(m::csk_octave_buildup(0.3, 0.3, 0.5), view * 0.49 + cover * 0.0625 * 0.7, 1e-12);
    EXPECT_NEAR(m::csk_octave_buildup(0.0, 0.0, 3.0), view + cover, 1e-12);
    // None at the surface the viewer sees, whatever the coverage.
    EXPECT_EQ(m::csk_octave_buildup(1.0, 1.0, 1.0), 0.0);
    EXPECT_EQ(m::csk_octave_buildup(0.5, 0.5, -1.0), view * 0.25);
    // A long step: the mean of each term weighted by the light each part of the step adds
    // (dT), integrated numerically, whatever the step's optical depth.
    const double coverage = 0.7, c4 = std::pow(coverage, 4.0);
    for (double t_front : {1.0, 0.8, 0.2})
        for (double optical_depth : {0.05, 1.0, 6.0}) {
            const double t_back = t_front * std::exp(-optical_depth);
            double weighted = 0.0, weight = 0.0;
            const int n = 20000;
            for (int k = 0; k < n; ++k) {
                const double t0 = t_front * std::exp(-optical_depth * k / n);
                const double t1 = t_front * std::exp(-optical_depth * (k + 1) / n);
                const double o = 1.0 - 0.5 * (t0 + t1);
                weighted += (view * o * o + cover * c4 * o) * (t0 - t1);
                weight += t0 - t1;
            }
            EXPECT_NEAR(m::csk_octave_buildup(t_front, t_back, coverage), weighted / weight, 1e-6)
                << "front " << t_front << ", step optical depth " << optical_depth;
        }
}

// The ambient levels the frame setup gives a layer at 2750 m for a sun at elevation sine sun_y.
void levels(double sun_y, double albedo, double scale, m::vec3* top, m::vec3* bottom) {
    const m::vec3 sun(std::sqrt(std::max(1.0 - sun_y * sun_y, 0.0)), sun_y, 0.0);
    const csk::SkyLight light = csk::sky_light(sun, 20.0, 2750.0);
    m::csk_ambient_levels(light.sky_irradiance_layer,
                          light.sun_at_ground * std::max(sun_y, 0.0) + light.sky_irradiance_ground, albedo, scale,
                          *top, *bottom);
}

// The sparse march's parts (clouds.comp) do not know the transmittance x in front of them:
// their light is the first octave plus the others times the build-up, completed as a
// polynomial in x once x is known: the polynomial gives back the build-up exactly, and the
// octaves apart are their definition.
TEST(Lighting, PartsOfARayCompleteTheirLightOnceTheTransmittanceInFrontIsKnown) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const m::vec4 octaves(1.0, 0.15, 0.35, 4.0);
    for (int i = 0; i < 1000; ++i) {
        const double t_front = unit(rng), t_back = t_front * unit(rng), x = unit(rng), coverage = 1.2 * unit(rng);
        const m::vec3 b = m::csk_octave_buildup_terms(t_front, t_back, coverage);
        EXPECT_NEAR(b.x + x * (b.y + x * b.z), m::csk_octave_buildup(x * t_front, x * t_back, coverage), 1e-12);
        // The octaves apart, against their definition (a^i of the light, b^i of the depth, g c^i).
        const double tau = 5.0 * unit(rng), cos_theta = 2.0 * unit(rng) - 1.0;
        const m::vec2 parts = m::csk_sun_octaves(tau, cos_theta, 0.5, octaves);
        double higher = 0.0;
        for (int k = 1; k < 4; ++k)
            higher += std::pow(1.0, k) * m::csk_phase_hg(cos_theta, 0.5 * std::pow(0.35, k)) * std::exp(-std::pow(0.15, k) * tau);
        EXPECT_NEAR(parts.x, m::csk_phase_hg(cos_theta, 0.5) * std::exp(-tau), 1e-12);
        EXPECT_NEAR(parts.y, higher, 1e-12);
    }
}

// The column incidence's real-time column (csk_profile_column, 0.5.3) from one sample's
// density: under base noise that does not change with height (what the profile column
// assumes) it is the detailed density integrated up to the type's top, for every type,
// coverage and height, within its four midpoint evaluations' error (8%, or 0.003 of the layer's
// thickness where a thin sample's column ends between two of them); none above the top.
TEST(Lighting, ProfileColumnIsTheDensityIntegratedUpToTheTypesTop) {
    const double erosion = 0.4;
    const m::vec4 mean_detail(m::CSK_DETAIL_FBM_MEAN, m::CSK_DETAIL_FBM_MEAN, m::CSK_DETAIL_FBM_MEAN, 0.0);
    const m::vec4 noise(0.8, 0.3, 0.4, 0.5);
    auto density = [&](double coverage, double type, double h) {
        const double base = m::csk_base_density(noise, coverage, type, h);
        return base > 0.0 ? m::csk_detailed_density(base, mean_detail, h, erosion) : 0.0;
    };
    int compared = 0;
    for (double type : {0.0, 0.5, 1.0})
        for (double coverage : {0.6, 0.9, 1.0})
            for (double h : {0.05, 0.1, 0.2, 0.4, 0.7}) {
                const double base = m::csk_base_density(noise, coverage, type, h);
                const double column = m::csk_profile_column(base, coverage, type, h, erosion);
                const double top = m::csk_height_gradient_top(type);
                if (base <= 0.0 || h >= top) {
                    EXPECT_EQ(column, 0.0) << "type " << type << ", coverage " << coverage << ", h " << h;
                    continue;
                }
                double exact = 0.0;
                const int n = 4000;
                for (int i = 0; i < n; ++i) exact += density(coverage, type, h + (i + 0.5) * (top - h) / n) * (top - h) / n;
                EXPECT_NEAR(column, exact, 0.08 * exact + 0.003)
                    << "type " << type << ", coverage " << coverage << ", h " << h;
                ++compared;
            }
    EXPECT_GT(compared, 20);
    // A denser sample (a lower fBm threshold) has the larger column; at the top, none.
    const double thin = m::csk_profile_column(m::csk_base_density(m::vec4(0.5, 0.3, 0.4, 0.5), 1.0, 0.0, 0.1), 1.0, 0.0, 0.1, erosion);
    const double dense = m::csk_profile_column(m::csk_base_density(noise, 1.0, 0.0, 0.1), 1.0, 0.0, 0.1, erosion);
    EXPECT_GT(dense, thin);
    EXPECT_EQ(m::csk_profile_column(0.5, 1.0, 0.0, m::CSK_STRATUS_TOP, erosion), 0.0);
}

// The column incidence of a deck under other decks (0.5.4): the decks above dim the light that
// reaches it, as a filter of their optical depth, and do not change where it enters the deck.
// At a lower deck's top (no cloud of its own toward the sun or above) every octave is the one of
// that optical depth alone; 0.5.3's form took the incidence from the whole optical depth toward
// the sun and so left almost none of the higher octaves there (mu = 0.1 / 3.1 under 3 of
// optical depth).
TEST(Lighting, ColumnIncidenceOfADeckUnderOthersIsItsOwnLayers) {
    const m::vec4 octaves(1.0, 0.15, 0.35, 4.0);
    for (double cos_theta : {-0.5, 0.2, 0.9})
        for (double beyond : {0.0, 0.5, 3.0, 20.0}) {
            const m::vec2 top = m::csk_sun_octaves_column(0.0, beyond, 0.0, cos_theta, 0.5, octaves, 1.0);
            const m::vec2 plain = m::csk_sun_octaves(beyond, cos_theta, 0.5, octaves);
            EXPECT_NEAR(top.x, plain.x, 1e-12 * plain.x) << "beyond " << beyond;
            EXPECT_NEAR(top.y, plain.y, 1e-12 * plain.y) << "beyond " << beyond;
            // Inside the deck (3 of its own optical depth toward a low sun, 0.6 up its column):
            // the decks above scale each octave by its own share of their optical depth.
            const m::vec2 inside = m::csk_sun_octaves_column(3.0, beyond, 0.6, cos_theta, 0.5, octaves, 1.0);
            const m::vec2 alone = m::csk_sun_octaves_column(3.0, 0.0, 0.6, cos_theta, 0.5, octaves, 1.0);
            EXPECT_NEAR(inside.x, alone.x * std::exp(-beyond), 1e-12 * alone.x);
            EXPECT_LE(inside.y, alone.y * std::exp(-0.15 * 0.15 * 0.15 * beyond) * (1.0 + 1e-12));
            EXPECT_GE(inside.y, alone.y * std::exp(-0.15 * beyond) * (1.0 - 1e-12));
        }
}

TEST(Lighting, AmbientModelSkyIsFiniteFromNoonToNight) {
    for (double sun_y = -1.0; sun_y <= 1.0; sun_y += 0.05) {
        m::vec3 top, bottom;
        levels(sun_y, 0.15, 1.0, &top, &bottom);
        for (int c = 0; c < 3; ++c) {
            EXPECT_TRUE(std::isfinite(top[c]) && top[c] >= 0.0) << "sun_y " << sun_y;
            EXPECT_TRUE(std::isfinite(bottom[c]) && bottom[c] >= 0.0) << "sun_y " << sun_y;
        }
        if (sun_y > 0.3) {
            // Over a dark ground, the sky's light is strongest at the layer's top (over a
            // bright one, the base can be brighter: the ground's reflection of the sun).
            m::vec3 dark_top, dark_bottom;
            levels(sun_y, 0.001, 1.0, &dark_top, &dark_bottom);
            EXPECT_GT(dark_top.b, dark_bottom.b) << "sun_y " << sun_y;
            EXPECT_GT(top.b, top.r) << "the sky's light is blue";
        }
    }
    m::vec3 noon_top, noon_bottom, night_top, night_bottom;
    levels(1.0, 0.15, 1.0, &noon_top, &noon_bottom);
    levels(-0.5, 0.15, 1.0, &night_top, &night_bottom);
    EXPECT_LT(night_top.b, 0.05 * noon_top.b) << "night";
    // `ambient` scales it; ground_albedo brightens the base only.
    m::vec3 top1, bottom1, top2, bottom2, top3, bottom3;
    levels(0.7, 0.15, 1.0, &top1, &bottom1);
    levels(0.7, 0.15, 2.0, &top2, &bottom2);
    levels(0.7, 0.6, 1.0, &top3, &bottom3);
    EXPECT_NEAR(top2.g, 2.0 * top1.g, 1e-12);
    EXPECT_DOUBLE_EQ(top3.g, top1.g);
    EXPECT_GT(bottom3.g, bottom1.g);
}

// --- the sky: its tables against a brute-force integration of the same atmosphere ------

TEST(Sky, TablesMatchBruteForceIntegration) {
    const csk::AtmosphereTables& tables = csk::atmosphere_tables();
    // Transmittance: the LUT against the integral with 2000 steps.
    double worst_t = 0.0;
    for (double altitude : {10.0, 1500.0, 9000.0, 40000.0})
        for (double mu : {-0.05, 0.0, 0.02, 0.1, 0.3, 0.7, 1.0}) {
            const double r = m::csk_atmo_camera_radius(altitude);
            if (m::csk_atmo_ground_hit(r, mu) >= 0.0) continue;
            const m::vec3 lut = tables.transmittance_at(r, mu), exact = m::csk_transmittance_to_top(r, mu, 2000);
            for (int c = 0; c < 3; ++c)
                if (exact[c] > 0.1) worst_t = std::max(worst_t, std::fabs(lut[c] / exact[c] - 1.0));
        }
    std::printf("[ sky       ] transmittance LUT vs 2000-step integral: worst %.3f%% (where above 0.1)\n", 100 * worst_t);
    EXPECT_LT(worst_t, 0.01);

    // Psi_ms: the LUT between its texels against the texel's integral evaluated there; after
    // sunset (mu_sun < 0) it falls by orders of magnitude within a texel, so there the bound
    // is 1% of its value with the sun overhead.
    double worst_ms = 0.0;
    for (double altitude : {700.0, 5000.0, 30000.0}) {
        const double r = m::csk_atmo_camera_radius(altitude);
        const double noon = csk::direct_multiscattering(r, 1.0).g;
        for (double mu_sun : {-0.1, 0.05, 0.33, 0.81}) {
            const m::vec3 lut = tables.multiscattering_at(r, mu_sun), exact = csk::direct_multiscattering(r, mu_sun);
            worst_ms = std::max(worst_ms, std::fabs(lut.g - exact.g) / (mu_sun < 0.0 ? 0.01 * noon : exact.g));
        }
    }
    std::printf("[ sky       ] multiple-scattering LUT between texels vs its integral: worst %.2f%%\n", 100 * worst_ms);
    EXPECT_LT(worst_ms, 0.015);

    // The sky: the sky-view LUT (as the passes read it: 30 steps per texel, 192 x 108 texels,
    // bilinear) against the march along each exact direction with 400 steps, by luminance.
    // From 10 km up also below the horizontal: the horizon dips 3.2 degrees there, so -1.5
    // sees the sky's limb, -3 grazes the ground's horizon and -5 ends on the ground.
    double num = 0.0, den = 0.0, worst = 0.0;
    for (double altitude : {300.0, 10000.0})
        for (double sun_elevation : {60.0, 10.0, 1.0}) {
            const std::vector<double> elevations = altitude > 5000.0
                                                       ? std::vector<double>{-5.0, -3.0, -1.5, 2.0, 10.0, 30.0, 70.0}
                                                       : std::vector<double>{2.0, 10.0, 30.0, 70.0};
            const double e = sun_elevation * M_PI / 180.0;
            const m::vec3 sun(std::cos(e), std::sin(e), 0.0);
            const double r = m::csk_atmo_camera_radius(altitude);
            csk::ViewSkyTables view;
            csk::build_view_sky_tables(r, sun, glm::dmat4(1.0), 100000.0, &view);
            for (double elevation : elevations)
                for (double azimuth : {0.0, 45.0, 120.0, 180.0}) {
                    const double el = elevation * M_PI / 180.0, az = azimuth * M_PI / 180.0;
                    const m::vec3 dir(std::cos(el) * std::cos(az), std::sin(el), std::cos(el) * std::sin(az));
                    const double horizon = m::csk_horizon_from_nadir(r);
                    const m::vec3 lut(view.sky_view.bilinear(m::csk_sky_view_coords(dir, sun, horizon)));
                    const m::vec3 exact = csk::march_sky(altitude, dir, sun, 400);
                    const double l_lut = glm::dot(lut, m::vec3(0.2126, 0.7152, 0.0722));
                    const double l_exact = glm::dot(exact, m::vec3(0.2126, 0.7152, 0.0722));
                    num += (l_lut - l_exact) * (l_lut - l_exact);
                    den += l_exact * l_exact;
                    worst = std::max(worst, std::fabs(l_lut / l_exact - 1.0));
                }
        }
    std::printf("[ sky       ] sky-view LUT vs brute force: relative RMSE %.3f%%, worst direction %.2f%%\n",
                100 * std::sqrt(num / den), 100 * worst);
    EXPECT_LT(std::sqrt(num / den), 0.01) << "the issue's bound";
}

TEST(Sky, SunsetAndNightStayFinite) {
    for (double sun_elevation : {5.0, 0.0, -2.0, -10.0, -90.0}) {
        const double e = sun_elevation * M_PI / 180.0;
        const m::vec3 sun(std::cos(e), std::sin(e), 0.0);
        csk::ViewSkyTables view;
        csk::build_view_sky_tables(m::csk_atmo_camera_radius(2000.0), sun, glm::dmat4(1.0), 50000.0, &view);
        for (const auto& t : view.sky_view.texels)
            for (int c = 0; c < 4; ++c) ASSERT_TRUE(std::isfinite(t[c]) && t[c] >= 0.0) << sun_elevation;
        for (const auto& t : view.aerial.texels)
            for (int c = 0; c < 4; ++c) ASSERT_TRUE(std::isfinite(t[c]) && t[c] >= 0.0) << sun_elevation;
        const csk::SkyLight light = csk::sky_light(sun, 20.0, 2750.0);
        for (int c = 0; c < 3; ++c) {
            EXPECT_TRUE(std::isfinite(light.sky_irradiance_layer[c]) && light.sky_irradiance_layer[c] >= 0.0);
            EXPECT_TRUE(std::isfinite(light.sun_at_layer[c]) && light.sun_at_layer[c] >= 0.0);
        }
        if (sun_elevation <= -10.0) {
            EXPECT_EQ(light.sun_at_ground.g, 0.0) << "the sun is below the horizon";
        }
    }
}

TEST(Lighting, PaperAmbientIsTheEquation) {
    const m::vec3 a = m::csk_ambient_radiance(0.7, 0.4, m::vec4(1.0, 2.0, 3.0, 0.0), m::vec4(0.0), 1.2);
    EXPECT_DOUBLE_EQ(a.x, 1.2 * (1.0 - std::exp(-0.7)));
    const m::vec3 b = m::csk_ambient_radiance(0.7, 0.25, m::vec4(1.0, 2.0, 3.0, 1.0), m::vec4(3.0, 2.0, 1.0, 0.0), 1.2);
    EXPECT_DOUBLE_EQ(b.x, 2.5);
    EXPECT_DOUBLE_EQ(b.z, 1.5);
}

// --- energy: a slab of cloud lit by the sun ---------------------------------------------
//
// The cloud model has no absorption (its single-scattering albedo is 1), so every bit of
// sunlight that enters a closed cloud must leave it: reflected up, scattered down, or through
// unscattered. For a horizontally uniform slab the fluxes per unit area obey
//   F_up + F_down + E mu_sun <T_direct> = E mu_sun.
// F_up and F_down integrate the reference's scattered radiance (its cloud image) over the
// hemispheres seen from above and below the layer, face by face of a cube map; <T_direct> is
// the mean transmittance along the sun's direction through columns of the exported density.

struct Slab {
    csk_settings settings{};
    std::vector<uint8_t> weather; // uniform: coverage 1, stratocumulus
    csk_reference_weather host{};
    csk_reference_options options{};
    double sun_elevation_deg = 60.0;

    explicit Slab(uint32_t octaves) {
        csk_settings_default(CSK_PRESET_REFERENCE, &settings);
        settings.layer_bottom_m = 1500.0f;
        settings.layer_top_m = 2300.0f;
        settings.planet_radius_m = 1e12f; // flat
        settings.ambient = 0.0f;          // the sun alone
        settings.light_distance_m = 3000.0f;
        settings.scattering_octaves = octaves;
        settings.wind_speed_mps = 0.0f;
        weather.resize(256 * 256 * 4);
        for (size_t i = 0; i < weather.size(); i += 4) {
            weather[i] = 255;
            weather[i + 2] = 128;
            weather[i + 3] = 255;
        }
        host.type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
        host.map_size = 256;
        host.texels = weather.data();
        options.next = &host;
        options.step_m = 20.0f;
        options.light_step_m = 20.0f;
    }

    csk_frame frame(double altitude, double yaw_deg, double pitch_deg) const {
        csk_frame f{};
        f.camera_position[1] = altitude;
        host::CameraPose pose{yaw_deg, pitch_deg, 90.0};
        const auto v = host::view_matrix(pose);
        const auto p = host::projection_matrix(pose, 1.0);
        std::memcpy(f.view_matrix, v.data(), sizeof f.view_matrix);
        std::memcpy(f.projection_matrix, p.data(), sizeof f.projection_matrix);
        const double e = sun_elevation_deg * M_PI / 180.0;
        f.sun_direction[0] = float(std::cos(e) * std::sin(0.7));
        f.sun_direction[1] = float(std::sin(e));
        f.sun_direction[2] = float(-std::cos(e) * std::cos(0.7));
        f.time_s = 0.0;
        return f;
    }

    // Scattered flux through a horizontal plane at `altitude`, over the hemisphere below
    // (looking down, from above the layer) or above it: the cube's face toward the pole, and
    // the halves of the four side faces on that side.
    double flux(double altitude, bool downward, uint32_t n) const {
        double sum = 0.0;
        std::vector<float> color(size_t(n) * n * 4), cloud(color.size());
        auto face = [&](double yaw, double pitch, bool pole) {
            const csk_frame f = frame(altitude, yaw, pitch);
            EXPECT_EQ(csk_reference_render(&settings, &f, n, n, &options, color.data(), cloud.data()), CSK_SUCCESS)
                << csk_reference_last_error();
            for (uint32_t y = 0; y < n; ++y)
                for (uint32_t x = 0; x < n; ++x) {
                    const double u = (x + 0.5) / n * 2.0 - 1.0, v = (y + 0.5) / n * 2.0 - 1.0;
                    const double r2 = 1.0 + u * u + v * v;
                    const double solid_angle = (2.0 / n) * (2.0 / n) / (r2 * std::sqrt(r2));
                    // Image rows run top to bottom: v < 0 is above the horizon on a side face.
                    double cos_vertical = pole ? 1.0 / std::sqrt(r2) : (downward ? v : -v) / std::sqrt(r2);
                    if (cos_vertical <= 0.0) continue;
                    sum += cloud[(size_t(y) * n + x) * 4] * cos_vertical * solid_angle;
                }
        };
        face(0.0, downward ? -90.0 : 90.0, true);
        for (double yaw : {0.0, 90.0, 180.0, 270.0}) face(yaw, 0.0, false);
        return sum;
    }

    // Mean transmittance along the sun's direction through the layer, over random columns.
    double direct_transmittance(uint32_t columns) const {
        const csk_frame f = frame(1000.0, 0.0, 0.0);
        const double e = sun_elevation_deg * M_PI / 180.0;
        const double ds = 2.0;
        const double length = (settings.layer_top_m - settings.layer_bottom_m) / std::sin(e);
        const uint32_t steps = uint32_t(length / ds);
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> where(-2048.0, 2048.0);
        std::vector<double> points;
        for (uint32_t c = 0; c < columns; ++c) {
            const double x = where(rng), z = where(rng);
            for (uint32_t i = 0; i < steps; ++i) {
                const double t = (i + 0.5) * ds;
                points.push_back(x + t * f.sun_direction[0]);
                points.push_back(settings.layer_bottom_m + t * f.sun_direction[1]);
                points.push_back(z + t * f.sun_direction[2]);
            }
        }
        std::vector<float> density(points.size() / 3);
        EXPECT_EQ(csk_reference_sample_density(&settings, &f, &options, density.size(), points.data(), density.data()),
                  CSK_SUCCESS)
            << csk_reference_last_error();
        double sum = 0.0;
        for (uint32_t c = 0; c < columns; ++c) {
            double tau = 0.0;
            for (uint32_t i = 0; i < steps; ++i) tau += density[size_t(c) * steps + i];
            sum += std::exp(-double(settings.absorption) * tau * ds);
        }
        return sum / columns;
    }

    // (F_up + F_down + E mu <T>) / (E mu): 1 for exact light transport.
    double energy_ratio(uint32_t n) const {
        const double incoming = double(settings.sun_intensity) * std::sin(sun_elevation_deg * M_PI / 180.0);
        const double up = flux(settings.layer_top_m + 300.0, true, n);
        const double down = flux(settings.layer_bottom_m - 300.0, false, n);
        const double direct = direct_transmittance(192);
        std::printf("[ energy    ] %u octave(s): reflected %.4f, scattered down %.4f, direct %.4f, sum %.4f of the "
                    "incoming flux\n",
                    settings.scattering_octaves, up / incoming, down / incoming, direct, (up + down) / incoming + direct);
        return (up + down) / incoming + direct;
    }
};

TEST(Lighting, SlabConservesEnergyWithinTheApproximationsBound) {
    // Single scattering loses most of the light: on this slab (optical depth about 3
    // vertically) only 17% of the incoming flux leaves it.
    const double single = Slab(1).energy_ratio(20);
    EXPECT_LT(single, 0.3);
    // The presets' octaves (fitted to Mitsuba's images of a cumulus cluster) give back most
    // of it but not all: the stated bound (docs/lighting.md) is 0.5..1.05 of the incoming
    // flux: never more light than came in, at least half of it (measured: 0.92).
    const double octaves = Slab(0).energy_ratio(20);
    EXPECT_GT(octaves, 0.5);
    EXPECT_LT(octaves, 1.05);
    // And the extreme settings stay within energy conservation only where they should: all
    // eight octaves at full strength create light, which is why the range is documented.
    Slab strong(8);
    strong.settings.octave_attenuation = 1.0f;
    strong.settings.octave_extinction = 0.001f;
    EXPECT_GT(strong.energy_ratio(12), 1.05) << "the bound is a property of the fitted values, not of every setting";
}

// --- the reference against an independent path tracer ----------------------------------
//
// tests/data/mitsuba holds Mitsuba 3's renders (volpath limited to single scattering, HG
// phase, a directional sun; 8192 samples per pixel at 128x80, box-filtered to 64x40) of the
// density field cloudsky-sim --export-density wrote at 10 m voxels for one cumulus cluster
// (bench/truth/truth.py: the views "side" and "behind"). The reference, with one octave and
// no ambient, renders the same camera at 128x80 and is box-filtered the same way.

struct TruthView {
    const char* name;
    double sun_azimuth_deg, sun_elevation_deg;
};

// truth.py's weather_image: a disc of cloud of peak coverage 0.8 and radius 900 m at
// x = 0, z = -3000 m, type 1 (cumulus), on the 512^2 map of a 65536 m period, quantised as
// cloudsky-sim's --weather loader does.
std::vector<uint8_t> cluster_weather() {
    const int n = 512;
    const double period = 65536.0, cell = period / n, radius = 900.0;
    std::vector<uint8_t> texels(size_t(n) * n * 4, 0);
    auto wrap = [&](double d) { return std::fmod(std::fmod(d + period / 2, period) + period, period) - period / 2; };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double dx = wrap((i + 0.5) * cell - 0.0), dz = wrap((j + 0.5) * cell + 3000.0);
            const double d = std::sqrt(dx * dx + dz * dz) / radius;
            const float coverage = float(0.8 * std::clamp(1.0 - d * d, 0.0, 1.0));
            uint8_t* t = &texels[(size_t(j) * n + i) * 4];
            t[0] = uint8_t(std::floor(double(coverage) * 255.0 + 0.5));
            t[2] = 255;
            t[3] = 255;
        }
    return texels;
}

std::vector<float> read_truth(const std::string& name, size_t floats) {
    const std::string path = std::string(CSK_TEST_DATA_DIR) + "/mitsuba/mitsuba_ss_" + name + "_64x40.f32";
    std::vector<float> data(floats, 0.0f);
    FILE* f = std::fopen(path.c_str(), "rb");
    EXPECT_NE(f, nullptr) << path;
    if (!f) return data;
    EXPECT_EQ(std::fread(data.data(), sizeof(float), floats, f), floats) << path;
    std::fclose(f);
    return data;
}

TEST(Lighting, ReferenceMatchesMitsubaSingleScattering) {
    const std::vector<uint8_t> weather = cluster_weather();
    csk_reference_weather host{};
    host.type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
    host.map_size = 512;
    host.texels = weather.data();
    csk_reference_options options{};
    options.next = &host;
    options.step_m = 4.0f;
    options.light_step_m = 4.0f;
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    s.ambient = 0.0f;
    s.light_distance_m = 6000.0f; // past the box: Mitsuba's shadow rays leave it
    s.scattering_octaves = 1;
    s.aerial_perspective = CSK_TOGGLE_OFF; // Mitsuba's scene has no atmosphere
    const uint32_t w = 64, h = 40;
    for (const TruthView& v : {TruthView{"side", 90.0, 20.0}, TruthView{"behind", 180.0, 30.0}}) {
        csk_frame f{};
        f.camera_position[0] = 0.0;
        f.camera_position[1] = 2200.0;
        f.camera_position[2] = 1500.0;
        const host::CameraPose pose{0.0, 2.0, 34.0};
        const auto view = host::view_matrix(pose);
        const auto projection = host::projection_matrix(pose, double(w) / h);
        std::memcpy(f.view_matrix, view.data(), sizeof f.view_matrix);
        std::memcpy(f.projection_matrix, projection.data(), sizeof f.projection_matrix);
        const auto sun = host::direction_from_angles(v.sun_azimuth_deg, v.sun_elevation_deg);
        for (int i = 0; i < 3; ++i) f.sun_direction[i] = float(sun[size_t(i)]);
        std::vector<float> color(size_t(4) * w * h * 4), cloud(color.size());
        ASSERT_EQ(csk_reference_render(&s, &f, 2 * w, 2 * h, &options, color.data(), cloud.data()), CSK_SUCCESS)
            << csk_reference_last_error();
        std::vector<float> truth = read_truth(v.name, size_t(w) * h * 3);
        // Mitsuba's sun was white (sun_intensity); the reference's clouds are lit by the sun
        // through the atmosphere above the layer (each channel's transport is independent).
        const m::vec3 sun_dir(sun[0], sun[1], sun[2]);
        const m::vec3 sun_color = csk::sky_light(sun_dir, s.sun_intensity, 0.5 * (s.layer_bottom_m + s.layer_top_m)).sun_at_layer;
        for (size_t i = 0; i < truth.size(); ++i) truth[i] *= float(sun_color[int(i % 3)] / s.sun_intensity);
        double num = 0.0, den = 0.0, ours_sum = 0.0, truth_sum = 0.0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) {
                    double ours = 0.0;
                    for (uint32_t k = 0; k < 4; ++k)
                        ours += cloud[((size_t(2 * y + k / 2) * 2 * w) + 2 * x + k % 2) * 4 + size_t(c)];
                    ours *= 0.25;
                    const double t = truth[(size_t(y) * w + x) * 3 + size_t(c)];
                    num += (ours - t) * (ours - t);
                    den += t * t;
                    ours_sum += ours;
                    truth_sum += t;
                }
        const double rel_rmse = std::sqrt(num / den);
        std::printf("[ mitsuba   ] %s: reference / Mitsuba single scattering: mean %.4f, relative RMSE %.2f%%\n",
                    v.name, ours_sum / truth_sum, 100.0 * rel_rmse);
        EXPECT_NEAR(ours_sum / truth_sum, 1.0, 0.01) << v.name;
        EXPECT_LT(rel_rmse, 0.02) << v.name << ": the issue's bound (Mitsuba's own noise is about 0.5% here)";
    }
}

// --- each lighting term against its own path-traced truth (issue 28) --------------------
//
// tests/data/mitsuba also holds, for five scenes of bench/truth/truth_set.py's truth set (two
// of its fitting half, three of its checking half), Mitsuba's full multiple scattering of the
// sun alone (white, sun_intensity; mitsuba_ms_*) and of the sky and ground alone (cloudsky's
// sky as an environment, the ground below the horizon; mitsuba_sky_*), 8192 samples per
// pixel at 64x40 (2048 for the overcast deck; box-filtered pixels; Mitsuba's noise 0.8-3.4%). The terms are checked one
// by one, so that no term's error hides another's: the octaves (the reference with ambient
// 0) against the sun alone, the ambient (the reference with ambient 1 less the one with
// ambient 0: the image is linear in its source terms, and no setting turns the sun's term
// off alone) against the sky alone, and their sum against the sum. The bounds are the errors
// measured when the truth set was made (docs/lighting.md, "Truth set (issue 28)") plus a
// margin, so that a change of the lighting that makes any term worse on these scenes fails;
// they are not the targets, which the lighting does not meet yet on these scenes.

struct TruthWeather {
    bool deck;               // a square deck (flat coverage, a smooth 300 m edge) or a disc
    double coverage, size_m; // peak coverage; the disc's radius or the deck's half side
    double type;             // 0 stratus .. 1 cumulus
};

struct TruthScene {
    const char* name;
    TruthWeather weather;
    double camera[3], yaw_deg, pitch_deg, fov_deg, sun_azimuth_deg, sun_elevation_deg, light_distance_m;
    // The present errors' bounds, per term (octaves, ambient, full): |mean ratio - 1| and
    // the relative RMSE against the committed (noisy) truth.
    double mean_bound[3], rmse_bound[3];
    // The reference's pixels per truth pixel along each axis, box-filtered: 2 as truth_set.py
    // renders, or 1 as its fast form does (the overcast deck, whose light marches cross
    // kilometres of cloud: 4x the time at 2).
    uint32_t supersample = 2;
};

// truth_set.py's weather_image at x = 0, z = -3000 m on the 512^2 map of a 65536 m period,
// quantised as cloudsky-sim's --weather loader does.
std::vector<uint8_t> truth_weather(const TruthWeather& w) {
    const int n = 512;
    const double period = 65536.0, cell = period / n;
    std::vector<uint8_t> texels(size_t(n) * n * 4, 0);
    auto wrap = [&](double d) { return std::fmod(std::fmod(d + period / 2, period) + period, period) - period / 2; };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double dx = wrap((i + 0.5) * cell - 0.0), dz = wrap((j + 0.5) * cell + 3000.0);
            double coverage;
            if (w.deck) {
                const double inside = std::clamp((w.size_m - std::max(std::abs(dx), std::abs(dz))) / 300.0, 0.0, 1.0);
                coverage = w.coverage * inside * inside * (3.0 - 2.0 * inside);
            } else {
                const double d = std::sqrt(dx * dx + dz * dz) / w.size_m;
                coverage = w.coverage * std::clamp(1.0 - d * d, 0.0, 1.0);
            }
            uint8_t* t = &texels[(size_t(j) * n + i) * 4];
            t[0] = uint8_t(std::floor(double(float(coverage)) * 255.0 + 0.5));
            t[2] = uint8_t(std::floor(double(float(w.type)) * 255.0 + 0.5));
            t[3] = 255;
        }
    return texels;
}

std::vector<float> read_truth_file(const std::string& file, size_t floats) {
    const std::string path = std::string(CSK_TEST_DATA_DIR) + "/mitsuba/" + file;
    std::vector<float> data(floats, 0.0f);
    FILE* f = std::fopen(path.c_str(), "rb");
    EXPECT_NE(f, nullptr) << path;
    if (!f) return data;
    EXPECT_EQ(std::fread(data.data(), sizeof(float), floats, f), floats) << path;
    std::fclose(f);
    return data;
}

// The scenes' bounds: the error measured (this CPU machine; the reference as truth_set.py
// renders it, at 8 m steps: the same figures as its 4 m to the fourth digit; against the
// committed truth, Mitsuba's noise of 0.8-3.4% left in) plus 1% in the mean and 1.5% in the
// RMSE, rounded up to 0.5%. Measured 2026-12-25 with 0.5.5's lighting: the ambient levels
// refitted on the fitting half (csk_ambient_levels) and the column incidence on (its column
// from each sample's own density, as the cloud pass; its exponent p c^3 by the coverage c,
// csk_incidence_exponent), which takes the overcast deck seen from above from 2.06x the truth
// to 0.88 and costs the cumulus' octaves 0.5-3% (0.5.4's p = 1 at every coverage: 1-8%;
// docs/lighting.md). MEASURED: the mean ratio / relative RMSE then.
const TruthScene kTruthScenes[] = {
    // Fitting half. MEASURED: octaves 0.973 / 14.7%, ambient 0.907 / 12.6%, full 0.954 / 11.9%.
    {"cu900_side30", {false, 0.8, 900.0, 1.0}, {0.0, 2200.0, 1500.0}, 0.0, 2.0, 34.0, 90.0, 30.0, 6000.0,
     {0.04, 0.105, 0.06}, {0.165, 0.145, 0.135}},
    // MEASURED: octaves 0.978 / 13.7%, ambient 0.909 / 12.0%, full 0.956 / 9.9%.
    {"wisps_side30", {false, 0.6, 1200.0, 1.0}, {0.0, 2200.0, 1500.0}, 0.0, 2.0, 40.0, 90.0, 30.0, 6000.0,
     {0.035, 0.105, 0.055}, {0.155, 0.14, 0.115}},
    // Checking half. MEASURED: octaves 0.750 / 29.9%, ambient 0.936 / 11.1%, full 0.798 / 24.2%.
    {"cu1800_behind30", {false, 0.8, 1800.0, 1.0}, {0.0, 2400.0, 4500.0}, 0.0, 3.0, 40.0, 180.0, 30.0, 6000.0,
     {0.265, 0.075, 0.215}, {0.315, 0.13, 0.26}},
    // MEASURED: octaves 0.927 / 9.7%, ambient 0.836 / 23.0%, full 0.920 / 10.1%.
    {"wisps_toward3", {false, 0.6, 1200.0, 1.0}, {0.0, 2200.0, 1500.0}, 0.0, 2.0, 40.0, 0.0, 3.0, 12000.0,
     {0.085, 0.175, 0.09}, {0.115, 0.25, 0.12}},
    // The overcast deck from above, sun 12 degrees to the side (2048 samples a pixel, noise
    // 3.4% / 1.4%; 64x40 rendered as is). Without the column incidence the octaves were 2.35x
    // Mitsuba's and the full image 2.06x (105.7% RMSE). MEASURED: octaves 0.839 / 17.7%,
    // ambient 1.003 / 10.6%, full 0.882 / 13.9%.
    {"st_above_side12", {true, 1.0, 2500.0, 0.0}, {0.0, 2700.0, -500.0}, 0.0, -30.0, 40.0, 90.0, 12.0, 10000.0,
     {0.175, 0.015, 0.13}, {0.195, 0.125, 0.155}, 1},
};

constexpr uint32_t kTruthW = 64, kTruthH = 40;

// The reference's cloud image of a scene, box-filtered from its supersample: rgb rows.
std::vector<double> render_truth_scene(const TruthScene& v, float ambient) {
    const std::vector<uint8_t> weather = truth_weather(v.weather);
    csk_reference_weather host{};
    host.type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
    host.map_size = 512;
    host.texels = weather.data();
    csk_reference_options options{};
    options.next = &host;
    // 8 m steps (truth_set.py's are 4 m): the same figures to the fourth digit (2026-12-24:
    // every mean and RMSE below), in a quarter of the time (24 s instead of 95 on two cores).
    options.step_m = 8.0f;
    options.light_step_m = 8.0f;
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    s.ambient = ambient;
    s.light_distance_m = float(v.light_distance_m); // past the box: Mitsuba's shadow rays leave it
    s.aerial_perspective = CSK_TOGGLE_OFF;           // Mitsuba's scene has no atmosphere
    csk_frame f{};
    for (int i = 0; i < 3; ++i) f.camera_position[i] = v.camera[i];
    const host::CameraPose pose{v.yaw_deg, v.pitch_deg, v.fov_deg};
    const auto view = host::view_matrix(pose);
    const auto projection = host::projection_matrix(pose, double(kTruthW) / kTruthH);
    std::memcpy(f.view_matrix, view.data(), sizeof f.view_matrix);
    std::memcpy(f.projection_matrix, projection.data(), sizeof f.projection_matrix);
    const auto sun = host::direction_from_angles(v.sun_azimuth_deg, v.sun_elevation_deg);
    for (int i = 0; i < 3; ++i) f.sun_direction[i] = float(sun[size_t(i)]);
    const uint32_t k = v.supersample, w = k * kTruthW, h = k * kTruthH;
    std::vector<float> color(size_t(w) * h * 4), cloud(color.size());
    EXPECT_EQ(csk_reference_render(&s, &f, w, h, &options, color.data(), cloud.data()), CSK_SUCCESS)
        << csk_reference_last_error();
    std::vector<double> out(size_t(kTruthW) * kTruthH * 3, 0.0);
    for (uint32_t y = 0; y < kTruthH; ++y)
        for (uint32_t x = 0; x < kTruthW; ++x)
            for (int c = 0; c < 3; ++c) {
                double sum = 0.0;
                for (uint32_t j = 0; j < k * k; ++j)
                    sum += cloud[((size_t(k * y + j / k) * w) + k * x + j % k) * 4 + size_t(c)];
                out[(size_t(y) * kTruthW + x) * 3 + size_t(c)] = sum / double(k * k);
            }
    return out;
}

// Each scene's two reference renders (ambient 0 and 1), made once for the three tests.
const std::vector<double>& truth_scene_render(size_t scene, bool with_ambient) {
    static std::vector<double> cache[2 * (sizeof kTruthScenes / sizeof kTruthScenes[0])];
    std::vector<double>& image = cache[2 * scene + (with_ambient ? 1 : 0)];
    if (image.empty()) image = render_truth_scene(kTruthScenes[scene], with_ambient ? 1.0f : 0.0f);
    return image;
}

enum TruthTerm { kOctaves = 0, kAmbient = 1, kFull = 2 };

void check_truth_term(TruthTerm term) {
    const char* names[] = {"octaves / Mitsuba, sun alone", "ambient / Mitsuba, sky and ground alone",
                           "reference / Mitsuba, sun + sky + ground"};
    for (size_t k = 0; k < sizeof kTruthScenes / sizeof kTruthScenes[0]; ++k) {
        const TruthScene& v = kTruthScenes[k];
        const size_t n = size_t(kTruthW) * kTruthH * 3;
        std::vector<float> sun_truth = read_truth_file(std::string("mitsuba_ms_") + v.name + "_64x40.f32", n);
        const std::vector<float> sky_truth = read_truth_file(std::string("mitsuba_sky_") + v.name + "_64x40.f32", n);
        // Mitsuba's sun was white (sun_intensity); the reference's clouds are lit by the sun
        // through the atmosphere above the layer (each channel's transport is independent).
        csk_settings s{};
        csk_settings_default(CSK_PRESET_HIGH, &s);
        const auto sun = host::direction_from_angles(v.sun_azimuth_deg, v.sun_elevation_deg);
        const m::vec3 sun_color =
            csk::sky_light(m::vec3(sun[0], sun[1], sun[2]), s.sun_intensity, 0.5 * (s.layer_bottom_m + s.layer_top_m))
                .sun_at_layer;
        const std::vector<double>& sun_only = truth_scene_render(k, false);
        const std::vector<double>* full = term == kOctaves ? nullptr : &truth_scene_render(k, true);
        double num = 0.0, den = 0.0, ours_sum = 0.0, truth_sum = 0.0;
        for (size_t i = 0; i < n; ++i) {
            const double sun_part = sun_truth[i] * sun_color[int(i % 3)] / s.sun_intensity;
            const double t = term == kOctaves ? sun_part : term == kAmbient ? sky_truth[i] : sun_part + sky_truth[i];
            const double ours =
                term == kOctaves ? sun_only[i] : term == kAmbient ? (*full)[i] - sun_only[i] : (*full)[i];
            num += (ours - t) * (ours - t);
            den += t * t;
            ours_sum += ours;
            truth_sum += t;
        }
        const double mean = ours_sum / truth_sum, rel_rmse = std::sqrt(num / den);
        std::printf("[ mitsuba   ] %s: %s: mean %.4f, relative RMSE %.2f%%\n", v.name, names[term], mean,
                    100.0 * rel_rmse);
        EXPECT_NEAR(mean, 1.0, v.mean_bound[term]) << v.name << ": " << names[term];
        EXPECT_LT(rel_rmse, v.rmse_bound[term]) << v.name << ": " << names[term];
    }
}

TEST(Lighting, OctavesMatchMitsubaMultipleScatteringOfTheSunAlone) { check_truth_term(kOctaves); }

TEST(Lighting, AmbientMatchesMitsubaLitByTheSkyAndGroundAlone) { check_truth_term(kAmbient); }

TEST(Lighting, ReferenceMatchesMitsubaLitBySunSkyAndGround) { check_truth_term(kFull); }

// csk_reference_lighting (0.5.3): the sun's and the ambient term alone sum to the image of
// both, and the column models darken what they should (the incidence on by default, 0.5.4).
TEST(Lighting, ReferenceTermsAloneSumToBothAndTheColumnModelsDarkenDecks) {
    Slab slab(0);
    slab.settings.ambient = 1.0f;
    slab.settings.aerial_perspective = CSK_TOGGLE_OFF; // else each image holds the haze in front
    slab.sun_elevation_deg = 12.0;
    const uint32_t n = 16;
    const csk_frame above = slab.frame(slab.settings.layer_top_m + 300.0, 0.0, -60.0);
    const csk_frame below = slab.frame(slab.settings.layer_bottom_m - 300.0, 0.0, 60.0);
    csk_frame f = above;
    auto render = [&](uint32_t terms, float incidence, float dimming, double* out_sum) {
        csk_reference_lighting lighting{};
        lighting.type = CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING;
        lighting.next = &slab.host;
        lighting.terms = terms;
        lighting.column_incidence = incidence;
        lighting.column_sky_dimming = dimming;
        csk_reference_options options = slab.options;
        options.next = &lighting;
        std::vector<float> color(size_t(n) * n * 4), cloud(color.size());
        const csk_result r = csk_reference_render(&slab.settings, &f, n, n, &options, color.data(), cloud.data());
        EXPECT_EQ(r, CSK_SUCCESS) << csk_reference_last_error();
        *out_sum = 0.0;
        for (size_t i = 0; i < cloud.size(); i += 4) *out_sum += cloud[i] + cloud[i + 1] + cloud[i + 2];
        return cloud;
    };
    double both = 0.0, sun = 0.0, ambient = 0.0, plain = 0.0;
    const std::vector<float> image_both = render(0, 0.0f, 0.0f, &both);
    const std::vector<float> image_sun = render(CSK_REFERENCE_TERM_SUN, 0.0f, 0.0f, &sun);
    const std::vector<float> image_ambient = render(CSK_REFERENCE_TERM_AMBIENT, 0.0f, 0.0f, &ambient);
    render(CSK_REFERENCE_TERM_SUN | CSK_REFERENCE_TERM_AMBIENT, 0.0f, 0.0f, &plain);
    EXPECT_EQ(plain, both) << "both bits are every term, as 0 is";
    ASSERT_GT(sun, 0.0);
    ASSERT_GT(ambient, 0.0);
    double worst = 0.0;
    for (size_t i = 0; i < image_both.size(); ++i)
        if (i % 4 != 3) worst = std::max(worst, double(std::fabs(image_sun[i] + image_ambient[i] - image_both[i])));
    EXPECT_LT(worst, 1e-5 * both / double(n * n)) << "the render is linear in its terms";
    // And without the chain the image is the one with every term (the presets' models).
    std::vector<float> color(size_t(n) * n * 4), cloud(color.size());
    ASSERT_EQ(csk_reference_render(&slab.settings, &f, n, n, &slab.options, color.data(), cloud.data()), CSK_SUCCESS);
    EXPECT_EQ(cloud, image_both);

    // A deck lit 12 degrees above the horizon receives sin 12 = 0.21 of the sun's flux per unit
    // of its area: the column incidence takes the octaves' light down toward that, the single
    // scattering it leaves; the sky dimming takes the ambient light inside the deck down.
    // The presets' column (0: from each sample's own density) against the column marched.
    double sun_off = 0.0, sun_marched = 0.0, ambient_dimmed = 0.0, single = 0.0, ambient_below = 0.0;
    render(CSK_REFERENCE_TERM_SUN, CSK_REFERENCE_COLUMN_INCIDENCE_OFF, 0.0f, &sun_off);
    render(CSK_REFERENCE_TERM_SUN, 1.0f, 0.0f, &sun_marched);
    f = below; // the deck's base, the whole column of the deck above it
    render(CSK_REFERENCE_TERM_AMBIENT, 0.0f, 0.0f, &ambient_below);
    render(CSK_REFERENCE_TERM_AMBIENT, 0.0f, 0.11f, &ambient_dimmed);
    f = above;
    {
        csk_settings single_settings = slab.settings; // one octave, the ambient as before
        single_settings.scattering_octaves = 1;
        ASSERT_EQ(csk_reference_render(&single_settings, &f, n, n, &slab.options, color.data(), cloud.data()),
                  CSK_SUCCESS);
        for (size_t i = 0; i < cloud.size(); i += 4) single += cloud[i] + cloud[i + 1] + cloud[i + 2];
        single -= ambient;
    }
    std::printf("[ terms     ] from above: sun %.4f, ambient %.4f, both %.4f; without the column incidence the "
                "sun %.4f, with the column marched %.4f (single scattering %.4f); from below: the ambient %.4f, "
                "with sky dimming 0.11 %.4f\n",
                sun, ambient, both, sun_off, sun_marched, single, ambient_below, ambient_dimmed);
    EXPECT_LT(sun, 0.6 * sun_off);
    EXPECT_GT(sun, single);
    EXPECT_NEAR(sun_marched / sun, 1.0, 0.1) << "the sample's column follows the marched column";
    EXPECT_LT(ambient_dimmed, 0.9 * ambient_below);
    EXPECT_GT(ambient_dimmed, 0.1 * ambient_below);
}

// csk_reference_lighting's refusals (a test of its own: cheap, so that the sanitizer build
// runs it while it leaves the renders above out).
TEST(Lighting, ReferenceLightingRefusesBadChainsAndValues) {
    Slab slab(0);
    const uint32_t n = 16;
    const csk_frame f = slab.frame(slab.settings.layer_top_m + 300.0, 0.0, -60.0);
    std::vector<float> color(size_t(n) * n * 4);
    // Unknown bits, values out of range or NaN, two lighting structs, a lighting
    // struct hung from the weather's chain (which holds layer maps only).
    auto refused = [&](csk_reference_lighting lighting, const void* options_next, csk_result expected,
                       const char* says) {
        csk_reference_options options = slab.options;
        options.next = options_next ? options_next : &lighting;
        if (!options_next) lighting.next = &slab.host;
        float sentinel = -7.0f;
        color.assign(color.size(), sentinel);
        EXPECT_EQ(csk_reference_render(&slab.settings, &f, n, n, &options, color.data(), nullptr), expected) << says;
        EXPECT_NE(std::string(csk_reference_last_error()).find(says), std::string::npos) << csk_reference_last_error();
        EXPECT_EQ(color[0], sentinel) << "nothing written on error";
    };
    csk_reference_lighting good{};
    good.type = CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING;
    csk_reference_lighting bad = good;
    bad.terms = 4;
    refused(bad, nullptr, CSK_ERROR_INVALID_ARGUMENT, "terms");
    bad = good;
    bad.column_incidence = NAN;
    refused(bad, nullptr, CSK_ERROR_OUT_OF_RANGE, "column_incidence");
    bad.column_incidence = -0.5f; // negative but not CSK_REFERENCE_COLUMN_INCIDENCE_OFF
    refused(bad, nullptr, CSK_ERROR_OUT_OF_RANGE, "column_incidence");
    bad = good;
    bad.column_sky_dimming = 11.0f;
    refused(bad, nullptr, CSK_ERROR_OUT_OF_RANGE, "column_sky_dimming");
    csk_reference_lighting second = good;
    second.next = &slab.host;
    csk_reference_lighting first = good;
    first.next = &second;
    refused(good, &first, CSK_ERROR_INVALID_ARGUMENT, "two csk_reference_lighting");
    csk_reference_weather weather_first = slab.host;
    weather_first.next = &good; // the weather's next holds layer maps only
    refused(good, &weather_first, CSK_ERROR_INVALID_ARGUMENT, "only csk_reference_layer_weather");
}

TEST(Lighting, SampleDensityRefusesBadInput) {
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    const Slab slab(1);
    const csk_frame f = slab.frame(1000.0, 0.0, 0.0);
    const double points[6] = {0.0, 2000.0, 0.0, 10.0, NAN, 0.0};
    float out[2] = {-1.0f, -1.0f};
    EXPECT_EQ(csk_reference_sample_density(nullptr, &f, nullptr, 1, points, out), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_reference_sample_density(&s, &f, nullptr, 1, nullptr, out), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_reference_sample_density(&s, &f, nullptr, 2, points, out), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_NE(std::string(csk_reference_last_error()).find("point 1"), std::string::npos);
    EXPECT_EQ(out[0], -1.0f) << "nothing written on error";
    EXPECT_EQ(csk_reference_sample_density(&s, &f, nullptr, 0, nullptr, nullptr), CSK_SUCCESS);
    ASSERT_EQ(csk_reference_sample_density(&s, &f, nullptr, 1, points, out), CSK_SUCCESS);
    EXPECT_GE(out[0], 0.0f);
}

} // namespace
