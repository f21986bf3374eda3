// Depth-aware compositing over a host scene (csk_vk_scene) on lavapipe, validation on, with
// scenes the tests draw themselves (the session uploads them as a raster pass would): a
// wall nearer than the cloud layer, a mountain face that rises into it, standard and
// reversed Z, depth formats, the cost of occluded pixels, and a flight past a silhouette.
#include "gpu_environment.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

namespace {

constexpr uint32_t kWidth = 160, kHeight = 90;

// An axis-aligned rectangle in the plane z = `z` (the camera looks along -Z), spanning
// x0..x1 and altitudes y0..y1, of one colour.
struct Wall {
    double z, x0, x1, y0, y1;
    std::array<float, 4> color;

    bool hit(const std::array<double, 3>& camera, const std::array<double, 3>& dir, double* t,
             std::array<float, 4>* c) const {
        if (dir[2] >= 0.0) return false;
        const double d = (z - camera[2]) / dir[2];
        if (!(d > 0.0)) return false;
        const double x = camera[0] + d * dir[0], y = camera[1] + d * dir[1];
        if (x < x0 || x > x1 || y < y0 || y > y1) return false;
        *t = d;
        *c = color;
        return true;
    }
};

host::FrameRequest request_with(const Wall& wall) {
    host::FrameRequest r = gpu::small_request(kWidth, kHeight);
    r.scene = [wall](const std::array<double, 3>& camera, const std::array<double, 3>& dir, double* t,
                     std::array<float, 4>* c) { return wall.hit(camera, dir, t, c); };
    return r;
}

// 600 m ahead, up to 100 m above the camera: every ray that meets it does so long before the
// layer (1500 m up, the camera at 350 m).
const Wall kNearWall{-600.0, -400.0, 400.0, 0.0, 450.0, {0.2f, 0.3f, 0.1f, 1.0f}};
// 3 km ahead, rising to 3000 m: into the layer (1500-4000 m).
const Wall kMountain{-3000.0, -6000.0, 6000.0, 0.0, 3000.0, {0.25f, 0.22f, 0.2f, 1.0f}};

// Which pixels of `request` (a still camera) see `wall`, and at what distance.
std::vector<double> wall_distances(const host::FrameRequest& request, const Wall& wall) {
    std::vector<double> t(size_t(request.width) * request.height, -1.0);
    for (uint32_t y = 0; y < request.height; ++y)
        for (uint32_t x = 0; x < request.width; ++x) {
            std::array<float, 4> c;
            double d;
            if (wall.hit(request.camera, host::pixel_ray(request, x, y), &d, &c)) t[size_t(y) * request.width + x] = d;
        }
    return t;
}

// An RGBA image of kWidth x kHeight as a colour PFM (RGB, rows bottom to top, little endian).
void write_pfm(const std::string& path, const std::vector<float>& rgba) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return;
    std::fprintf(f, "PF\n%u %u\n-1.0\n", kWidth, kHeight);
    for (uint32_t y = kHeight; y-- > 0;)
        for (uint32_t x = 0; x < kWidth; ++x) std::fwrite(&rgba[(size_t(y) * kWidth + x) * 4], sizeof(float), 3, f);
    std::fclose(f);
}

class Scene : public ::testing::Test {
  protected:
    host::FrameResult render(const host::FrameRequest& request, csk_preset preset = CSK_PRESET_HIGH,
                             csk_temporal_pattern pattern = CSK_TEMPORAL_PATTERN_DEFAULT, float coverage = 0.0f) {
        csk_settings s{};
        csk_settings_default(preset, &s);
        s.aerial_perspective = aerial_;
        if (pattern != CSK_TEMPORAL_PATTERN_DEFAULT) s.temporal_pattern = pattern;
        if (coverage > 0.0f) s.coverage = coverage;
        EXPECT_EQ(csk_set_settings(session_.context(), &s), CSK_SUCCESS);
        host::FrameResult r;
        std::string error;
        EXPECT_EQ(session_.render(request, &r, &error), CSK_SUCCESS) << error;
        return r;
    }
    // The same from a context of its own: frame indices (and so the march jitter) from 0, so
    // that two such renders differ only by what their requests differ in.
    host::FrameResult render_fresh(const host::FrameRequest& request, csk_temporal_pattern pattern,
                                   float coverage = 0.0f) {
        csk_settings s{};
        csk_settings_default(CSK_PRESET_HIGH, &s);
        s.aerial_perspective = aerial_;
        s.temporal_pattern = pattern;
        if (coverage > 0.0f) s.coverage = coverage;
        host::CloudSession session(gpu::vulkan());
        host::FrameResult r;
        std::string error;
        EXPECT_EQ(session.init(s, 2, &error), CSK_SUCCESS) << error;
        EXPECT_EQ(session.render(request, &r, &error), CSK_SUCCESS) << error;
        return r;
    }
    void SetUp() override {
        csk_settings settings{};
        csk_settings_default(CSK_PRESET_HIGH, &settings);
        settings.aerial_perspective = aerial_;
        std::string error;
        ASSERT_EQ(session_.init(settings, 2, &error), CSK_SUCCESS) << error;
    }
    // The compositing contract is checked without the atmosphere's haze (the host's pixels
    // stay exactly as given); AerialPerspectiveHazesDistantGeometry turns it on.
    csk_toggle aerial_ = CSK_TOGGLE_OFF;
    host::CloudSession session_{gpu::vulkan()};
    gpu::ValidationCheck validation_;
};

TEST_F(Scene, GeometryNearerThanTheLayerKeepsTheHostColour) {
    for (csk_temporal_pattern pattern : {CSK_TEMPORAL_PATTERN_OFF, CSK_TEMPORAL_PATTERN_SIXTEENTH}) {
        host::FrameRequest request = request_with(kNearWall);
        request.frames = 4;
        const host::FrameResult with = render_fresh(request, pattern);
        host::FrameRequest open = request;
        open.scene = nullptr;
        const host::FrameResult without = render_fresh(open, pattern);
        const std::vector<double> on_wall = wall_distances(request, kNearWall);
        size_t wall = 0, sky_cloudy = 0, sky_compared = 0;
        double sky_difference = 0.0;
        for (uint32_t y = 0; y < kHeight; ++y) {
            for (uint32_t x = 0; x < kWidth; ++x) {
                const size_t i = size_t(y) * kWidth + x;
                if (on_wall[i] > 0.0) {
                    ++wall;
                    ASSERT_EQ(std::memcmp(&with.color[i * 4], &with.scene_color[i * 4], 4 * sizeof(float)), 0)
                        << "pattern " << pattern << ", wall pixel " << x << "," << y << " changed";
                    EXPECT_EQ(with.cloud[i * 4 + 3], 0.0f);
                    continue;
                }
                // Sky well away from the wall (8 px: two 4x4 blocks) renders as without it.
                bool near_wall = false;
                for (int dy = -8; dy <= 8 && !near_wall; ++dy)
                    for (int dx = -8; dx <= 8 && !near_wall; ++dx) {
                        const int xx = int(x) + dx, yy = int(y) + dy;
                        if (xx < 0 || yy < 0 || xx >= int(kWidth) || yy >= int(kHeight)) continue;
                        const size_t j = size_t(yy) * kWidth + size_t(xx);
                        near_wall = on_wall[j] > 0.0;
                    }
                if (near_wall) continue;
                ++sky_compared;
                if (with.cloud[i * 4 + 3] > 0.05f) ++sky_cloudy;
                for (int c = 0; c < 4; ++c)
                    sky_difference = std::max(sky_difference, double(std::fabs(with.cloud[i * 4 + c] - without.cloud[i * 4 + c])));
            }
        }
        std::printf("pattern %d: %zu wall pixels unchanged; %zu sky pixels away from it, %zu cloudy, max change %.3g\n",
                    int(pattern), wall, sky_compared, sky_cloudy, sky_difference);
        EXPECT_GT(wall, size_t(kWidth * kHeight / 20));
        EXPECT_GT(sky_cloudy, size_t(20)) << "the sky above the wall shows the clouds";
        EXPECT_LE(sky_difference, 1e-5);
    }
}

// A flight simulator's terrain reaches the horizon, hundreds of kilometres away: geometry
// at 100 and 300 km that the rays meet before the layer (here the paper's, 11-16 km up)
// keeps the host's colour exactly, with standard Z (far plane 1e6 m) and reversed Z
// (infinite far plane), with and without a pattern; beside it the sky is drawn.
TEST_F(Scene, GeometryHundredsOfKilometresAwayIsKept) {
    for (double distance : {100000.0, 300000.0}) {
        for (bool reversed : {false, true}) {
            for (csk_temporal_pattern pattern : {CSK_TEMPORAL_PATTERN_OFF, CSK_TEMPORAL_PATTERN_SIXTEENTH}) {
                host::FrameRequest request = gpu::small_request(64, 36);
                request.pose = {0.0, 0.4, 6.0}; // a narrow view just above the horizon
                request.reversed_z = reversed;
                request.frames = 2;
                // A band of terrain, met `distance` away along the rays up to 0.57 degrees above the
                // horizon (below 10.5 km there: under the layer).
                auto band = [distance](const std::array<double, 3>&, const std::array<double, 3>& dir, double* t,
                                       std::array<float, 4>* c) {
                    if (dir[1] < 0.0 || dir[1] > 0.01) return false;
                    *t = distance;
                    *c = {0.3f, 0.25f, 0.2f, 1.0f};
                    return true;
                };
                request.scene = band;
                csk_settings s{};
                csk_settings_default(CSK_PRESET_HIGH, &s);
                s.aerial_perspective = CSK_TOGGLE_OFF;
                s.temporal_pattern = pattern;
                s.layer_bottom_m = 11000.0f;
                s.layer_top_m = 16000.0f;
                s.coverage = 1.4f;
                ASSERT_EQ(csk_set_settings(session_.context(), &s), CSK_SUCCESS);
                host::FrameResult r;
                std::string error;
                ASSERT_EQ(session_.render(request, &r, &error), CSK_SUCCESS) << error;
                size_t kept = 0, sky = 0;
                for (uint32_t y = 0; y < request.height; ++y)
                    for (uint32_t x = 0; x < request.width; ++x) {
                        const size_t i = size_t(y) * request.width + x;
                        double t;
                        std::array<float, 4> c;
                        if (band(request.camera, host::pixel_ray(request, x, y), &t, &c)) {
                            ++kept;
                            ASSERT_EQ(std::memcmp(&r.color[i * 4], &r.scene_color[i * 4], 4 * sizeof(float)), 0)
                                << distance << " m, reversed " << reversed << ", pattern " << pattern << ": pixel "
                                << x << "," << y << " is not the host's";
                        } else {
                            sky += r.color[i * 4 + 2] > 0.0f ? 1 : 0;
                        }
                    }
                EXPECT_GT(kept, size_t(64 * 2)) << "rows of terrain";
                EXPECT_GT(sky, size_t(64 * 20)) << "the sky above it";
            }
        }
    }
}

TEST_F(Scene, HostsThatCompositeThemselvesGetTheCloudAlone) {
    // csk_vk_scene.composite = 0: frame->color is the cloud over black where there is
    // geometry (here a mountain face in the layer), the sky and clouds elsewhere; the host
    // composites frame->cloud, which is the same as when cloudsky composites.
    host::FrameRequest request = request_with(kMountain);
    request.frames = 3;
    const host::FrameResult composited = render_fresh(request, CSK_TEMPORAL_PATTERN_OFF, 1.5f);
    request.composite_over_scene = false;
    const host::FrameResult own = render_fresh(request, CSK_TEMPORAL_PATTERN_OFF, 1.5f);
    const std::vector<double> hits = wall_distances(request, kMountain);
    size_t geometry = 0, veiled = 0;
    for (size_t i = 0; i < hits.size(); ++i) {
        for (int c = 0; c < 4; ++c) ASSERT_EQ(own.cloud[i * 4 + c], composited.cloud[i * 4 + c]);
        if (hits[i] > 0.0) {
            ++geometry;
            veiled += own.cloud[i * 4 + 3] > 0.05f;
            for (int c = 0; c < 3; ++c) ASSERT_EQ(own.color[i * 4 + c], own.cloud[i * 4 + c]) << "cloud over black";
        } else {
            for (int c = 0; c < 3; ++c) ASSERT_EQ(own.color[i * 4 + c], composited.color[i * 4 + c]) << "sky alike";
        }
    }
    EXPECT_GT(geometry, 1000u);
    EXPECT_GT(veiled, 100u);
}

TEST_F(Scene, DepthFormatsAndZConventionsAgree) {
    // The wall through every depth format lavapipe samples, standard and reversed Z: the host
    // colour stays untouched on it, and the clouds around it are the same.
    host::FrameRequest request = request_with(kMountain);
    request.frames = 3;
    request.cloud_output = true;
    const host::FrameResult standard = render_fresh(request, CSK_TEMPORAL_PATTERN_OFF, 1.5f);
    request.reversed_z = true;
    const host::FrameResult reversed = render_fresh(request, CSK_TEMPORAL_PATTERN_OFF, 1.5f);
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < standard.color.size(); ++i) {
        const double d = double(standard.color[i]) - double(reversed.color[i]);
        num += d * d;
        den += double(standard.color[i]) * double(standard.color[i]);
    }
    // Standard Z in D32 resolves 3 km to about a metre, which moves the end of the march by
    // as much: not quite bit-identical.
    std::printf("mountain, standard vs reversed Z (D32): relative RMSE %.2e\n", std::sqrt(num / den));
    EXPECT_LT(std::sqrt(num / den), 5e-3);

    for (VkFormat format : {VK_FORMAT_D16_UNORM, VK_FORMAT_D32_SFLOAT, VK_FORMAT_X8_D24_UNORM_PACK32,
                            VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_D32_SFLOAT_S8_UINT}) {
        VkFormatProperties props{};
        vkGetPhysicalDeviceFormatProperties(gpu::vulkan().physical_device(), format, &props);
        if (!(props.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT)) {
            std::printf("depth format %d: not sampled by this device, refused (tested in RenderErrors)\n", int(format));
            continue;
        }
        host::FrameRequest wall = request_with(kNearWall);
        wall.scene_depth_format = format;
        const host::FrameResult r = render(wall, CSK_PRESET_HIGH, CSK_TEMPORAL_PATTERN_SIXTEENTH);
        const std::vector<double> hits = wall_distances(wall, kNearWall);
        size_t unchanged = 0, on_wall = 0;
        for (size_t i = 0; i < size_t(kWidth) * kHeight; ++i) {
            if (!(hits[i] > 0.0)) continue;
            ++on_wall;
            if (std::memcmp(&r.color[i * 4], &r.scene_color[i * 4], 4 * sizeof(float)) == 0) ++unchanged;
        }
        EXPECT_GT(on_wall, 0u);
        EXPECT_EQ(unchanged, on_wall) << "depth format " << format;
    }
}

TEST_F(Scene, APeakInsideTheLayerIsVeiledByTheCloudInFront) {
    for (csk_temporal_pattern pattern : {CSK_TEMPORAL_PATTERN_OFF, CSK_TEMPORAL_PATTERN_SIXTEENTH}) {
        host::FrameRequest request = request_with(kMountain);
        request.frames = 8;
        const host::FrameResult r = render(request, CSK_PRESET_HIGH, pattern, 1.5f);
        const std::vector<double> hits = wall_distances(request, kMountain);
        size_t in_layer = 0, veiled = 0, below = 0;
        double worst = 0.0;
        for (uint32_t y = 0; y < kHeight; ++y) {
            for (uint32_t x = 0; x < kWidth; ++x) {
                const size_t i = size_t(y) * kWidth + x;
                if (!(hits[i] > 0.0)) continue;
                const auto dir = host::pixel_ray(request, x, y);
                const double altitude = request.camera[1] + hits[i] * dir[1];
                const float a = r.cloud[i * 4 + 3];
                // The composite is exactly scene * transmittance + cloud.
                for (int c = 0; c < 3; ++c) {
                    const double expected = r.scene_color[i * 4 + c] * (1.0 - a) + r.cloud[i * 4 + c];
                    worst = std::max(worst, std::fabs(expected - r.color[i * 4 + c]));
                }
                if (altitude > 1600.0) {
                    ++in_layer;
                    if (a > 0.05f) ++veiled;
                } else if (altitude < 1400.0) {
                    ++below;
                    EXPECT_EQ(a, 0.0f) << "below the layer, nothing in front";
                }
            }
        }
        std::printf("pattern %d: mountain pixels in the layer %zu, veiled %zu; below it %zu; composite error %.2e\n",
                    int(pattern), in_layer, veiled, below, worst);
        EXPECT_GT(in_layer, size_t(100));
        EXPECT_GT(veiled, in_layer / 20) << "cloud in front of the peak veils it";
        EXPECT_LT(veiled, in_layer) << "and not all of it";
        EXPECT_LT(worst, 1e-4);
    }
}

TEST_F(Scene, AerialPerspectiveHazesDistantGeometry) {
    // The same walls with the haze on and off: farther geometry takes more of the haze, the
    // pixels without geometry are the sky either way.
    double change[2] = {0.0, 0.0};
    size_t count[2] = {0, 0};
    const Wall* walls[2] = {&kNearWall, &kMountain};
    for (int w = 0; w < 2; ++w) {
        host::FrameRequest request = request_with(*walls[w]);
        aerial_ = CSK_TOGGLE_OFF;
        const host::FrameResult clear = render_fresh(request, CSK_TEMPORAL_PATTERN_OFF, 1e-6f);
        aerial_ = CSK_TOGGLE_ON;
        const host::FrameResult hazy = render_fresh(request, CSK_TEMPORAL_PATTERN_OFF, 1e-6f);
        const std::vector<double> on_wall = wall_distances(request, *walls[w]);
        for (size_t i = 0; i < on_wall.size(); ++i) {
            if (on_wall[i] <= 0.0) continue;
            for (int c = 0; c < 3; ++c) {
                ASSERT_TRUE(std::isfinite(hazy.color[i * 4 + size_t(c)]));
                change[w] += std::fabs(hazy.color[i * 4 + size_t(c)] - clear.color[i * 4 + size_t(c)]) /
                             std::max(double(clear.color[i * 4 + size_t(c)]), 1e-3);
            }
            ++count[w];
        }
        ASSERT_GT(count[w], 0u);
        change[w] /= double(3 * count[w]);
    }
    std::printf("aerial perspective: geometry 600 m away changes by %.2f%%, 3 km away by %.2f%% (mean relative)\n",
                100 * change[0], 100 * change[1]);
    EXPECT_GT(change[0], 0.0) << "the haze touches the near wall too";
    EXPECT_GT(change[1], 2.0 * change[0]) << "farther geometry is hazier";
    aerial_ = CSK_TOGGLE_OFF;
}

TEST_F(Scene, OccludedPixelsCostLittle) {
    // A wall 300 m ahead covering all but the top of the view, against open sky.
    const Wall big{-300.0, -5000.0, 5000.0, 0.0, 520.0, {0.3f, 0.3f, 0.3f, 1.0f}};
    host::FrameRequest request = request_with(big);
    request.frames = 12;
    request.read_back = true;
    double covered_ms = 0.0, open_ms = 0.0, covered_fraction = 0.0;
    for (csk_temporal_pattern pattern : {CSK_TEMPORAL_PATTERN_OFF, CSK_TEMPORAL_PATTERN_SIXTEENTH}) {
        const host::FrameResult covered = render(request, CSK_PRESET_HIGH, pattern);
        host::FrameRequest open = request;
        open.scene = nullptr;
        const host::FrameResult sky = render(open, CSK_PRESET_HIGH, pattern);
        size_t n = 0;
        for (double d : wall_distances(request, big)) n += d > 0.0;
        covered_fraction = double(n) / double(covered.depth.size());
        auto fastest = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
        // The march (the pass the geometry spares), its fastest frame: the temporal pass still
        // visits every pixel, and on lavapipe a pass's time is its work plus whatever else the
        // loaded CPU ran meanwhile (under `ctest -j 2` the median of 6 frames of pattern 3's
        // 1 ms march once read 4.9 ms against the open sky's 8.8; alone 1.1 against 6.3).
        covered_ms = fastest(covered.passes.at("clouds").gpu_ms);
        open_ms = fastest(sky.passes.at("clouds").gpu_ms);
        std::printf("pattern %d, %ux%u: geometry over %.0f%% of the view: march %.2f ms (frame %.2f), open sky "
                    "march %.2f ms (frame %.2f); fastest of %zu frames, GPU timestamps\n",
                    int(pattern), kWidth, kHeight, 100.0 * covered_fraction, covered_ms, fastest(covered.frame_gpu_ms),
                    open_ms, fastest(sky.frame_gpu_ms), covered.frame_gpu_ms.size());
        EXPECT_GT(covered_fraction, 0.75);
        EXPECT_LT(covered_ms, 0.5 * open_ms);
    }
}

TEST_F(Scene, FlyingPastAMountainEdgeLeavesNoHalo) {
    // The mountain's left half (x < 0), 3 km ahead, rising into the layer; 30 frames at
    // 100 m/s to the right. The cloud error in a band of 3 pixels either side of its
    // silhouette (at the final pose), against the reference there: a halo of sky colour
    // round the mountain, or cloud smeared onto it, would show here.
    Wall edge = kMountain;
    edge.x1 = 0.0;
    host::FrameRequest request = request_with(edge);
    request.frames = 30;
    request.velocity = {100.0, 0.0, 0.0};
    request.pose.yaw_deg = 5.0;
    host::FrameRequest final_pose = request;
    const double t = double(request.frames - 1) / request.fps;
    final_pose.camera[0] += request.velocity[0] * t;
    final_pose.time_s += t;
    final_pose.velocity = {0.0, 0.0, 0.0};
    final_pose.frames = 1;
    const host::FrameResult reference = render(final_pose, CSK_PRESET_REFERENCE, CSK_TEMPORAL_PATTERN_DEFAULT, 1.5f);
    const std::vector<double> hits = wall_distances(final_pose, edge);
    std::vector<bool> band(hits.size(), false), away(hits.size(), false);
    size_t band_pixels = 0;
    for (uint32_t y = 0; y < kHeight; ++y)
        for (uint32_t x = 0; x < kWidth; ++x) {
            bool near_edge = false;
            for (int dx = -3; dx <= 3 && !near_edge; ++dx) {
                const int xx = std::clamp(int(x) + dx, 0, int(kWidth) - 1);
                near_edge = (hits[size_t(y) * kWidth + size_t(xx)] > 0.0) != (hits[size_t(y) * kWidth + x] > 0.0);
            }
            band[size_t(y) * kWidth + x] = near_edge;
            away[size_t(y) * kWidth + x] = !near_edge;
            band_pixels += near_edge;
        }
    auto masked_error = [&](const host::FrameResult& r, const std::vector<bool>& mask) {
        double num = 0.0, den = 0.0;
        for (size_t i = 0; i < mask.size(); ++i) {
            if (!mask[i]) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = double(r.cloud[i * 4 + c]) - double(reference.cloud[i * 4 + c]);
                num += d * d;
                den += double(reference.cloud[i * 4 + c]) * double(reference.cloud[i * 4 + c]);
            }
        }
        return std::sqrt(num / std::max(den, 1e-30));
    };
    const host::FrameResult temporal = render(request, CSK_PRESET_HIGH, CSK_TEMPORAL_PATTERN_SIXTEENTH, 1.5f);
    const host::FrameResult every_pixel = render(request, CSK_PRESET_HIGH, CSK_TEMPORAL_PATTERN_OFF, 1.5f);
    const double band_temporal = masked_error(temporal, band), band_full = masked_error(every_pixel, band);
    const double away_temporal = masked_error(temporal, away), away_full = masked_error(every_pixel, away);
    // CSK_TEST_DUMP_DIR=dir writes the three cloud images and the band (R: 1 where the test
    // measures, G: the wall's distance, B: the depth the frame saw) as PFM (alpha dropped), to
    // see where the error lies.
    if (const char* dir = std::getenv("CSK_TEST_DUMP_DIR")) {
        std::vector<float> band_image(band.size() * 4, 0.0f); // R: the band, G: the wall's distance (-1: none)
        for (size_t i = 0; i < band.size(); ++i) {
            band_image[i * 4] = band[i] ? 1.0f : 0.0f;
            band_image[i * 4 + 1] = float(hits[i]);
            band_image[i * 4 + 2] = temporal.depth.size() == band.size() ? std::min(temporal.depth[i], 1e30f) : 0.0f;
        }
        for (const auto& [name, pixels] :
             {std::pair<const char*, const std::vector<float>*>{"halo_temporal", &temporal.cloud},
              {"halo_every_pixel", &every_pixel.cloud}, {"halo_reference", &reference.cloud},
              {"halo_band", &band_image}})
            write_pfm(std::string(dir) + "/" + name + ".pfm", *pixels);
    }
    std::printf("flight past a silhouette, %zu band pixels: cloud error in the band: 1/16 temporal %.2f%%, every "
                "pixel %.2f%%; away from the band: 1/16 temporal %.2f%%, every pixel %.2f%%\n",
                band_pixels, 100 * band_temporal, 100 * band_full, 100 * away_temporal, 100 * away_full);
    EXPECT_GT(band_pixels, size_t(200));
    // Measured on lavapipe (2026-12-24): 7.97% in the band against 3.63% marching every pixel
    // and 5.82% away from it; 8.74% while the history was read through the Catmull-Rom filter
    // across the silhouette (H100 and H200, then: 8.84% against 3.46%, failing; H100 now 7.92%).
    // What is left lies mostly in the first column of sky beside the edge (three quarters of the
    // band's error), where small clouds stand against open sky (docs/benchmarks.md, 0.5.3).
    EXPECT_LT(band_temporal, 2.5 * band_full) << "the reconstruction adds little error at the silhouette";
    EXPECT_LT(band_temporal, 2.5 * away_temporal) << "no worse at the silhouette than elsewhere, by much";
}

} // namespace
