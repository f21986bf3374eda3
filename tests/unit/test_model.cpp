// The shared model code (the same source the shaders compile), in double precision.
#include "model/cloud_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace m = csk::model;

namespace {

TEST(Phase, HenyeyGreensteinIntegratesToOneOverTheSphere) {
    for (double g : {-0.95, -0.6, -0.2, 0.0, 0.3, 0.6, 0.85, 0.95}) {
        // Integral over the sphere = 2 pi * integral over mu in [-1, 1] of f(mu) d mu.
        const int n = 200000;
        double sum = 0.0;
        for (int i = 0; i < n; ++i) {
            const double mu = -1.0 + (i + 0.5) * 2.0 / n;
            sum += m::csk_phase_hg(mu, g);
        }
        const double integral = 2.0 * M_PI * sum * 2.0 / n;
        EXPECT_NEAR(integral, 1.0, 2e-3) << "g = " << g;
    }
    EXPECT_NEAR(m::csk_phase_hg(0.3, 0.0), 1.0 / (4.0 * M_PI), 1e-12);
    EXPECT_GT(m::csk_phase_hg(1.0, 0.6), m::csk_phase_hg(-1.0, 0.6)) << "positive g scatters forward";
}

TEST(Noise, HashIsDeterministicAndSeedDependent) {
    const auto a = m::csk_cell_random(glm::ivec3(3, 4, 5), 1u, 7u);
    const auto b = m::csk_cell_random(glm::ivec3(3, 4, 5), 1u, 7u);
    const auto c = m::csk_cell_random(glm::ivec3(3, 4, 5), 1u, 8u);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
    for (int i = 0; i < 3; ++i) {
        EXPECT_GE(a[i], 0.0);
        EXPECT_LE(a[i], 1.0);
    }
}

TEST(Noise, VolumesTileAndStayInRange) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 200; ++i) {
        const m::vec3 q(u(rng), u(rng), u(rng));
        const m::vec4 base = m::csk_base_noise_texel(q, 0u);
        const m::vec4 detail = m::csk_detail_noise_texel(q, 0u);
        for (int c = 0; c < 4; ++c) {
            EXPECT_GE(base[c], 0.0);
            EXPECT_LE(base[c], 1.0);
            EXPECT_GE(detail[c], 0.0);
            EXPECT_LE(detail[c], 1.0);
        }
        const m::vec4 weather = m::csk_weather_texel(m::vec2(q.x, q.y), 0u);
        EXPECT_GE(weather.x, 0.0);
        EXPECT_LE(weather.x, 1.0);
        EXPECT_GE(weather.z, 0.0);
        EXPECT_LE(weather.z, 1.0);
    }
    // Continuity across the tile seam: values just inside either edge agree closely.
    const double eps = 1e-6;
    for (int i = 0; i < 50; ++i) {
        const double y = u(rng), z = u(rng);
        const m::vec4 lo = m::csk_base_noise_texel(m::vec3(eps, y, z), 3u);
        const m::vec4 hi = m::csk_base_noise_texel(m::vec3(1.0 - eps, y, z), 3u);
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(lo[c], hi[c], 1e-3) << "channel " << c;
        const m::vec4 wlo = m::csk_weather_texel(m::vec2(y, eps), 3u);
        const m::vec4 whi = m::csk_weather_texel(m::vec2(y, 1.0 - eps), 3u);
        EXPECT_NEAR(wlo.x, whi.x, 1e-3);
    }
}

TEST(Noise, WeatherHasCloudsAndClearSky) {
    int cloudy = 0, clear = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const double c = m::csk_weather_texel(m::vec2((x + 0.5) / 64, (y + 0.5) / 64), 0u).x;
            cloudy += c > 0.2;
            clear += c == 0.0;
        }
    EXPECT_GT(cloudy, 64 * 64 / 10) << "default weather: scattered clouds";
    EXPECT_GT(clear, 64 * 64 / 10) << "default weather: clear sky between";
}

TEST(Density, ZeroOutsideTheLayerAndWithoutCoverage) {
    const m::vec4 base(0.9, 0.8, 0.7, 0.6);
    EXPECT_EQ(m::csk_base_density(base, 1.0, 1.0, -0.01), 0.0);
    EXPECT_EQ(m::csk_base_density(base, 1.0, 1.0, 1.0), 0.0);
    EXPECT_EQ(m::csk_base_density(base, 1.0, 1.0, 1.5), 0.0);
    EXPECT_EQ(m::csk_base_density(base, 0.0, 1.0, 0.5), 0.0);
    EXPECT_GT(m::csk_base_density(base, 1.0, 1.0, 0.5), 0.0);
    // Erosion only removes density.
    for (double e : {0.0, 0.3, 1.0}) {
        const double d0 = m::csk_base_density(base, 0.8, 1.0, 0.4);
        const double d1 = m::csk_detailed_density(d0, m::vec4(0.5, 0.5, 0.5, 1.0), 0.4, e);
        EXPECT_LE(d1, d0 + 1e-12);
        EXPECT_GE(d1, 0.0);
    }
    EXPECT_EQ(m::csk_detailed_density(0.0, m::vec4(0.0), 0.5, 0.5), 0.0);
}

TEST(Integration, AnalyticStepIsExactForAHomogeneousMedium) {
    // Exact: L = S (1 - e^(-sigma D)), T = e^(-sigma D), for any number of steps.
    const double sigma = 0.02, D = 400.0;
    const m::vec3 S(2.0);
    for (int steps : {1, 3, 50}) {
        m::vec3 L(0.0);
        double T = 1.0;
        for (int i = 0; i < steps; ++i) m::csk_integrate_step(L, T, sigma, S, D / steps, true);
        EXPECT_NEAR(T, std::exp(-sigma * D), 1e-12);
        EXPECT_NEAR(L.x, 2.0 * (1.0 - std::exp(-sigma * D)), 1e-12) << steps << " steps";
    }
    // The paper's rectangle rule converges to the same value, from below, as steps shrink.
    double previous_error = 1e9;
    for (int steps : {16, 64, 256}) {
        m::vec3 L(0.0);
        double T = 1.0;
        for (int i = 0; i < steps; ++i) m::csk_integrate_step(L, T, sigma, S, D / steps, false);
        const double error = std::fabs(L.x - 2.0 * (1.0 - std::exp(-sigma * D)));
        EXPECT_LT(error, previous_error / 3.0) << "first-order convergence";
        previous_error = error;
    }
}

TEST(Integration, RadianceNeverExceedsTheSourceAndTransmittanceFalls) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (bool analytic : {true, false}) {
        m::vec3 L(0.0);
        double T = 1.0;
        for (int i = 0; i < 1000; ++i) {
            const double before = T;
            m::csk_integrate_step(L, T, u(rng) * 0.1, m::vec3(3.0), u(rng) * 50.0, analytic);
            EXPECT_LE(T, before);
            EXPECT_GE(T, 0.0);
            if (analytic) {
                EXPECT_LE(L.x, 3.0 * (1.0 - T) + 1e-9);
            }
        }
    }
}

// Brute-force reference for the sphere crossings in long double.
bool crossings_reference(long double dir_y, long double rh, long double delta, long double* t0, long double* t1) {
    // |(0, rh, 0) + t d| = rh + delta with |d| = 1.
    const long double b = rh * dir_y, c = rh * rh - (rh + delta) * (rh + delta);
    const long double disc = b * b - c;
    if (disc < 0) return false;
    *t0 = -b - std::sqrt(disc);
    *t1 = -b + std::sqrt(disc);
    return true;
}

TEST(Geometry, SphereCrossingsMatchABruteForceReference) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 2000; ++i) {
        const double dir_y = u(rng);
        const double rh = 6371000.0 + 1000.0 * (u(rng) + 1.0);
        const double delta = 3000.0 * u(rng);
        double t0 = 0, t1 = 0;
        long double r0 = 0, r1 = 0;
        const bool hit = m::csk_sphere_crossings(dir_y, rh, delta, t0, t1);
        const bool ref = crossings_reference(dir_y, rh, delta, &r0, &r1);
        ASSERT_EQ(hit, ref);
        if (hit) {
            EXPECT_NEAR(t0, double(r0), 1e-6 * std::max(1.0, std::fabs(double(r0))));
            EXPECT_NEAR(t1, double(r1), 1e-6 * std::max(1.0, std::fabs(double(r1))));
        }
    }
}

TEST(Geometry, HugeRadiusIsTheFlatSlab) {
    double t0, t1;
    ASSERT_TRUE(m::csk_sphere_crossings(0.5, 1e12, 1000.0, t0, t1));
    EXPECT_NEAR(t1, 2000.0, 1e-3); // 1000 m up at 30 degrees
}

TEST(Geometry, LayerSegmentsFromBelowInsideAndAbove) {
    const double R = 6371000.0;
    glm::dvec2 s0, s1;
    // Below the layer (camera at 500 m; layer 1500..4000), looking up: one segment.
    EXPECT_EQ(m::csk_layer_segments(1.0, R + 500.0, 1000.0, 3500.0, 1e7, s0, s1), 1);
    EXPECT_NEAR(s0.x, 1000.0, 1e-6);
    EXPECT_NEAR(s0.y, 3500.0, 1e-6);
    // Inside, looking down steeply: to the bottom only.
    EXPECT_EQ(m::csk_layer_segments(-1.0, R + 2000.0, -500.0, 2000.0, 1e7, s0, s1), 1);
    EXPECT_NEAR(s0.y, 500.0, 1e-6);
    // Above, looking down: from the top to the bottom.
    EXPECT_EQ(m::csk_layer_segments(-1.0, R + 5000.0, -3500.0, -1000.0, 1e7, s0, s1), 1);
    EXPECT_NEAR(s0.x, 1000.0, 1e-6);
    EXPECT_NEAR(s0.y, 3500.0, 1e-6);
    // Above, looking up: nothing.
    EXPECT_EQ(m::csk_layer_segments(0.3, R + 5000.0, -3500.0, -1000.0, 1e7, s0, s1), 0);
    // Above, grazing the layer top only: one long segment, not crossing the bottom.
    EXPECT_EQ(m::csk_layer_segments(-0.02, R + 5000.0, -3500.0, -1000.0, 1e7, s0, s1), 1);
    // Above, shallow: enters through the top, crosses below the bottom and back, leaves the top.
    EXPECT_EQ(m::csk_layer_segments(-0.035, R + 5000.0, -4000.0, -1000.0, 1e7, s0, s1), 1)
        << "the ray bottoms out at 1100 m, above the layer bottom";
    EXPECT_EQ(m::csk_layer_segments(-0.04, R + 5000.0, -4000.0, -1000.0, 1e7, s0, s1), 2);
    EXPECT_LT(s0.y, s1.x);
}

TEST(Geometry, RelativeAltitudeIsExactNearTheCamera) {
    EXPECT_DOUBLE_EQ(m::csk_relative_altitude(m::vec3(0.0, 12.5, 0.0), 6371000.0), 12.5);
    // 100 km away horizontally, the surface drops by d^2 / 2R.
    EXPECT_NEAR(m::csk_relative_altitude(m::vec3(100000.0, 0.0, 0.0), 6371000.0), 1e10 / (2 * 6371000.0), 2.0);
    EXPECT_NEAR(m::csk_relative_altitude(m::vec3(100000.0, 0.0, 0.0), 1e12), 0.005, 1e-6);
}

} // namespace
