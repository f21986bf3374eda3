// Rendered images have the properties the model promises (on lavapipe, validation on).
#include "gpu_environment.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace {

struct ImageStats {
    size_t pixels = 0;
    size_t non_finite = 0;
    size_t negative = 0;
    double max_opacity = 0.0;
    size_t cloudy_pixels = 0; // opacity > 0.05
    double max_radiance = 0.0;
};

ImageStats stats(const host::FrameResult& r) {
    ImageStats s;
    s.pixels = size_t(r.width) * r.height;
    for (size_t i = 0; i < s.pixels; ++i) {
        for (int c = 0; c < 4; ++c) {
            // The colour is read back only for RGBA32F targets; the cloud image always.
            const float v = r.color.empty() ? 0.0f : r.color[i * 4 + c], w = r.cloud[i * 4 + c];
            if (!std::isfinite(v) || !std::isfinite(w)) ++s.non_finite;
            if (v < 0.0f || w < 0.0f) ++s.negative;
            if (c < 3) s.max_radiance = std::max(s.max_radiance, double(w));
        }
        const double a = r.cloud[i * 4 + 3];
        s.max_opacity = std::max(s.max_opacity, a);
        if (a > 0.05) ++s.cloudy_pixels;
    }
    return s;
}

host::FrameResult render(const host::FrameRequest& request, host::CloudSession& session = gpu::shared_session()) {
    host::FrameResult result;
    std::string error;
    EXPECT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
    return result;
}

TEST(Render, DefaultWeatherShowsClouds) {
    gpu::ValidationCheck validation;
    const auto r = render(gpu::small_request());
    const ImageStats s = stats(r);
    EXPECT_EQ(s.non_finite, 0u);
    EXPECT_EQ(s.negative, 0u);
    EXPECT_GT(s.max_opacity, 0.5) << "some cloud is nearly opaque";
    EXPECT_GT(s.cloudy_pixels, s.pixels / 50) << "clouds cover at least 2% of the view";
    EXPECT_LT(s.cloudy_pixels, s.pixels) << "and not all of it";
    // The final image is the sky behind the clouds plus the clouds: never darker than the
    // clouds' own radiance.
    for (size_t i = 0; i < s.pixels; ++i)
        for (int c = 0; c < 3; ++c) ASSERT_GE(r.color[i * 4 + c] + 1e-6f, r.cloud[i * 4 + c]);
}

TEST(Render, CoverageZeroMeansNoCloud) {
    gpu::ValidationCheck validation;
    auto& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    csk_settings s{};
    csk_get_settings(session.context(), &s);
    s.coverage = 0.0f;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    const auto r = render(gpu::small_request());
    const ImageStats st = stats(r);
    EXPECT_EQ(st.non_finite, 0u);
    EXPECT_EQ(st.max_opacity, 0.0);
    EXPECT_EQ(st.max_radiance, 0.0);
    // The sky is still drawn.
    double sum = 0.0;
    for (size_t i = 0; i < st.pixels; ++i) sum += r.color[i * 4 + 2];
    EXPECT_GT(sum / double(st.pixels), 0.05);
}

TEST(Render, FixedSeedIsStableAcrossContexts) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_HIGH, &settings);
    auto request = gpu::small_request(48, 27);
    request.frames = 2;
    // Two fresh contexts number their frames from 0 alike: same noise, same jitter, same image.
    host::FrameResult results[2];
    for (auto& result : results) {
        host::CloudSession session(gpu::vulkan());
        std::string error;
        ASSERT_EQ(session.init(settings, 2, &error), CSK_SUCCESS) << error;
        ASSERT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
    }
    EXPECT_EQ(std::memcmp(results[0].color.data(), results[1].color.data(), results[0].color.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(results[0].cloud.data(), results[1].cloud.data(), results[0].cloud.size() * sizeof(float)), 0);
    EXPECT_GT(stats(results[0]).cloudy_pixels, 0u);
}

// The batched fetch order (GPUs' default: every read of a sample issued at once) is a
// schedule, not an approximation: it renders what the work-efficient order (CPUs' default)
// renders, for every march variant (hardware and exact filtering, the temporal march, fetch
// counts aside). CLOUDSKY_FETCH_BATCHING picks the order when a context is created.
TEST(Render, BatchedFetchesRenderTheSameImage) {
    gpu::ValidationCheck validation;
    struct Case {
        const char* name;
        csk_preset preset;
        csk_temporal_pattern pattern;
        bool decks = false; // three layers and the thin high one (the light march crosses them)
    };
    const Case cases[] = {{"high, every pixel", CSK_PRESET_HIGH, CSK_TEMPORAL_PATTERN_OFF},
                          {"high, 1/16 march", CSK_PRESET_HIGH, CSK_TEMPORAL_PATTERN_DEFAULT},
                          {"low, 1/16 march", CSK_PRESET_LOW, CSK_TEMPORAL_PATTERN_DEFAULT},
                          {"reference (exact filtering, 48 light steps)", CSK_PRESET_REFERENCE,
                           CSK_TEMPORAL_PATTERN_DEFAULT},
                          {"high, three decks and cirrus, every pixel", CSK_PRESET_HIGH, CSK_TEMPORAL_PATTERN_OFF, true}};
    for (const Case& c : cases) {
        // The reference preset marches 10 m steps with 48 light samples: a smaller image.
        auto request = c.preset == CSK_PRESET_REFERENCE ? gpu::small_request(32, 18) : gpu::small_request(64, 36);
        request.frames = 3;
        csk_settings settings{};
        csk_settings_default(c.preset, &settings);
        if (c.pattern != CSK_TEMPORAL_PATTERN_DEFAULT) settings.temporal_pattern = c.pattern;
        if (c.decks) {
            settings.layer2_bottom_m = 600.0f;
            settings.layer2_top_m = 1200.0f;
            settings.layer2_coverage = 1.2f;
            settings.layer2_type = 0.5f;
            settings.layer3_bottom_m = 5000.0f;
            settings.layer3_top_m = 6000.0f;
            settings.layer3_coverage = 1.0f;
            settings.layer3_type = 0.5f;
            settings.cirrus_coverage = 0.6f;
            request.camera = {0.0, 1350.0, 0.0}; // between the lower decks
        }
        host::FrameResult results[2];
        for (int batched = 0; batched < 2; ++batched) {
            setenv("CLOUDSKY_FETCH_BATCHING", batched ? "on" : "off", 1);
            host::CloudSession session(gpu::vulkan());
            std::string error;
            ASSERT_EQ(session.init(settings, 2, &error), CSK_SUCCESS) << error;
            ASSERT_EQ(session.render(request, &results[batched], &error), CSK_SUCCESS) << error;
        }
        unsetenv("CLOUDSKY_FETCH_BATCHING");
        double max_difference = 0.0, max_value = 0.0;
        for (size_t i = 0; i < results[0].cloud.size(); ++i) {
            max_difference = std::max(max_difference, double(std::fabs(results[0].cloud[i] - results[1].cloud[i])));
            max_value = std::max(max_value, double(std::fabs(results[0].cloud[i])));
        }
        EXPECT_LE(max_difference, 1e-5 * max_value) << c.name;
        EXPECT_GT(stats(results[0]).cloudy_pixels, 0u) << c.name;
    }
}

// Without clouds an invocation may shade a tile of pixels (CLOUDSKY_SKY_TILE=2|4; by default
// one pixel): a schedule, not an approximation. Each tile renders the sky, the ground and a
// host scene exactly as one pixel an invocation does, at a size that no tile (8n pixels a
// workgroup) divides.
TEST(Render, SkyTilesRenderTheSameImage) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_HIGH, &settings);
    settings.coverage = 0.0f;
    host::FrameResult without_scene;
    for (const bool with_scene : {false, true}) {
        auto request = gpu::small_request(75, 41);
        if (with_scene) // a wall 600 m ahead over part of the view
            request.scene = [](const std::array<double, 3>& camera, const std::array<double, 3>& dir, double* t,
                               std::array<float, 4>* color) {
                if (dir[2] >= 0.0) return false;
                const double d = (-600.0 - camera[2]) / dir[2];
                const double x = camera[0] + d * dir[0], y = camera[1] + d * dir[1];
                if (x < -100.0 || x > 300.0 || y < 0.0 || y > 450.0) return false;
                *t = d;
                *color = {0.2f, 0.3f, 0.1f, 1.0f};
                return true;
            };
        host::FrameResult results[3];
        const char* tiles[3] = {"1", "2", "4"};
        for (int k = 0; k < 3; ++k) {
            setenv("CLOUDSKY_SKY_TILE", tiles[k], 1);
            host::CloudSession session(gpu::vulkan());
            std::string error;
            ASSERT_EQ(session.init(settings, 2, &error), CSK_SUCCESS) << error;
            ASSERT_EQ(session.render(request, &results[k], &error), CSK_SUCCESS) << error;
        }
        unsetenv("CLOUDSKY_SKY_TILE");
        const ImageStats st = stats(results[0]);
        EXPECT_EQ(st.non_finite, 0u);
        EXPECT_EQ(st.max_opacity, 0.0) << "the sky alone";
        for (int k = 1; k < 3; ++k)
            EXPECT_EQ(std::memcmp(results[0].color.data(), results[k].color.data(),
                                  results[0].color.size() * sizeof(float)),
                      0)
                << "tile " << tiles[k] << (with_scene ? ", over the scene" : "");
        // The image is not uniform (sky above, ground below, the wall): a missed pixel shows.
        const auto [lo, hi] = std::minmax_element(results[0].color.begin(), results[0].color.end());
        EXPECT_GT(*hi - *lo, 0.05f);
        if (!with_scene) without_scene = results[0];
        else
            EXPECT_NE(std::memcmp(without_scene.color.data(), results[0].color.data(),
                                  results[0].color.size() * sizeof(float)),
                      0)
                << "the wall must be in view";
    }
}

TEST(Render, TranslationByWholeWorldPeriodsRendersTheSameImage) {
    gpu::ValidationCheck validation;
    auto& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    csk_settings s{};
    csk_get_settings(session.context(), &s);
    s.jitter = CSK_TOGGLE_OFF; // the same image at any frame index
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    auto request = gpu::small_request(64, 36);
    request.camera = {1234.5, 2500.0, -777.25};
    const auto a = render(request);
    request.camera = {1234.5 + 1e6 * s.world_period_m, 2500.0, -777.25 - 3e5 * s.world_period_m};
    const auto b = render(request);
    EXPECT_EQ(std::memcmp(a.color.data(), b.color.data(), a.color.size() * sizeof(float)), 0);
    EXPECT_GT(stats(a).cloudy_pixels, 0u) << "the comparison must include clouds";
}

TEST(Render, WindMovesTheCloudsAndOnlyTheWind) {
    gpu::ValidationCheck validation;
    auto& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    csk_settings s{};
    csk_get_settings(session.context(), &s);
    s.jitter = CSK_TOGGLE_OFF;
    s.wind_speed_mps = 50.0f;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    auto request = gpu::small_request(64, 36);
    const auto a = render(request);
    request.time_s = 60.0;
    const auto b = render(request);
    EXPECT_NE(std::memcmp(a.cloud.data(), b.cloud.data(), a.cloud.size() * sizeof(float)), 0);
    s.wind_speed_mps = 0.0f;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    request.time_s = 0.0;
    const auto c = render(request);
    request.time_s = 1e6;
    const auto d = render(request);
    EXPECT_EQ(std::memcmp(c.cloud.data(), d.cloud.data(), c.cloud.size() * sizeof(float)), 0);
}

TEST(Render, SeedChangesTheClouds) {
    gpu::ValidationCheck validation;
    auto& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    csk_settings s{};
    csk_get_settings(session.context(), &s);
    s.jitter = CSK_TOGGLE_OFF;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    const auto a = render(gpu::small_request(48, 27));
    s.seed = 12345u;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    const auto b = render(gpu::small_request(48, 27));
    EXPECT_NE(std::memcmp(a.cloud.data(), b.cloud.data(), a.cloud.size() * sizeof(float)), 0);
    s.seed = 0u; // back to the default content for the other tests
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    const auto c = render(gpu::small_request(48, 27));
    EXPECT_EQ(std::memcmp(a.cloud.data(), c.cloud.data(), a.cloud.size() * sizeof(float)), 0);
}

TEST(Render, AboveTheLayerLookingUpSeesOnlySky) {
    gpu::ValidationCheck validation;
    auto request = gpu::small_request(32, 18);
    request.camera = {0.0, 9000.0, 0.0};
    request.pose.pitch_deg = 60.0;
    const auto r = render(request);
    EXPECT_EQ(stats(r).max_opacity, 0.0);
}

TEST(Render, EveryColorFormatAndPresetRenders) {
    gpu::ValidationCheck validation;
    for (VkFormat format : {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R32G32B32A32_SFLOAT}) {
        auto request = gpu::small_request(24, 16);
        request.color_format = format;
        host::FrameResult r;
        std::string error;
        ASSERT_EQ(gpu::shared_session().render(request, &r, &error), CSK_SUCCESS) << error;
        EXPECT_EQ(stats(r).non_finite, 0u);
        EXPECT_GT(stats(r).cloudy_pixels, 0u);
    }
    auto& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    for (int p = CSK_PRESET_REFERENCE; p <= CSK_PRESET_PAPER; ++p) {
        csk_settings s{};
        csk_settings_default(csk_preset(p), &s);
        ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
        const auto r = render(gpu::small_request(24, 16));
        const ImageStats st = stats(r);
        EXPECT_EQ(st.non_finite, 0u) << csk_preset_name(csk_preset(p));
        EXPECT_EQ(st.negative, 0u) << csk_preset_name(csk_preset(p));
    }
}

TEST(Render, FetchCountDiagnostic) {
    gpu::ValidationCheck validation;
    auto& session = gpu::shared_session();
    gpu::SettingsGuard guard(session);
    csk_settings s{};
    csk_get_settings(session.context(), &s);
    s.debug_output = CSK_DEBUG_OUTPUT_FETCH_COUNTS;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    auto request = gpu::small_request(48, 27);
    const auto counted = render(request);
    double total = 0.0, light = 0.0, steps = 0.0;
    for (size_t i = 0; i < size_t(48) * 27; ++i) {
        const float* px = &counted.cloud[i * 4];
        for (int c = 0; c < 4; ++c) ASSERT_EQ(px[c], std::floor(px[c])) << "counts are whole numbers";
        ASSERT_LE(px[1], px[0]) << "light fetches are part of all fetches";
        total += px[0];
        light += px[1];
        steps += px[2];
    }
    EXPECT_GT(total, 0.0);
    EXPECT_GT(light, 0.0);
    EXPECT_GT(steps, 0.0);
    // Looking up from above the layer: nothing to march, no fetch.
    request.camera = {0.0, 9000.0, 0.0};
    request.pose.pitch_deg = 60.0;
    const auto empty = render(request);
    for (float v : empty.cloud) ASSERT_EQ(v, 0.0f);
}

TEST(Render, TimingsAndMemoryAreReported) {
    gpu::ValidationCheck validation;
    auto request = gpu::small_request(32, 18);
    request.frames = 4;
    const auto r = render(request);
    ASSERT_TRUE(r.passes.count("clouds"));
    EXPECT_GE(r.passes.at("clouds").gpu_ms.size(), 2u);
    for (double ms : r.passes.at("clouds").gpu_ms) {
        EXPECT_GT(ms, 0.0);
        EXPECT_LT(ms, 60000.0);
    }
    csk_memory_usage memory{};
    ASSERT_EQ(csk_get_memory_usage(gpu::shared_session().context(), &memory), CSK_SUCCESS);
    EXPECT_EQ(memory.gpu_noise_bytes >= 128ull * 128 * 128 * 4 + 32ull * 32 * 32 * 4, true);
    EXPECT_GE(memory.gpu_weather_bytes, 512ull * 512 * 4);
    EXPECT_GT(memory.gpu_view_bytes, 0u);
    EXPECT_GE(memory.gpu_bytes, memory.gpu_noise_bytes + memory.gpu_weather_bytes + memory.gpu_view_bytes);
    EXPECT_GT(memory.host_bytes, 0u);
}

} // namespace
