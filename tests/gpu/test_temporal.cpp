// The temporal pattern and reconstruction on lavapipe (validation with sync validation
// on): convergence of a still camera, a flight, camera cuts with and without the flag, a
// rotating camera, and a long random flight that stays finite and bounded. Errors are the
// cloud's own (relative RMSE of the cloud radiance) against the `reference` preset at the
// final pose and time.
#include "gpu_environment.h"
#include "../common/radiance_bound.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <random>
#include <string>

namespace {

constexpr uint32_t kWidth = 160, kHeight = 90;
constexpr double kYawStep = 1.5; // degrees a frame: 90 degrees a second at 60 fps

double cloud_error(const host::FrameResult& a, const host::FrameResult& reference) {
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < a.cloud.size(); ++i) {
        if (i % 4 == 3) continue;
        const double d = double(a.cloud[i]) - double(reference.cloud[i]);
        num += d * d;
        den += double(reference.cloud[i]) * double(reference.cloud[i]);
    }
    return std::sqrt(num / std::max(den, 1e-30));
}

// A session of its own (the shared one keeps `high`'s settings for the other tests).
class Temporal : public ::testing::Test {
  protected:
    void SetUp() override {
        csk_settings settings{};
        csk_settings_default(CSK_PRESET_HIGH, &settings);
        std::string error;
        ASSERT_EQ(session_.init(settings, 2, &error), CSK_SUCCESS) << error;
    }

    host::FrameResult render(csk_preset preset, const host::FrameRequest& request,
                             csk_temporal_pattern pattern = CSK_TEMPORAL_PATTERN_DEFAULT) {
        csk_settings s{};
        csk_settings_default(preset, &s);
        if (pattern != CSK_TEMPORAL_PATTERN_DEFAULT) s.temporal_pattern = pattern;
        EXPECT_EQ(csk_set_settings(session_.context(), &s), CSK_SUCCESS);
        host::FrameResult r;
        std::string error;
        EXPECT_EQ(session_.render(request, &r, &error), CSK_SUCCESS) << error;
        return r;
    }

    // The reference at the last frame of `request` (its pose, its time).
    host::FrameResult reference_at_end(const host::FrameRequest& request) {
        host::FrameRequest still = request;
        const double t = double(request.frames - 1) / request.fps;
        for (int i = 0; i < 3; ++i) still.camera[size_t(i)] += request.velocity[size_t(i)] * t;
        still.time_s += t;
        still.velocity = {0.0, 0.0, 0.0};
        still.frames = 1;
        return render(CSK_PRESET_REFERENCE, still);
    }

    host::CloudSession session_{gpu::vulkan()};
    gpu::ValidationCheck validation_;
};

TEST_F(Temporal, StillCameraConverges) {
    host::FrameRequest request = gpu::small_request(kWidth, kHeight);
    request.frames = 32;
    const host::FrameResult reference = reference_at_end(request);
    const double ultra = cloud_error(render(CSK_PRESET_ULTRA, request), reference);
    const double high = cloud_error(render(CSK_PRESET_HIGH, request), reference);
    request.frames = 1;
    const double high_one_frame = cloud_error(render(CSK_PRESET_HIGH, request), reference_at_end(request));
    const double high_full =
        cloud_error(render(CSK_PRESET_HIGH, request, CSK_TEMPORAL_PATTERN_OFF), reference_at_end(request));
    std::printf("still camera, %ux%u, cloud error: ultra (1/4) after 32 frames %.2f%%, high (1/16) after 32 "
                "frames %.2f%%, after 1 frame %.2f%%; high marching every pixel %.2f%%\n",
                kWidth, kHeight, 100 * ultra, 100 * high, 100 * high_one_frame, 100 * high_full);
    // 3.5%: the multiple-scattering octaves light the clouds' interiors, where ultra's 8 light
    // samples estimate the optical depth toward the sun more coarsely than the reference's
    // (single scattering alone converged to 1.5%).
    EXPECT_LT(ultra, 0.035) << "ultra converges within 3.5% of reference after 32 frames";
    EXPECT_LT(high, high_full) << "high after 32 frames beats high marching every pixel of one frame";
    EXPECT_LT(high, high_one_frame);
}

TEST_F(Temporal, ResolutionPatternsRefreshEveryPixelEveryFrame) {
    // A resolution pattern marches the blocks' centres every frame: its first frame is as
    // good as its later ones (no cycle through the block to wait for), unlike the 4x4
    // interleaved pattern, whose first frame shows one pixel in 16; averaging over frames
    // still lowers its error a little (the march jitter moves). At this size a 4x4 block is
    // as big as the small clouds, so the absolute errors are large (blur, not noise).
    host::FrameRequest request = gpu::small_request(kWidth, kHeight);
    request.frames = 16;
    const host::FrameResult reference = reference_at_end(request);
    const double quarter_res = cloud_error(render(CSK_PRESET_HIGH, request, CSK_TEMPORAL_PATTERN_QUARTER_RESOLUTION), reference);
    const double half_res = cloud_error(render(CSK_PRESET_HIGH, request, CSK_TEMPORAL_PATTERN_HALF_RESOLUTION), reference);
    request.frames = 1;
    const host::FrameResult reference_1 = reference_at_end(request);
    const double quarter_res_1 = cloud_error(render(CSK_PRESET_HIGH, request, CSK_TEMPORAL_PATTERN_QUARTER_RESOLUTION), reference_1);
    const double sixteenth_1 = cloud_error(render(CSK_PRESET_HIGH, request, CSK_TEMPORAL_PATTERN_SIXTEENTH), reference_1);
    std::printf("resolution patterns, %ux%u, cloud error: quarter resolution after 1 frame %.2f%%, after 16 %.2f%%; "
                "half resolution after 16 %.2f%%; 4x4 interleaved after 1 frame %.2f%%\n",
                kWidth, kHeight, 100 * quarter_res_1, 100 * quarter_res, 100 * half_res, 100 * sixteenth_1);
    EXPECT_LT(quarter_res_1, 1.5 * quarter_res) << "the first frame is nearly converged";
    EXPECT_LT(quarter_res, quarter_res_1) << "averaging the moving jitter still helps";
    EXPECT_LT(half_res, quarter_res) << "more rays, finer detail";
    EXPECT_LT(quarter_res_1, sixteenth_1) << "the same ray count, all of the image refreshed";
}

TEST_F(Temporal, LateralFlightStaysCloseToReference) {
    host::FrameRequest request = gpu::small_request(kWidth, kHeight);
    request.frames = 30;
    request.velocity = {100.0, 0.0, 0.0};
    const host::FrameResult reference = reference_at_end(request);
    const double ultra = cloud_error(render(CSK_PRESET_ULTRA, request), reference);
    const double high = cloud_error(render(CSK_PRESET_HIGH, request), reference);
    std::printf("100 m/s lateral, 30 frames, cloud error at the final pose: ultra %.2f%%, high %.2f%%\n",
                100 * ultra, 100 * high);
    EXPECT_LT(ultra, 0.08);
    EXPECT_LT(high, 0.12);
}

TEST_F(Temporal, CameraCutLeavesNoTrace) {
    // 20 frames of one view, then a cut to another: with the flag, and with a jump of more
    // than a kilometre and no flag. Both must equal the new view's first frame from nothing.
    host::FrameRequest before = gpu::small_request(kWidth, kHeight);
    before.frames = 20;
    host::FrameRequest after = gpu::small_request(kWidth, kHeight);
    after.camera = {5000.0, 900.0, -3000.0};
    after.pose.yaw_deg = 140.0;
    after.time_s = 0.3;
    const host::FrameResult fresh = render(CSK_PRESET_HIGH, after); // a sequence of its own

    render(CSK_PRESET_HIGH, before);
    host::FrameRequest cut = after;
    cut.reset_history = true;
    EXPECT_EQ(cloud_error(render(CSK_PRESET_HIGH, cut), fresh), 0.0) << "CSK_FRAME_RESET_HISTORY";

    before.time_s = 0.0;
    render(CSK_PRESET_HIGH, before);
    host::FrameRequest jump = after;
    jump.reset_history = false; // the library must notice the 5.9 km jump by itself
    EXPECT_EQ(cloud_error(render(CSK_PRESET_HIGH, jump), fresh), 0.0) << "a jump without the flag";
}

TEST_F(Temporal, RotatingCameraLeavesNoSmearAtTheHorizon) {
    // Yaw 90 degrees a second with the horizon in view, against the reference at the end.
    auto& session = session_;
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    host::FrameRequest request = gpu::small_request(kWidth, kHeight);
    request.pose.pitch_deg = 2.0;
    host::FrameResult result;
    std::string error;
    for (uint32_t k = 0; k < 30; ++k) {
        host::FrameRequest frame = request;
        frame.pose.yaw_deg = kYawStep * k;
        frame.time_s = k / 60.0;
        frame.reset_history = k == 0;
        ASSERT_EQ(session.render(frame, &result, &error), CSK_SUCCESS) << error;
    }
    host::FrameRequest last = request;
    last.pose.yaw_deg = kYawStep * 29;
    last.time_s = 29 / 60.0;
    const host::FrameResult reference = render(CSK_PRESET_REFERENCE, last);
    const host::FrameResult full = render(CSK_PRESET_HIGH, last, CSK_TEMPORAL_PATTERN_OFF);
    // Smear is cloud left where the reference has none (or missing where it has some): the
    // share of pixels whose opacity is off by more than 0.2, and each row's mean opacity
    // (a trail would shift it), over the rows around the horizon.
    auto smear = [&](const host::FrameResult& r, double* worst_row) {
        size_t off = 0, count = 0;
        *worst_row = 0.0;
        for (uint32_t y = kHeight / 2 - 12; y < kHeight / 2 + 12; ++y) {
            double row = 0.0, row_reference = 0.0;
            for (uint32_t x = 0; x < kWidth; ++x) {
                const size_t i = (size_t(y) * kWidth + x) * 4 + 3;
                off += std::fabs(double(r.cloud[i]) - reference.cloud[i]) > 0.2 ? 1 : 0;
                row += r.cloud[i];
                row_reference += reference.cloud[i];
                ++count;
            }
            *worst_row = std::max(*worst_row, std::fabs(row - row_reference) / kWidth);
        }
        return double(off) / double(count);
    };
    double rows_turning = 0.0, rows_full = 0.0;
    const double turning = smear(result, &rows_turning), marching_all = smear(full, &rows_full);
    std::printf("turning %.2f deg/frame for 30 frames, horizon band: %.2f%% of pixels off by > 0.2 opacity "
                "(marching every pixel: %.2f%%), worst row mean opacity off by %.3f (%.3f); cloud relative "
                "RMSE %.1f%% (%.1f%%): thin far clouds are sub-pixel\n",
                kYawStep, 100 * turning, 100 * marching_all, rows_turning, rows_full, 100 * cloud_error(result, reference),
                100 * cloud_error(full, reference));
    EXPECT_LT(turning, 0.05);
    EXPECT_LT(rows_turning, 0.03) << "no trail: every row's cloud where the reference has it";
}

TEST_F(Temporal, LongRandomFlightStaysFiniteAndBounded) {
    // Thousands of frames of a random flight at a tiny size: every pixel finite, opacity in
    // 0..1, radiance within what the sun and ambient supply, through sudden turns and jumps.
    csk_settings s{};
    csk_settings_default(CSK_PRESET_LOW, &s);
    ASSERT_EQ(csk_set_settings(session_.context(), &s), CSK_SUCCESS);
    const char* env = std::getenv("CSK_TEMPORAL_SOAK_FRAMES");
    const uint32_t total = env ? uint32_t(std::strtoul(env, nullptr, 10)) : 10000;
    std::mt19937 rng(20261215);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    host::FrameRequest request = gpu::small_request(12, 8);
    request.camera = {0.0, 2500.0, 0.0};
    // The stress matrix's bound (the sun at its highest in this flight).
    csk_settings effective{};
    csk_settings_validate(&s, &effective, nullptr);
    // The camera flies between 100 and 8000 m: the larger of the bounds there.
    double bound_per_opacity = 0.0;
    for (double altitude : {100.0, 8000.0})
        bound_per_opacity = std::max(bound_per_opacity,
                                     test::radiance_bound_per_opacity(effective,
                                                                      std::sin(request.sun_elevation_deg * M_PI / 180.0),
                                                                      0.5 * (effective.layer_bottom_m + effective.layer_top_m),
                                                                      altitude) * (1.0 + 1e-3));
    uint32_t done = 0, bad = 0;
    double time_s = 0.0;
    while (done < total) {
        request.frames = 100;
        request.time_s = time_s;
        request.reset_history = false;
        request.velocity = {300.0 * unit(rng), 40.0 * unit(rng), 300.0 * unit(rng)};
        request.pose.yaw_deg += 30.0 * unit(rng);
        request.pose.pitch_deg = 30.0 * unit(rng);
        if (unit(rng) > 0.9) request.camera[0] += 1e5 * unit(rng); // a jump now and then
        host::FrameResult r;
        std::string error;
        ASSERT_EQ(session_.render(request, &r, &error), CSK_SUCCESS) << error;
        for (size_t i = 0; i < r.cloud.size(); i += 4) {
            const float a = r.cloud[i + 3];
            bool ok = std::isfinite(a) && a >= 0.0f && a <= 1.0f;
            for (int c = 0; c < 3; ++c)
                ok = ok && std::isfinite(r.cloud[i + size_t(c)]) && r.cloud[i + size_t(c)] >= 0.0f &&
                     r.cloud[i + size_t(c)] <= bound_per_opacity * a + 1e-6;
            if (!ok) ++bad;
        }
        for (int i = 0; i < 3; ++i) request.camera[size_t(i)] += request.velocity[size_t(i)] * 99.0 / 60.0;
        request.camera[1] = std::clamp(request.camera[1], 100.0, 8000.0);
        time_s += 100.0 / 60.0;
        done += request.frames;
    }
    std::printf("random flight: %u frames, %u bad pixels in the read-back frames\n", done, bad);
    EXPECT_EQ(bad, 0u);
}

} // namespace
