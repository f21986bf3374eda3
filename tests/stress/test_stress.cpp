// Numerical stress matrix (CTest label `stress`): extreme views, suns, media and sizes.
// Every output must be finite and non-negative, and the cloud radiance within what the sun
// and the ambient light can supply. Adding a case is one line in kCases.
#include "../gpu/gpu_environment.h"
#include "../common/radiance_bound.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

struct Case {
    const char* name;
    std::array<double, 3> camera;
    double yaw, pitch;
    double sun_azimuth, sun_elevation;
    std::vector<std::pair<const char*, double>> settings; // fields set on top of `high`
    uint32_t width = 24, height = 14;
    double time_s = 0.0;
};

const double kLayerBottom = 1500.0, kLayerTop = 4000.0;

const std::vector<Case> kCases = {
    {"straight up", {0, 300, 0}, 0, 90, 35, 25, {}},
    {"straight down from above", {0, 6000, 0}, 0, -90, 35, 25, {}},
    {"straight down from below", {0, 300, 0}, 0, -90, 35, 25, {}},
    {"grazing the layer top", {0, kLayerTop, 0}, 20, 0, 35, 25, {}},
    {"grazing the layer bottom", {0, kLayerBottom, 0}, 20, 0, 35, 25, {}},
    {"just above the top, grazing", {0, kLayerTop + 0.01, 0}, 20, -0.001, 35, 25, {}},
    {"inside the layer", {13376, 2200, 49216}, 60, 5, 35, 25, {}},
    {"far above (50 km)", {0, 50000, 0}, 0, -30, 35, 25, {}},
    {"1e8 m up", {0, 1e8, 0}, 0, -89, 35, 25, {}},
    {"1e8 m out horizontally", {1e8, 350, -1e8}, 0, 10, 35, 25, {}},
    {"1e13 m out horizontally", {1e13, 2500, 1e13}, 0, 5, 35, 25, {}},
    {"sun at the zenith", {0, 350, 0}, 0, 20, 0, 90, {}},
    {"sun at the horizon", {0, 350, 0}, 0, 10, 0, 0, {}},
    {"sun below the horizon", {0, 350, 0}, 0, 10, 0, -10, {}},
    {"sun at the nadir", {0, 6000, 0}, 0, -20, 0, -90, {}},
    {"least absorption", {0, 350, 0}, 0, 15, 35, 25, {{"absorption", 1e-9}}},
    {"tiny absorption", {0, 350, 0}, 0, 15, 35, 25, {{"absorption", 1e-6}}},
    {"absorption 1e4", {13376, 2200, 49216}, 60, 5, 35, 25, {{"absorption", 1e4}}},
    {"absorption 1e4, paper integrator", {0, 350, 0}, 0, 15, 35, 25, {{"absorption", 1e4}, {"integrator", CSK_INTEGRATOR_PAPER}}},
    {"coverage 0", {0, 350, 0}, 0, 15, 35, 25, {{"coverage", 0.0}}},
    {"coverage 1", {0, 350, 0}, 0, 15, 35, 25, {{"coverage", 1.0}}},
    {"coverage 4", {0, 350, 0}, 0, 15, 35, 25, {{"coverage", 4.0}}},
    {"phase g +0.999", {0, 350, 0}, 35, 20, 35, 25, {{"phase_g", 0.999}}},
    {"phase g -0.999", {0, 350, 0}, 215, 20, 35, 25, {{"phase_g", -0.999}}},
    {"layer 1 m thick", {0, 350, 0}, 0, 15, 35, 25, {{"layer_bottom_m", 2000.0}, {"layer_top_m", 2001.0}}},
    {"layer 1 m thick, camera inside", {0, 2000.5, 0}, 0, 0, 35, 25, {{"layer_bottom_m", 2000.0}, {"layer_top_m", 2001.0}}},
    {"layer at the ground", {0, 100, 0}, 0, 0, 35, 25, {{"layer_bottom_m", 0.0}, {"layer_top_m", 500.0}}},
    {"huge time with fast wind", {0, 350, 0}, 0, 15, 35, 25, {{"wind_speed_mps", 1000.0}}, 24, 14, 1e7},
    {"flat planet", {0, 350, 0}, 0, 2, 35, 25, {{"planet_radius_m", 1e12}}},
    {"tiny planet", {0, 350, 0}, 0, -5, 35, 25, {{"planet_radius_m", 1e4}}},
    {"camera below the ground", {0, -500, 0}, 0, 10, 35, 25, {}},
    {"ambient 0, sun 0 (black)", {0, 350, 0}, 0, 15, 35, 25, {{"ambient", 0.0}, {"sun_intensity", 0.0}}},
    {"extreme sun and ambient", {0, 350, 0}, 0, 15, 35, 25, {{"ambient", 1e4}, {"sun_intensity", 1e5}}},
    {"8 octaves, no attenuation, no extinction", {0, 350, 0}, 0, 15, 35, 25,
     {{"scattering_octaves", 8}, {"octave_attenuation", 1.0}, {"octave_extinction", 0.001}}},
    {"8 octaves, eccentricity 0.001, g 0.999", {0, 350, 0}, 35, 20, 35, 25,
     {{"scattering_octaves", 8}, {"octave_eccentricity", 0.001}, {"phase_g", 0.999}}},
    {"one octave (single scattering)", {0, 350, 0}, 0, 15, 35, 25, {{"scattering_octaves", 1}}},
    {"paper ambient", {0, 350, 0}, 0, 15, 35, 25, {{"ambient_model", CSK_AMBIENT_MODEL_PAPER}}},
    {"sky ambient at sunset", {0, 350, 0}, 0, 5, 0, 1, {{"ambient_model", CSK_AMBIENT_MODEL_SKY}}},
    {"sky ambient at night", {0, 350, 0}, 0, 15, 0, -30, {{"ambient_model", CSK_AMBIENT_MODEL_SKY}}},
    {"sky ambient 1e4, ground albedo 1", {0, 350, 0}, 0, 15, 35, 60, {{"ambient", 1e4}, {"ground_albedo", 1.0}}},
    {"tiny steps", {0, 350, 0}, 0, 30, 35, 25, {{"short_step_m", 0.1}, {"long_step_m", 0.1}, {"max_steps", 200}}},
    {"huge steps", {0, 350, 0}, 0, 15, 35, 25, {{"short_step_m", 1e4}, {"long_step_m", 1e5}}},
    {"one light step, one step per ray", {0, 350, 0}, 0, 15, 35, 25, {{"light_steps", 1}, {"max_steps", 1}}},
    {"far field from 100 m, grazing", {0, kLayerTop, 0}, 20, 0, 35, 25, {{"far_step_distance_m", 100.0}}},
    {"far field from 100 m, 1e8 m out", {1e8, 350, -1e8}, 0, 3, 35, 25, {{"far_step_distance_m", 100.0}}},
    {"4 parts a ray, grazing the layer top", {0, kLayerTop, 0}, 20, 0, 35, 25, {{"march_segments", 4}}},
    {"4 parts a ray, inside the layer", {13376, 2200, 49216}, 60, 5, 35, 25, {{"march_segments", 4}}},
    {"4 parts a ray, absorption 1e4", {13376, 2200, 49216}, 60, 5, 35, 25,
     {{"march_segments", 4}, {"absorption", 1e4}}},
    {"4 parts a ray, one step each, far field", {0, 350, 0}, 0, 3, 35, 25,
     {{"march_segments", 4}, {"max_steps", 1}, {"far_step_distance_m", 100.0}}},
    {"three layers and cirrus, between the decks", {0, 3000, 0}, 30, 5, 35, 25,
     {{"layer_bottom_m", 500.0}, {"layer_top_m", 1500.0}, {"layer2_bottom_m", 4000.0}, {"layer2_top_m", 5000.0},
      {"layer2_coverage", 2.0}, {"layer2_type", 0.5}, {"layer3_bottom_m", 6000.0}, {"layer3_top_m", 6001.0},
      {"layer3_coverage", 4.0}, {"cirrus_coverage", 1.0}, {"cirrus_altitude_m", 9000.0}}},
    {"four layers touching, grazing", {0, 2000, 0}, 20, 0, 35, 25,
     {{"layer_bottom_m", 1000.0}, {"layer_top_m", 2000.0}, {"layer2_bottom_m", 2000.0}, {"layer2_top_m", 3000.0},
      {"layer2_coverage", 1.0}, {"layer3_bottom_m", 3000.0}, {"layer3_top_m", 4000.0}, {"layer3_coverage", 1.0},
      {"layer4_bottom_m", 4000.0}, {"layer4_top_m", 100000.0}, {"layer4_coverage", 1.0}}},
    {"cirrus at the ground, camera above, sun behind", {0, 500, 0}, 215, -20, 35, 5,
     {{"coverage", 0.0}, {"cirrus_coverage", 1.0}, {"cirrus_altitude_m", 1.0}}},
    {"1x1 pixel", {0, 350, 0}, 0, 15, 35, 25, {}, 1, 1},
    {"4096 wide", {0, 350, 0}, 0, 15, 35, 25, {}, 4096, 2},
    {"2 tall, 1 wide", {0, 350, 0}, 0, 15, 35, 25, {}, 1, 2},
};

// `base` with the case's fields set on top, and the case's frame.
csk_settings settings_of(const Case& c, csk_settings base) {
    for (const auto& [field, value] : c.settings) {
        uint32_t index = 0;
        EXPECT_EQ(csk_param_find(field, &index), CSK_SUCCESS) << field;
        EXPECT_EQ(csk_param_set(&base, index, value), CSK_SUCCESS) << field;
    }
    return base;
}
host::FrameRequest request_of(const Case& c) {
    host::FrameRequest request = gpu::small_request(c.width, c.height);
    request.camera = c.camera;
    request.pose.yaw_deg = c.yaw;
    request.pose.pitch_deg = c.pitch;
    request.sun_azimuth_deg = c.sun_azimuth;
    request.sun_elevation_deg = c.sun_elevation;
    request.time_s = c.time_s;
    return request;
}

TEST(Stress, Matrix) {
    auto& session = gpu::shared_session();
    for (const Case& c : kCases) {
        SCOPED_TRACE(c.name);
        gpu::ValidationCheck validation;
        gpu::SettingsGuard guard(session);
        csk_settings high{};
        csk_settings_default(CSK_PRESET_HIGH, &high);
        const csk_settings given = settings_of(c, high);
        ASSERT_EQ(csk_set_settings(session.context(), &given), CSK_SUCCESS);
        csk_settings s{}; // effective: what the bound is computed from
        ASSERT_EQ(csk_settings_validate(&given, &s, nullptr), CSK_SUCCESS);
        const host::FrameRequest request = request_of(c);
        host::FrameResult r;
        std::string error;
        ASSERT_EQ(session.render(request, &r, &error), CSK_SUCCESS) << error;

        size_t bad_values = 0, over_bound = 0;
        double worst_ratio = 0.0;
        const double bound_per_opacity = test::radiance_bound_per_opacity(
            s, std::sin(c.sun_elevation * M_PI / 180.0), 0.5 * (s.layer_bottom_m + s.layer_top_m), c.camera[1]);
        for (size_t i = 0; i < size_t(c.width) * c.height; ++i) {
            for (int k = 0; k < 4; ++k) {
                const float v = r.color[i * 4 + k], w = r.cloud[i * 4 + k];
                if (!std::isfinite(v) || !std::isfinite(w) || v < 0.0f || w < 0.0f) ++bad_values;
            }
            const double opacity = r.cloud[i * 4 + 3];
            if (opacity > 1.0) ++bad_values;
            // The phase function's peak (cos theta = 1) bounds every pixel's angle.
            const double bound = bound_per_opacity * opacity * (1.0 + 1e-3) + 1e-6;
            for (int k = 0; k < 3; ++k) {
                if (r.cloud[i * 4 + k] > bound) ++over_bound;
                if (bound > 0) worst_ratio = std::max(worst_ratio, r.cloud[i * 4 + k] / bound);
            }
        }
        EXPECT_EQ(bad_values, 0u) << "NaN, infinite, negative or opacity above 1";
        EXPECT_EQ(over_bound, 0u) << "cloud radiance above what the sun and ambient supply (worst ratio "
                                  << worst_ratio << ")";
    }
    std::printf("stress matrix: %zu cases\n", kCases.size());
}

// The cloud shadow map through the matrix's numerically hardest cases (and a sun below the
// map's lowest line elevation): every texel finite and in its range (R, G, B >= 0, A = e^-B in
// 0..1), the frame's output finite and non-negative.
TEST(Stress, CloudShadowMatrix) {
    const std::vector<std::string> names = {
        "straight down from above", "grazing the layer top", "inside the layer", "1e8 m up",
        "1e8 m out horizontally", "1e13 m out horizontally", "sun at the zenith", "sun at the horizon",
        "sun below the horizon", "absorption 1e4", "coverage 4", "layer 1 m thick", "layer at the ground",
        "huge time with fast wind", "flat planet", "tiny planet", "camera below the ground"};
    std::vector<Case> cases;
    for (const Case& c : kCases)
        for (const std::string& n : names)
            if (n == c.name) cases.push_back(c);
    ASSERT_EQ(cases.size(), names.size());
    Case grazing_sun = cases.front();
    grazing_sun.name = "sun 0.3 degrees up (below the map's lowest line)";
    grazing_sun.sun_elevation = 0.3;
    cases.push_back(grazing_sun);

    gpu::ValidationCheck validation;
    host::CloudSession session(gpu::vulkan());
    csk_vk_cloud_shadow_create_info shadow_info{};
    shadow_info.type = CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW_CREATE_INFO;
    shadow_info.resolution = 32;
    session.enable_cloud_shadow(shadow_info);
    csk_settings base{};
    csk_settings_default(CSK_PRESET_HIGH, &base);
    std::string error;
    ASSERT_EQ(session.init(base, 2, &error), CSK_SUCCESS) << error;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const csk_settings given = settings_of(c, base);
        ASSERT_EQ(csk_set_settings(session.context(), &given), CSK_SUCCESS);
        const host::FrameRequest request = request_of(c);
        host::FrameResult r;
        ASSERT_EQ(session.render(request, &r, &error), CSK_SUCCESS) << error;
        csk_vk_cloud_shadow shadow{};
        std::vector<float> texels;
        ASSERT_TRUE(session.read_cloud_shadow(request.camera, &shadow, &texels, &error)) << error;
        size_t bad_texels = 0, bad_pixels = 0;
        for (size_t i = 0; i < texels.size(); i += 4) {
            const float* t = &texels[i];
            bool ok = true;
            for (int k = 0; k < 4; ++k) ok = ok && std::isfinite(t[k]) && t[k] >= 0.0f;
            ok = ok && t[3] <= 1.0f && std::abs(t[3] - std::exp(-t[2])) <= 2e-3f + 2e-3f * t[3];
            bad_texels += !ok;
        }
        for (float v : r.color) bad_pixels += !std::isfinite(v) || v < 0.0f;
        EXPECT_EQ(bad_texels, 0u) << "shadow texels out of range";
        EXPECT_EQ(bad_pixels, 0u) << "NaN, infinite or negative output";
        for (uint32_t k = 0; k < shadow.cascade_count; ++k)
            for (float m : shadow.shadow_from_camera[k]) EXPECT_TRUE(std::isfinite(m)) << "cascade " << k;
    }
    std::printf("cloud shadow stress: %zu cases\n", cases.size());
}

// Host misuse that must be refused, not crash: view sizes, and sizes vs images.
TEST(Stress, ExtremeViewSizesAreRefusedOrRendered) {
    gpu::ValidationCheck validation;
    auto* ctx = gpu::shared_session().context();
    for (uint32_t w : {0u, 16385u, 0xFFFFFFFFu}) {
        csk_view_create_info info{};
        info.width = w;
        info.height = 1;
        csk_view* view = nullptr;
        EXPECT_EQ(csk_view_create(ctx, &info, &view), CSK_ERROR_SIZE_MISMATCH) << w;
        EXPECT_EQ(view, nullptr);
    }
    csk_view_create_info info{};
    info.width = 16384;
    info.height = 1;
    csk_view* view = nullptr;
    EXPECT_EQ(csk_view_create(ctx, &info, &view), CSK_SUCCESS);
    csk_view_destroy(view);
}

} // namespace
