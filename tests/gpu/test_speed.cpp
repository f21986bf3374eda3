// The speed work's diagnostics and methods on lavapipe (validation on): the march's cost per
// invocation in dispatch order (CSK_DEBUG_OUTPUT_MARCH_COST) against the per-pixel fetch
// counts, its layout for the sparse march and its parts, the cloud's distance output, the
// rays cut into parts that render the image of the whole ray, and the far field's error.
#include "gpu_environment.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

namespace {

constexpr uint32_t kGroup = 8, kLanes = kGroup * kGroup;

host::FrameResult render(host::CloudSession& session, const csk_settings& s, const host::FrameRequest& request) {
    EXPECT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    host::FrameResult r;
    std::string error;
    EXPECT_EQ(session.render(request, &r, &error), CSK_SUCCESS) << error;
    return r;
}

csk_settings preset(csk_preset p) {
    csk_settings s{};
    csk_settings_default(p, &s);
    return s;
}

// A session whose context was created with `variables` set (CLOUDSKY_* choices a context
// reads once), kept until the end of the test program.
host::CloudSession& session_with(std::vector<std::pair<const char*, const char*>> variables) {
    for (const auto& [name, value] : variables) setenv(name, value, 1);
    auto* session = new host::CloudSession(gpu::vulkan());
    std::string error;
    EXPECT_EQ(session->init(preset(CSK_PRESET_HIGH), 2, &error), CSK_SUCCESS) << error;
    for (const auto& [name, value] : variables) unsetenv(name);
    gpu::at_teardown([session] { delete session; });
    return *session;
}

// CPU implementations march whole rays unless told otherwise (Context::march_parts).
host::CloudSession& parts_session() {
    static host::CloudSession& session = session_with({{"CLOUDSKY_MARCH_PARTS", "on"}});
    return session;
}

// The pixel (or march texel) of the i-th invocation of a dispatch over `width` columns in
// 8x8 workgroups, as CSK_DEBUG_OUTPUT_MARCH_COST lays them out; its part in `part`.
void invocation_texel(size_t i, uint32_t width, uint32_t height, uint32_t* x, uint32_t* y, uint32_t* part) {
    const uint32_t groups_x = (width + kGroup - 1) / kGroup, groups_y = (height + kGroup - 1) / kGroup;
    const size_t group = i / kLanes, lane = i % kLanes;
    *part = uint32_t(group / (size_t(groups_x) * groups_y));
    const size_t in_part = group % (size_t(groups_x) * groups_y);
    *x = uint32_t(in_part % groups_x) * kGroup + uint32_t(lane % kGroup);
    *y = uint32_t(in_part / groups_x) * kGroup + uint32_t(lane / kGroup);
}

double max_abs(const std::vector<float>& v) {
    double m = 0.0;
    for (float x : v) m = std::max(m, double(std::fabs(x)));
    return m;
}

// Without a pattern, every pixel's march: the cost diagnostic holds the same steps and
// fetches as the per-pixel counts, at each invocation's place in dispatch order.
TEST(MarchCost, MatchesTheFetchCountsPixelForPixel) {
    host::CloudSession& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    gpu::ValidationCheck validation;
    constexpr uint32_t w = 96, h = 54; // 54 rows: the last row of workgroups is partly idle
    const host::FrameRequest request = gpu::small_request(w, h);
    csk_settings s = preset(CSK_PRESET_HIGH);
    s.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF;
    s.jitter = CSK_TOGGLE_OFF; // the same rays in both frames
    s.debug_output = CSK_DEBUG_OUTPUT_FETCH_COUNTS;
    const host::FrameResult counts = render(session, s, request);
    s.debug_output = CSK_DEBUG_OUTPUT_MARCH_COST;
    const host::FrameResult cost = render(session, s, request);
    size_t marching = 0;
    for (size_t i = 0; i < size_t(w) * h; ++i) {
        uint32_t x, y, part;
        invocation_texel(i, w, h, &x, &y, &part);
        const float* c = &cost.cloud[i * 4];
        ASSERT_EQ(c[3], 1.0f) << "invocation " << i << " not marked launched";
        if (x >= w || y >= h) {
            EXPECT_EQ(c[0] + c[1] + c[2], 0.0f) << "an idle invocation has a cost";
            continue;
        }
        const float* f = &counts.cloud[(size_t(y) * w + x) * 4];
        ASSERT_EQ(c[0], f[2]) << "steps of pixel " << x << "," << y;
        ASSERT_EQ(c[2], f[0]) << "fetches of pixel " << x << "," << y;
        // Read rounds: at least one a step, at most one a fetch (none issued together here).
        EXPECT_GE(c[1], c[0]);
        EXPECT_LE(c[1], c[2]);
        marching += c[0] > 0.0f ? 1 : 0;
    }
    EXPECT_GT(marching, size_t(w) * h / 4) << "the view should march a good part of its pixels";
}

// With the 4x4 pattern, one invocation per block and part of its ray: the launched
// invocations, the idle ones outside the blocks, and the parts' work adding up to about the
// whole rays'.
TEST(MarchCost, SparseMarchHasOneInvocationPerBlockAndPart) {
    host::CloudSession& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    gpu::ValidationCheck validation;
    constexpr uint32_t w = 96, h = 54, blocks_x = 24, blocks_y = 14; // ceil(54 / 4) = 14
    const host::FrameRequest request = gpu::small_request(w, h);
    double steps_of[5] = {};
    for (uint32_t parts : {1u, 2u, 4u}) {
        csk_settings s = preset(CSK_PRESET_HIGH);
        s.march_segments = parts;
        s.debug_output = CSK_DEBUG_OUTPUT_MARCH_COST;
        const host::FrameResult cost = render(session, s, request);
        const size_t launched = size_t(3 * kGroup) * (2 * kGroup) * parts; // 3 x 2 workgroups of 64, per part
        size_t marked = 0;
        for (size_t i = 0; i < size_t(w) * h; ++i) {
            const float* c = &cost.cloud[i * 4];
            marked += c[3] == 1.0f ? 1 : 0;
            if (i >= launched) {
                ASSERT_EQ(c[3], 0.0f) << "texel " << i << " past the last invocation";
                continue;
            }
            uint32_t x, y, part;
            invocation_texel(i, blocks_x, blocks_y, &x, &y, &part);
            ASSERT_LT(part, parts);
            if (x >= blocks_x || y >= blocks_y) {
                EXPECT_EQ(c[0], 0.0f) << "an invocation outside the blocks marched";
            }
            steps_of[parts] += c[0];
        }
        EXPECT_EQ(marked, launched) << parts << " parts";
    }
    ASSERT_GT(steps_of[1], 0.0);
    // Each part starts with long steps again and marches behind cloud the whole ray stopped at:
    // a little more work, never less than half.
    for (uint32_t parts : {2u, 4u}) {
        EXPECT_GT(steps_of[parts], 0.5 * steps_of[1]) << parts << " parts";
        EXPECT_LT(steps_of[parts], 2.0 * steps_of[1]) << parts << " parts";
    }
}

// Cut where the march's steps lie on a regular grid (short steps only, no far field, no early
// stop), the parts take the whole ray's steps, and their composite is its image. The march
// images hold half floats, each part rounded on its own: within their rounding.
TEST(MarchParts, CutRaysRenderTheWholeRaysImage) {
    host::CloudSession& session = parts_session();
    gpu::SettingsGuard guard(session);
    gpu::ValidationCheck validation;
    const host::FrameRequest request = gpu::small_request(96, 54);
    csk_settings s = preset(CSK_PRESET_HIGH);
    s.long_short_steps = CSK_TOGGLE_OFF;
    s.min_transmittance = 1e-9f;
    s.max_steps = 100000;
    s.max_distance_m = 30000.0f;
    s.aerial_perspective = CSK_TOGGLE_OFF;
    s.march_segments = 1;
    const host::FrameResult whole = render(session, s, request);
    const double peak = max_abs(whole.cloud);
    ASSERT_GT(peak, 0.0);
    for (uint32_t parts : {2u, 3u, 4u}) {
        s.march_segments = parts;
        const host::FrameResult cut = render(session, s, request);
        double worst = 0.0, sum = 0.0;
        for (size_t i = 0; i < whole.cloud.size(); ++i) {
            const double d = std::fabs(double(cut.cloud[i]) - double(whole.cloud[i]));
            worst = std::max(worst, d);
            sum += d;
        }
        EXPECT_LE(worst, 2e-3 * peak) << parts << " parts";
        EXPECT_LE(sum / double(whole.cloud.size()), 1e-4 * peak) << parts << " parts";
    }
}

// With the presets' adaptive steps the parts are not exact (each starts with long steps and
// stops on its own transmittance), but they stay as close to the reference.
TEST(MarchParts, AdaptiveStepsStayAsCloseToTheReference) {
    host::CloudSession& session = parts_session();
    gpu::SettingsGuard guard(session);
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(96, 54);
    request.frames = 16;
    host::FrameRequest still = request;
    still.frames = 1;
    still.time_s = 15.0 / request.fps;
    const host::FrameResult reference = render(session, preset(CSK_PRESET_REFERENCE), still);
    auto error = [&](uint32_t parts) {
        csk_settings s = preset(CSK_PRESET_HIGH);
        s.march_segments = parts;
        const host::FrameResult r = render(session, s, request);
        double num = 0.0, den = 0.0;
        for (size_t i = 0; i < r.cloud.size(); ++i) {
            if (i % 4 == 3) continue;
            num += std::pow(double(r.cloud[i]) - reference.cloud[i], 2.0);
            den += std::pow(double(reference.cloud[i]), 2.0);
        }
        return std::sqrt(num / den);
    };
    const double one = error(1);
    for (uint32_t parts : {2u, 4u}) EXPECT_LE(error(parts), one + 0.01) << parts << " parts (one: " << one << ")";
}

// CPU implementations run invocations one after another, where parts are only more work:
// without CLOUDSKY_MARCH_PARTS they march whole rays, whatever march_segments says.
TEST(MarchParts, CpuImplementationsMarchWholeRays) {
    if (gpu::vulkan().properties().deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU) GTEST_SKIP() << "a GPU cuts the rays";
    host::CloudSession& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    gpu::ValidationCheck validation;
    const host::FrameRequest request = gpu::small_request(96, 54);
    csk_settings s = preset(CSK_PRESET_HIGH);
    s.march_segments = 1;
    const host::FrameResult whole = render(session, s, request);
    s.march_segments = 4;
    const host::FrameResult asked = render(session, s, request);
    EXPECT_EQ(whole.cloud, asked.cloud);
    EXPECT_EQ(whole.color, asked.color);
}

// The cloud's distance: its opacity is the cloud image's, and cloudy pixels lie between the
// layer's nearest point and the march's end.
TEST(CloudDistance, LiesInTheLayerWithTheCloudsOpacity) {
    host::CloudSession& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    gpu::ValidationCheck validation;
    const host::FrameRequest request = gpu::small_request(96, 54);
    csk_settings s = preset(CSK_PRESET_HIGH);
    s.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF;
    s.jitter = CSK_TOGGLE_OFF;
    const host::FrameResult cloud = render(session, s, request);
    s.debug_output = CSK_DEBUG_OUTPUT_CLOUD_DISTANCE;
    const host::FrameResult distance = render(session, s, request);
    size_t cloudy = 0;
    const double bottom = double(s.layer_bottom_m) - request.camera[1]; // the layer is above the camera
    for (size_t i = 0; i < cloud.cloud.size() / 4; ++i) {
        ASSERT_NEAR(distance.cloud[i * 4 + 1], cloud.cloud[i * 4 + 3], 1e-6);
        EXPECT_EQ(distance.cloud[i * 4 + 3], 1.0f);
        if (cloud.cloud[i * 4 + 3] < 0.01f) continue;
        ++cloudy;
        EXPECT_GE(distance.cloud[i * 4], bottom);
        EXPECT_LE(distance.cloud[i * 4], s.max_distance_m);
    }
    EXPECT_GT(cloudy, size_t(50));
}

// GPUs stage each workgroup's samples and clip boxes in shared memory (CLOUDSKY_TEMPORAL_STAGING;
// CPU implementations read per pixel): the same image, with and without a host scene, whole
// rays and rays in parts, over frames that use the history.
TEST(TemporalStaging, StagedSamplesRenderTheSameImage) {
    gpu::ValidationCheck validation;
    host::CloudSession& staged = session_with({{"CLOUDSKY_TEMPORAL_STAGING", "on"}, {"CLOUDSKY_MARCH_PARTS", "on"}});
    host::CloudSession& direct = parts_session();
    for (uint32_t parts : {1u, 4u}) {
        for (bool scene : {false, true}) {
            host::FrameRequest request = gpu::small_request(70, 45); // partial workgroups on both axes
            request.frames = 6;
            request.velocity = {40.0, 0.0, 0.0};
            if (scene)
                request.scene = [](const std::array<double, 3>&, const std::array<double, 3>& dir, double* t,
                                   std::array<float, 4>* color) {
                    if (dir[0] <= 0.0) return false; // a wall to the right, 2 km away
                    *t = 2000.0 / dir[0];
                    *color = {0.2f, 0.3f, 0.2f, 1.0f};
                    return true;
                };
            csk_settings s = preset(CSK_PRESET_HIGH);
            s.march_segments = parts;
            const host::FrameResult a = render(staged, s, request);
            const host::FrameResult b = render(direct, s, request);
            ASSERT_EQ(a.color.size(), b.color.size());
            double worst = 0.0;
            for (size_t i = 0; i < a.color.size(); ++i) {
                worst = std::max(worst, double(std::fabs(a.color[i] - b.color[i])));
                worst = std::max(worst, double(std::fabs(a.cloud[i] - b.cloud[i])));
            }
            EXPECT_LE(worst, 1e-5 * std::max(max_abs(b.color), 1.0)) << parts << " parts, scene " << scene;
        }
    }
}

} // namespace
