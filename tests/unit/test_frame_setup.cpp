// Frame setup without a GPU: validation of the frame's numbers and world-scale precision.
#include "frame_setup.h"

#include "../../sample_sim/host/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace {

csk_frame make_frame(double x, double y, double z) {
    csk_frame f{};
    f.camera_position[0] = x;
    f.camera_position[1] = y;
    f.camera_position[2] = z;
    host::CameraPose pose{30.0, 10.0, 60.0};
    const auto v = host::view_matrix(pose);
    const auto p = host::projection_matrix(pose, 16.0 / 9.0);
    std::memcpy(f.view_matrix, v.data(), sizeof f.view_matrix);
    std::memcpy(f.projection_matrix, p.data(), sizeof f.projection_matrix);
    f.sun_direction[1] = 1.0f;
    f.time_s = 100.0;
    return f;
}

csk_settings effective_defaults() {
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    return s;
}

TEST(FrameSetup, TranslationByWholePeriodsGivesIdenticalUniforms) {
    const csk_settings s = effective_defaults();
    const double period = s.world_period_m;
    csk::FrameSetup a, b;
    ASSERT_EQ(csk::setup_frame(make_frame(1234.5, 800.0, -77.25), s, 64, 36, &a, nullptr), CSK_SUCCESS);
    ASSERT_EQ(csk::setup_frame(make_frame(1234.5 + 1000 * period, 800.0, -77.25 - 3000 * period), s, 64, 36, &b,
                               nullptr),
              CSK_SUCCESS);
    EXPECT_EQ(std::memcmp(&a.uniforms, &b.uniforms, sizeof a.uniforms), 0);
}

TEST(FrameSetup, HugeCoordinatesAndTimesKeepOffsetsInsideOnePeriod) {
    csk_settings s = effective_defaults();
    s.wind_speed_mps = 1000.0f;
    csk_frame f = make_frame(1e13, 1e8, -1e13);
    f.time_s = 1e7;
    csk::FrameSetup out;
    ASSERT_EQ(csk::setup_frame(f, s, 8, 8, &out, nullptr), CSK_SUCCESS);
    const double base_tile = double(s.world_period_m) / s.base_noise_tiles;
    for (int i = 0; i < 3; ++i) {
        EXPECT_GE(out.uniforms.base_noise[i], 0.0f);
        EXPECT_LT(out.uniforms.base_noise[i], float(base_tile) * 1.0001f);
    }
    EXPECT_GE(out.uniforms.weather.x, 0.0f);
    EXPECT_LT(out.uniforms.weather.x, s.world_period_m * 1.0001f);
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isfinite(out.uniforms.geometry[i]));
}

TEST(FrameSetup, RejectsNonFiniteAndDegenerateFrames) {
    const csk_settings s = effective_defaults();
    csk::FrameSetup out;
    csk::Problem problem;
    const double nan = std::numeric_limits<double>::quiet_NaN();

    csk_frame f = make_frame(nan, 0, 0);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(problem.id, CSK_LOG_ID_FRAME_NOT_FINITE);

    f = make_frame(0, 100, 0);
    f.view_matrix[5] = std::numeric_limits<float>::infinity();
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(problem.id, CSK_LOG_ID_FRAME_NOT_FINITE);

    f = make_frame(0, 100, 0);
    f.time_s = std::numeric_limits<double>::infinity();
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);

    f = make_frame(0, 100, 0);
    f.sun_direction[0] = f.sun_direction[1] = f.sun_direction[2] = 0.0f;
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(problem.id, CSK_LOG_ID_FRAME_DEGENERATE);

    f = make_frame(0, 100, 0);
    std::memset(f.projection_matrix, 0, sizeof f.projection_matrix);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(problem.id, CSK_LOG_ID_FRAME_DEGENERATE);

    f = make_frame(0, 100, 0);
    std::memset(f.view_matrix, 0, sizeof f.view_matrix);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);

    f = make_frame(0, -0.9 * s.planet_radius_m, 0);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);
}

TEST(FrameSetup, RefusesWhatSinglePrecisionCannotHold) {
    // Found by fuzz_frame: these used to succeed with infinities or NaN on the GPU.
    const csk_settings s = effective_defaults();
    csk::FrameSetup out;
    csk::Problem problem;
    csk_frame f = make_frame(0, 1e39, 0);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(problem.id, CSK_LOG_ID_FRAME_DEGENERATE);

    f = make_frame(0, 350, 0);
    const float extreme[16] = {1e-40f, 0, 0, 0, 0, -1e30f, 0, 0, 0, 0, -1, -1, 0, 0, -0.5f, 0};
    std::memcpy(f.projection_matrix, extreme, sizeof extreme);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);

    // w changes sign inside the screen: no view ray at the centre column.
    f = make_frame(0, 350, 0);
    const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const float crossing[16] = {1, 0, -0.5f, 0, 0, 1, 0, 0, 0, 0, -0.5f, -1, 0, 0, 0.5f, 0};
    std::memcpy(f.view_matrix, identity, sizeof identity);
    std::memcpy(f.projection_matrix, crossing, sizeof crossing);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(problem.id, CSK_LOG_ID_FRAME_DEGENERATE);

    // Finite, non-zero rays at the four corners, but all on one line through the camera and
    // zero at the centre: the centre pixel's direction was NaN (tests/fuzz/corpus/frame/
    // rays_on_a_line is the input the fuzzer found).
    f = make_frame(0, 350, 0);
    const float on_a_line[16] = {-1.6e18f, 0, 0, 0, 0, -1.366f, 0, 0, 0, 0, 1, -0.25f, -0.433f, 0, -0.5f, -1};
    std::memcpy(f.view_matrix, identity, sizeof identity);
    std::memcpy(f.projection_matrix, on_a_line, sizeof on_a_line);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(problem.id, CSK_LOG_ID_FRAME_DEGENERATE);
    EXPECT_NE(std::strstr(problem.message, "zero-length view ray"), nullptr) << problem.message;

    // The widest ordinary perspective stays accepted.
    f = make_frame(0, 350, 0);
    host::CameraPose wide{0.0, 0.0, 179.0};
    const auto p = host::projection_matrix(wide, 16.0 / 9.0);
    std::memcpy(f.projection_matrix, p.data(), sizeof f.projection_matrix);
    EXPECT_EQ(csk::setup_frame(f, s, 8, 8, &out, &problem), CSK_SUCCESS) << problem.message;
}

TEST(FrameSetup, FlagsFollowTheSettings) {
    csk_settings s = effective_defaults();
    csk::FrameSetup out;
    ASSERT_EQ(csk::setup_frame(make_frame(0, 100, 0), s, 8, 8, &out, nullptr), CSK_SUCCESS);
    EXPECT_TRUE(out.flags & csk::CSK_FLAG_CLOUDS);
    EXPECT_TRUE(out.flags & csk::CSK_FLAG_ANALYTIC);
    s.coverage = 0.0f;
    s.integrator = CSK_INTEGRATOR_PAPER;
    ASSERT_EQ(csk::setup_frame(make_frame(0, 100, 0), s, 8, 8, &out, nullptr), CSK_SUCCESS);
    EXPECT_FALSE(out.flags & csk::CSK_FLAG_CLOUDS) << "no coverage: the march is compiled out";
    EXPECT_FALSE(out.flags & csk::CSK_FLAG_ANALYTIC);
}

TEST(FrameSetup, WrapPeriod) {
    EXPECT_DOUBLE_EQ(csk::wrap_period(-1.0, 10.0), 9.0);
    EXPECT_DOUBLE_EQ(csk::wrap_period(25.0, 10.0), 5.0);
    EXPECT_DOUBLE_EQ(csk::wrap_period(-1e-20, 10.0), 0.0) << "rounding to the period folds to 0";
}

} // namespace

// The reprojection a temporal frame hands the GPU: a point seen now, mapped into the last
// frame's clip space, lands where the last camera saw it (rotation, translation and wind).
TEST(FrameSetup, TemporalReprojectionFindsThePointInTheLastFrame) {
    csk_settings s = effective_defaults();
    s.wind_speed_mps = 25.0f;
    s.wind_direction_deg = 30.0f;
    const csk_frame last = make_frame(100.0, 900.0, -50.0);
    csk_frame now = make_frame(100.0 + 40.0, 900.0 + 3.0, -50.0 - 20.0);
    host::CameraPose pose{36.0, 7.0, 60.0}; // the camera turned, too
    const auto v = host::view_matrix(pose);
    std::memcpy(now.view_matrix, v.data(), sizeof now.view_matrix);
    now.time_s = last.time_s + 0.5;

    csk::TemporalHistory history;
    csk::FrameSetup a, b;
    ASSERT_EQ(csk::setup_frame(last, s, 64, 36, &a, nullptr), CSK_SUCCESS);
    csk::setup_temporal(last, s, 4, true, &history, &a);
    ASSERT_EQ(csk::setup_frame(now, s, 64, 36, &b, nullptr), CSK_SUCCESS);
    csk::setup_temporal(now, s, 4, true, &history, &b);
    ASSERT_EQ(b.uniforms.temporal.y, 1.0f) << "the history is valid";

    // A cloud point 3 km along the ray of screen point (0.3, -0.2) now.
    const glm::dvec4 on_ray = glm::dmat4(b.uniforms.world_from_clip) * glm::dvec4(0.3, -0.2, 0.5, 1.0);
    const glm::dvec3 dir = glm::normalize(glm::dvec3(on_ray) / on_ray.w);
    const glm::dvec3 p_now = dir * 3000.0; // relative to the camera now
    // The same cloud point half a second ago: the wind carried it since.
    const double a_wind = 30.0 * 3.14159265358979323846 / 180.0;
    const glm::dvec3 wind(std::sin(a_wind) * 25.0, 0.0, -std::cos(a_wind) * 25.0);
    const glm::dvec3 camera_now(now.camera_position[0], now.camera_position[1], now.camera_position[2]);
    const glm::dvec3 camera_last(last.camera_position[0], last.camera_position[1], last.camera_position[2]);
    const glm::dvec3 p_last = camera_now + p_now - wind * 0.5 - camera_last; // relative to the last camera
    const glm::dvec4 expected = a.clip_from_world * glm::dvec4(p_last, 1.0);
    const glm::dvec4 got = glm::dmat4(b.uniforms.prev_clip_from_world) * glm::dvec4(p_now, 1.0);
    EXPECT_NEAR(got.x / got.w, expected.x / expected.w, 1e-5);
    EXPECT_NEAR(got.y / got.w, expected.y / expected.w, 1e-5);
    // And that is where the last frame's own ray through that point came from.
    const glm::dvec4 back = glm::dmat4(a.uniforms.world_from_clip) *
                            glm::dvec4(expected.x / expected.w, expected.y / expected.w, 0.5, 1.0);
    const glm::dvec3 last_dir = glm::normalize(glm::dvec3(back) / back.w);
    EXPECT_GT(glm::dot(last_dir, glm::normalize(p_last)), 1.0 - 1e-9);
}
