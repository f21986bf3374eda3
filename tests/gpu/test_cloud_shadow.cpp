// The cloud shadow map (csk_vk_cloud_shadow): its transmittance at ground points against the
// CPU reference's (csk_reference_sun_transmittance), the ground of cloudsky's own image in
// the clouds' shadow, the cascades' amortised updates, and the refusals of bad input.
#include "gpu_environment.h"

#include <cloudsky/cloudsky_reference.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

// The test's map: 128 texels, cascades of 2, 8 and 32 km (texels of 16, 62 and 250 m).
csk_vk_cloud_shadow_create_info test_map(uint32_t cascades_per_frame = 0, uint32_t update_interval = 0) {
    csk_vk_cloud_shadow_create_info info{};
    info.type = CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW_CREATE_INFO;
    info.resolution = 128;
    info.cascades = 3;
    info.range_m = 32000.0f;
    info.cascades_per_frame = cascades_per_frame;
    info.update_interval_frames = update_interval;
    return info;
}

// cloudsky_shadow.glsl's lookup on the read-back texels, with the sampler's bilinear
// filtering (clamp to edge).
double lookup(const csk_vk_cloud_shadow& shadow, const std::vector<float>& texels, const double p[3],
              int* cascade_used = nullptr) {
    const uint32_t n = shadow.resolution;
    for (uint32_t c = 0; c < shadow.cascade_count; ++c) {
        const float* m = shadow.shadow_from_camera[c];
        const double u = m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12];
        const double v = m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13];
        const double s = m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14];
        if (u < shadow.margin || v < shadow.margin || u > 1.0 - shadow.margin || v > 1.0 - shadow.margin) continue;
        const double x = u * n - 0.5, y = v * n - 0.5;
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        double texel[4] = {};
        for (int k = 0; k < 4; ++k) {
            const int tx = std::clamp(x0 + (k & 1), 0, int(n) - 1), ty = std::clamp(y0 + (k >> 1), 0, int(n) - 1);
            const double w = ((k & 1) ? fx : 1.0 - fx) * ((k >> 1) ? fy : 1.0 - fy);
            const float* t = &texels[((size_t(c) * n + size_t(ty)) * n + size_t(tx)) * 4];
            for (int i = 0; i < 4; ++i) texel[i] += w * t[i];
        }
        if (cascade_used) *cascade_used = int(c);
        return std::exp(-std::clamp((texel[0] - s) * texel[1], 0.0, texel[2]));
    }
    if (cascade_used) *cascade_used = -1;
    return 1.0;
}

// Broken cumulus: a host weather map of stripes along x, 1 km of cumulus (coverage 0.59) and
// 1 km of open sky in turn (texels of 128 m), with the sun along x (azimuth 90 degrees) so that
// each ground point's sun line stays over one stripe: both thick cloud and open ground are
// around every camera. (The default map's cells near the origin are far apart.)
constexpr uint32_t kMapSize = 512; // the context's default weather map

std::vector<uint8_t> broken_weather_texels() {
    std::vector<uint8_t> texels(size_t(kMapSize) * kMapSize * 4);
    for (uint32_t y = 0; y < kMapSize; ++y)
        for (uint32_t x = 0; x < kMapSize; ++x) {
            uint8_t* t = &texels[(size_t(y) * kMapSize + x) * 4];
            t[0] = (y / 8) % 2 == 0 ? 150 : 0;
            t[1] = 0;
            t[2] = 255;
            t[3] = 255;
        }
    return texels;
}

void give_broken_weather(host::CloudSession& session) {
    gpu::upload_weather(session, broken_weather_texels(), kMapSize);
}

struct Comparison {
    double mean_error = 0.0, p95_error = 0.0;
    double mean_truth = 0.0; // the reference's mean ground transmittance
    int thick = 0, thick_dark = 0; // reference <= 0.02, and of those the map < 0.1
    int open = 0, open_bright = 0; // reference >= 0.999 around the point, and the map > 0.99
    size_t points = 0;
};

// Renders frames with a shadow map for `request`, reads it back and compares its ground
// transmittance with the reference's at a grid of ground points within `radius` m.
Comparison compare_with_reference(const host::FrameRequest& request, const csk_settings& settings, double radius,
                                  int grid) {
    host::CloudSession session(gpu::vulkan());
    std::string error;
    session.enable_cloud_shadow(test_map());
    Comparison out;
    EXPECT_EQ(session.init(settings, 2, &error), CSK_SUCCESS) << error;
    give_broken_weather(session);
    host::FrameResult result;
    EXPECT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
    csk_vk_cloud_shadow shadow{};
    std::vector<float> texels;
    EXPECT_TRUE(session.read_cloud_shadow(request.camera, &shadow, &texels, &error)) << error;
    if (texels.empty()) return out;

    std::array<double, 3> camera;
    const csk_frame frame = host::describe_frame(request, request.frames - 1, &camera);
    // The ground points, and around each the four at +-8 m (to tell open sky from a cloud's edge).
    std::vector<double> points;
    for (int j = 0; j < grid; ++j)
        for (int i = 0; i < grid; ++i) {
            const double x = camera[0] + radius * (2.0 * (i + 0.5) / grid - 1.0);
            const double z = camera[2] + radius * (2.0 * (j + 0.5) / grid - 1.0);
            const double offsets[5][2] = {{0, 0}, {8, 0}, {-8, 0}, {0, 8}, {0, -8}};
            for (const auto& o : offsets) points.insert(points.end(), {x + o[0], 0.0, z + o[1]});
        }
    const size_t count = points.size() / 3;
    std::vector<float> truth(count);
    const std::vector<uint8_t> texels_of_map = broken_weather_texels();
    csk_reference_weather weather{};
    weather.type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
    weather.map_size = kMapSize;
    weather.texels = texels_of_map.data();
    csk_reference_options options{};
    options.next = &weather;
    options.light_step_m = 4.0f;
    EXPECT_EQ(csk_reference_sun_transmittance(&settings, &frame, &options, count, points.data(), truth.data()),
              CSK_SUCCESS)
        << csk_reference_last_error();
    std::vector<double> errors;
    for (size_t k = 0; k < count; k += 5) {
        const double p[3] = {points[3 * k] - camera[0], points[3 * k + 1] - camera[1], points[3 * k + 2] - camera[2]};
        const double map = lookup(shadow, texels, p);
        const double ref = truth[k];
        out.mean_truth += ref;
        errors.push_back(std::abs(map - ref));
        if (ref <= 0.02) {
            ++out.thick;
            out.thick_dark += map < 0.1;
        }
        bool open = true;
        for (size_t o = 0; o < 5; ++o) open = open && truth[k + o] >= 0.999f;
        if (open) {
            ++out.open;
            out.open_bright += map > 0.99;
        }
    }
    out.points = errors.size();
    out.mean_truth /= double(errors.size());
    double sum = 0.0;
    for (double e : errors) sum += e;
    out.mean_error = sum / double(errors.size());
    std::sort(errors.begin(), errors.end());
    out.p95_error = errors[size_t(0.95 * double(errors.size() - 1))];
    EXPECT_TRUE(session.log_messages().empty()) << session.log_messages().front().second;
    return out;
}

// A camera on the ground looking along the ground, a broken cumulus sky.
host::FrameRequest ground_request(double sun_elevation_deg) {
    host::FrameRequest r = gpu::small_request(32, 18);
    r.camera = {1200.0, 30.0, -800.0};
    r.sun_elevation_deg = sun_elevation_deg;
    r.sun_azimuth_deg = 90.0;
    return r;
}

csk_settings broken_cloud() {
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    return s;
}

void expect_close_to_reference(double sun_elevation_deg) {
    const Comparison c = compare_with_reference(ground_request(sun_elevation_deg), broken_cloud(), 900.0, 24);
    std::printf("sun %.0f deg: %zu ground points, |map - reference| mean %.4f, 95th percentile %.4f; "
                "thick %d (map < 0.1: %d), open %d (map > 0.99: %d)\n",
                sun_elevation_deg, c.points, c.mean_error, c.p95_error, c.thick, c.thick_dark, c.open, c.open_bright);
    EXPECT_LE(c.mean_error, 0.02);
    EXPECT_LE(c.p95_error, 0.08);
    // Both kinds of ground are there, and each is what it should be.
    ASSERT_GE(c.thick, 10);
    ASSERT_GE(c.open, 10);
    EXPECT_GE(c.thick_dark, c.thick * 95 / 100);
    EXPECT_GE(c.open_bright, c.open * 95 / 100);
}

TEST(CloudShadow, GroundTransmittanceMatchesTheReferenceSunHigh) {
    gpu::ValidationCheck validation;
    expect_close_to_reference(60.0);
}

TEST(CloudShadow, GroundTransmittanceMatchesTheReferenceSunLow) {
    gpu::ValidationCheck validation;
    expect_close_to_reference(15.0);
}

// The thin high layer shadows the ground too (0.5.1): with cirrus over the broken cumulus the
// reference's ground is darker, and the map follows it as closely as without.
TEST(CloudShadow, TheThinHighLayerShadowsTheGround) {
    gpu::ValidationCheck validation;
    csk_settings with_cirrus = broken_cloud();
    with_cirrus.cirrus_coverage = 0.8f;
    const Comparison plain = compare_with_reference(ground_request(60.0), broken_cloud(), 900.0, 12);
    const Comparison cirrus = compare_with_reference(ground_request(60.0), with_cirrus, 900.0, 12);
    std::printf("sun 60 deg, cirrus 0.8: reference ground transmittance %.4f (without cirrus %.4f), |map - "
                "reference| mean %.4f, 95th percentile %.4f\n",
                cirrus.mean_truth, plain.mean_truth, cirrus.mean_error, cirrus.p95_error);
    EXPECT_LT(cirrus.mean_truth, plain.mean_truth - 0.02) << "the sheet casts no shadow in the reference";
    EXPECT_LE(cirrus.mean_error, 0.02);
    EXPECT_LE(cirrus.p95_error, 0.08);
}

// The planet ground of cloudsky's own image is darker where the map puts it in shadow, and
// unchanged in the open: the same frame with and without a map.
TEST(CloudShadow, TheGroundDarkensUnderCloud) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(96, 54);
    request.camera = {0.0, 800.0, 0.0};
    request.pose = {0.0, -35.0, 70.0};
    request.sun_elevation_deg = 50.0;
    csk_settings s = broken_cloud();
    s.aerial_perspective = CSK_TOGGLE_OFF; // the ground's own light, no haze over it
    host::FrameResult lit, shadowed;
    std::string error;
    {
        host::CloudSession session(gpu::vulkan());
        ASSERT_EQ(session.init(s, 2, &error), CSK_SUCCESS) << error;
        give_broken_weather(session);
        ASSERT_EQ(session.render(request, &lit, &error), CSK_SUCCESS) << error;
    }
    csk_vk_cloud_shadow shadow{};
    std::vector<float> texels;
    {
        host::CloudSession session(gpu::vulkan());
        session.enable_cloud_shadow(test_map());
        ASSERT_EQ(session.init(s, 2, &error), CSK_SUCCESS) << error;
        give_broken_weather(session);
        ASSERT_EQ(session.render(request, &shadowed, &error), CSK_SUCCESS) << error;
        ASSERT_TRUE(session.read_cloud_shadow(request.camera, &shadow, &texels, &error)) << error;
        EXPECT_NE(shadowed.passes.count("cloud_shadow"), 0u) << "the shadow pass is timed as cloud_shadow";
    }
    const std::vector<float> ground = host::ground_depth(request, request.camera, double(s.planet_radius_m));
    int dark = 0, in_shadow = 0, open = 0, unchanged = 0;
    for (uint32_t y = 0; y < request.height; ++y)
        for (uint32_t x = 0; x < request.width; ++x) {
            const size_t i = size_t(y) * request.width + x;
            // Ground seen through clear air only: no cloud in front of it.
            if (!std::isfinite(ground[i]) || lit.cloud[4 * i + 3] > 1e-4f) continue;
            const std::array<double, 3> dir = host::pixel_ray(request, x, y);
            const double p[3] = {dir[0] * ground[i], dir[1] * ground[i], dir[2] * ground[i]};
            const double t = lookup(shadow, texels, p);
            const double ratio = shadowed.color[4 * i + 1] / std::max(lit.color[4 * i + 1], 1e-9f);
            if (t < 0.2) {
                ++in_shadow;
                dark += ratio < 0.6;
            } else if (t > 0.999) {
                ++open;
                unchanged += std::abs(ratio - 1.0) < 2e-3;
            }
        }
    std::printf("ground pixels in shadow %d (darker: %d), in the open %d (unchanged: %d)\n", in_shadow, dark, open,
                unchanged);
    ASSERT_GE(in_shadow, 20);
    ASSERT_GE(open, 20);
    EXPECT_GE(dark, in_shadow * 9 / 10);
    EXPECT_GE(unchanged, open * 9 / 10);
}

// The light shafts (0.5.2): with the map, the haze in front of the ground loses the sun's
// single scattering where clouds shadow the air between, and only there. Ground seen through
// clear air: where the map lights the whole path the pixel stays within 1% of the one without
// shafts (the light-shaft volume's 64 columns and 32 depths blur the shadows' edges a little),
// where it shadows a third of it or more the pixel is darker; no pixel is brighter.
TEST(CloudShadow, TheShadowedAirLosesItsSunlightInTheLightShafts) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(96, 54);
    request.camera = {0.0, 800.0, 0.0};
    // Along the stripes (+X), with the sun along them too: a ray's air stays under one stripe,
    // in the open or under cloud; ground 1.6 km and more away.
    request.pose = {90.0, -30.0, 40.0};
    request.sun_elevation_deg = 50.0;
    request.sun_azimuth_deg = 90.0;
    const csk_settings s = broken_cloud();
    host::FrameResult shafts, no_shafts;
    csk_vk_cloud_shadow shadow{};
    std::vector<float> texels;
    std::string error;
    for (bool on : {true, false}) {
        host::CloudSession session(gpu::vulkan());
        session.enable_cloud_shadow(test_map());
        if (!on) setenv("CLOUDSKY_LIGHT_SHAFTS", "off", 1);
        ASSERT_EQ(session.init(s, 2, &error), CSK_SUCCESS) << error;
        unsetenv("CLOUDSKY_LIGHT_SHAFTS");
        give_broken_weather(session);
        ASSERT_EQ(session.render(request, on ? &shafts : &no_shafts, &error), CSK_SUCCESS) << error;
        if (on) {
            ASSERT_TRUE(session.read_cloud_shadow(request.camera, &shadow, &texels, &error)) << error;
        }
    }
    const std::vector<float> ground = host::ground_depth(request, request.camera, double(s.planet_radius_m));
    int lit_paths = 0, lit_same = 0, shadowed_paths = 0, shadowed_darker = 0, brighter = 0;
    double shadowed_ratio = 0.0, lit_ratio = 0.0;
    for (uint32_t y = 0; y < request.height; ++y)
        for (uint32_t x = 0; x < request.width; ++x) {
            const size_t i = size_t(y) * request.width + x;
            const float g_on = shafts.color[4 * i + 1], g_off = no_shafts.color[4 * i + 1];
            brighter += g_on > g_off * (1.0f + 1e-4f) + 1e-7f;
            if (!std::isfinite(ground[i]) || no_shafts.cloud[4 * i + 3] > 1e-4f) continue; // ground in clear air only
            const std::array<double, 3> dir = host::pixel_ray(request, x, y);
            // The path's sunlit fraction from the read-back map, finer than the shader's 8 samples.
            // (The aerial range is max_distance_m, clamped to 1..400 km: frame_setup.cpp.)
            const double span = std::min(double(ground[i]), std::clamp(double(s.max_distance_m), 1000.0, 400000.0));
            double lit = 0.0;
            for (int k = 0; k < 64; ++k) {
                const double t = (k + 0.5) / 64.0 * span;
                const double p[3] = {dir[0] * t, dir[1] * t, dir[2] * t};
                lit += lookup(shadow, texels, p) / 64.0;
            }
            if (lit > 0.999) {
                ++lit_paths;
                lit_same += std::abs(g_on - g_off) <= 0.01f * g_off;
                lit_ratio += g_on / g_off;
            } else if (lit < 0.67) {
                ++shadowed_paths;
                shadowed_darker += g_on < g_off * 0.999f;
                shadowed_ratio += g_on / g_off;
            }
        }
    std::printf("ground through lit air %d (within 1%%: %d, green %.4f of the unshadowed air's on average), through "
                "shadowed air %d (darker: %d, green %.3f), brighter %d\n",
                lit_paths, lit_same, lit_ratio / std::max(lit_paths, 1), shadowed_paths, shadowed_darker,
                shadowed_ratio / std::max(shadowed_paths, 1), brighter);
    ASSERT_GE(lit_paths, 20);
    ASSERT_GE(shadowed_paths, 20);
    EXPECT_GE(lit_same, lit_paths * 9 / 10);
    EXPECT_GE(shadowed_darker, shadowed_paths * 9 / 10);
    EXPECT_EQ(brighter, 0);
}

// The first frame writes every cascade; later ones one each, in turn, each centred on the
// camera of the frame that wrote it (an update every frame here; every second by default).
TEST(CloudShadow, CascadesAreUpdatedInTurn) {
    gpu::ValidationCheck validation;
    host::CloudSession session(gpu::vulkan());
    session.enable_cloud_shadow(test_map(1, 1));
    std::string error;
    ASSERT_EQ(session.init(broken_cloud(), 2, &error), CSK_SUCCESS) << error;
    host::FrameRequest request = gpu::small_request(16, 16);
    request.reset_history = true;
    host::FrameResult result;
    csk_vk_cloud_shadow before{}, after{};
    const std::array<double, 3> origin{0.0, 0.0, 0.0};
    request.frames = 1;
    ASSERT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
    ASSERT_EQ(csk_vk_view_get_cloud_shadow(session.view(), origin.data(), &before), CSK_SUCCESS);
    EXPECT_EQ(before.ready, 1u);
    for (int frame = 0; frame < 3; ++frame) {
        request.reset_history = false;
        request.time_s += 1.0 / 60.0;
        request.camera[0] += 300.0; // more than a texel of every cascade
        ASSERT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
        ASSERT_EQ(csk_vk_view_get_cloud_shadow(session.view(), origin.data(), &after), CSK_SUCCESS);
        // Exactly one cascade, the frame's in turn, was placed anew (its offset column moved).
        for (uint32_t c = 0; c < 3; ++c) {
            const bool moved = before.shadow_from_camera[c][12] != after.shadow_from_camera[c][12];
            EXPECT_EQ(moved, c == uint32_t(frame)) << "frame " << frame << ", cascade " << c;
        }
        before = after;
    }
}

TEST(CloudShadow, BadInputIsRefused) {
    gpu::ValidationCheck validation;
    host::CloudSession& shared = gpu::shared_session();
    csk_context* context = shared.context();
    csk_view_create_info info{};
    info.width = info.height = 8;
    csk_view* view = nullptr;
    // Out-of-range fields, each named.
    const auto refused = [&](csk_vk_cloud_shadow_create_info shadow) {
        info.next = &shadow;
        const csk_result r = csk_view_create(context, &info, &view);
        info.next = nullptr;
        return r == CSK_ERROR_OUT_OF_RANGE && view == nullptr;
    };
    csk_vk_cloud_shadow_create_info bad = test_map();
    bad.resolution = 8;
    EXPECT_TRUE(refused(bad));
    bad = test_map();
    bad.cascades = 5;
    EXPECT_TRUE(refused(bad));
    bad = test_map();
    bad.range_m = NAN;
    EXPECT_TRUE(refused(bad));
    bad = test_map();
    bad.cascades_per_frame = 4;
    EXPECT_TRUE(refused(bad));
    bad = test_map();
    bad.steps = 2000;
    EXPECT_TRUE(refused(bad));
    bad = test_map();
    bad.update_interval_frames = 65;
    EXPECT_TRUE(refused(bad));
    // The same struct twice in the chain.
    csk_vk_cloud_shadow_create_info first = test_map(), second = test_map();
    first.next = &second;
    info.next = &first;
    EXPECT_EQ(csk_view_create(context, &info, &view), CSK_ERROR_INVALID_ARGUMENT);
    info.next = nullptr;
    // A view without a map has none to describe; NULL and NaN arguments.
    ASSERT_EQ(csk_view_create(context, &info, &view), CSK_SUCCESS);
    const double camera[3] = {0.0, 100.0, 0.0};
    csk_vk_cloud_shadow out{};
    EXPECT_EQ(csk_vk_view_get_cloud_shadow(view, camera, &out), CSK_ERROR_INVALID_STATE);
    EXPECT_EQ(csk_vk_view_get_cloud_shadow(view, nullptr, &out), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_vk_view_get_cloud_shadow(view, camera, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_vk_view_get_cloud_shadow(nullptr, camera, &out), CSK_ERROR_INVALID_ARGUMENT);
    csk_view_destroy(view);
    csk_vk_cloud_shadow_create_info good = test_map();
    info.next = &good;
    ASSERT_EQ(csk_view_create(context, &info, &view), CSK_SUCCESS);
    const double nan_camera[3] = {0.0, NAN, 0.0};
    EXPECT_EQ(csk_vk_view_get_cloud_shadow(view, nan_camera, &out), CSK_ERROR_OUT_OF_RANGE);
    out.type = CSK_STRUCTURE_TYPE_FRAME;
    EXPECT_EQ(csk_vk_view_get_cloud_shadow(view, camera, &out), CSK_ERROR_INVALID_ARGUMENT);
    out = csk_vk_cloud_shadow{};
    // Before any frame: described, not ready.
    ASSERT_EQ(csk_vk_view_get_cloud_shadow(view, camera, &out), CSK_SUCCESS);
    EXPECT_EQ(out.ready, 0u);
    EXPECT_EQ(out.cascade_count, 3u);
    EXPECT_EQ(out.resolution, 128u);
    EXPECT_FLOAT_EQ(out.extent_m[0], 2000.0f);
    EXPECT_FLOAT_EQ(out.extent_m[2], 32000.0f);
    csk_view_destroy(view);
}

} // namespace
