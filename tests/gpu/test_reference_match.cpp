// The GPU `reference` preset against the CPU reference renderer, over the views the
// accuracy issue names: below, inside and above the layer, toward and away from the sun,
// the horizon. lavapipe, validation on.
//
// lavapipe note: llvmpipe caps the loop iterations of one shader invocation (view steps
// and light steps together) at 65535. The reference preset's 10 m steps with 48 light
// samples exceed that only on rays that run for ~100 km through cloud inside the layer,
// so the in-layer views look up and down through a cloud rather than along the layer.
#include "gpu_environment.h"

#include <cloudsky/cloudsky_reference.h>
#include <cloudsky/cloudsky_vulkan.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>

namespace {

struct View {
    const char* name;
    std::array<double, 3> camera;
    double yaw, pitch;
};

// A point under a cumulus field of the default weather map (seed 0).
constexpr double kCloudX = 13376.0, kCloudZ = 49216.0;

const View kViews[] = {
    {"below, toward the sun", {0.0, 350.0, 0.0}, 35.0, 15.0},
    {"below, away from the sun", {0.0, 350.0, 0.0}, 215.0, 12.0},
    {"below, looking up", {0.0, 350.0, 0.0}, 0.0, 20.0},
    {"inside, looking up", {kCloudX, 2200.0, kCloudZ}, 60.0, 40.0},
    {"inside, looking down", {kCloudX, 2200.0, kCloudZ}, 60.0, -40.0},
    {"above, looking down", {0.0, 6000.0, 0.0}, 0.0, -25.0},
    {"horizon", {0.0, 1000.0, 0.0}, 90.0, 0.0},
};

struct Errors {
    double rel_rmse = 0.0, cloud_rel_rmse = 0.0, opacity_max = 0.0, opacity_mean = 0.0;
};

Errors compare(const std::vector<float>& color, const std::vector<float>& cloud, const std::vector<float>& ref_color,
               const std::vector<float>& ref_cloud) {
    Errors e;
    double num = 0, den = 0, cnum = 0, cden = 0;
    const size_t pixels = color.size() / 4;
    for (size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 3; ++c) {
            num += std::pow(double(color[i * 4 + c]) - ref_color[i * 4 + c], 2.0);
            den += std::pow(double(ref_color[i * 4 + c]), 2.0);
            cnum += std::pow(double(cloud[i * 4 + c]) - ref_cloud[i * 4 + c], 2.0);
            cden += std::pow(double(ref_cloud[i * 4 + c]), 2.0);
        }
        const double da = std::fabs(double(cloud[i * 4 + 3]) - ref_cloud[i * 4 + 3]);
        e.opacity_max = std::max(e.opacity_max, da);
        e.opacity_mean += da / double(pixels);
    }
    e.rel_rmse = std::sqrt(num / den);
    e.cloud_rel_rmse = cden > 0.0 ? std::sqrt(cnum / cden) : 0.0;
    return e;
}

// Renders `request` with the session's settings on the GPU and with `settings` on the CPU
// (`options`: the reference's, or NULL) and compares the two; `mean_opacity` gets the CPU
// image's mean cloud opacity when given.
Errors gpu_against_cpu(host::CloudSession& session, const csk_settings& settings, const host::FrameRequest& request,
                       const csk_reference_options* options = nullptr, double* mean_opacity = nullptr) {
    std::string error;
    host::FrameResult gpu_result;
    EXPECT_EQ(session.render(request, &gpu_result, &error), CSK_SUCCESS) << error;
    std::array<double, 3> camera{};
    const csk_frame frame = host::describe_frame(request, 0, &camera);
    std::vector<float> color(gpu_result.color.size()), cloud(gpu_result.cloud.size());
    EXPECT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, options, color.data(),
                                   cloud.data()),
              CSK_SUCCESS)
        << csk_reference_last_error();
    if (mean_opacity) {
        *mean_opacity = 0.0;
        for (size_t i = 3; i < cloud.size(); i += 4) *mean_opacity += cloud[i] / double(cloud.size() / 4);
    }
    return compare(gpu_result.color, gpu_result.cloud, color, cloud);
}

TEST(ReferenceMatch, GpuReferencePresetMatchesTheCpuReference) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_REFERENCE, &settings);
    host::CloudSession session(gpu::vulkan());
    std::string error;
    ASSERT_EQ(session.init(settings, 1, &error), CSK_SUCCESS) << error;

    for (const View& view : kViews) {
        auto request = gpu::small_request(80, 45);
        request.camera = view.camera;
        request.pose.yaw_deg = view.yaw;
        request.pose.pitch_deg = view.pitch;
        const Errors e = gpu_against_cpu(session, settings, request);
        std::printf("%-26s rel_rmse %.4f  cloud rel_rmse %.4f  opacity max %.4f mean %.5f\n", view.name, e.rel_rmse,
                    e.cloud_rel_rmse, e.opacity_max, e.opacity_mean);
        // The accuracy issue's bounds: 1% relative RMSE of linear radiance, 0.01 opacity.
        // Measured on lavapipe: at most 0.04% and 0.0016 (docs/validation.md). Without
        // exact_filtering the horizon view exceeds 0.01 (0.015 on lavapipe).
        EXPECT_LT(e.rel_rmse, 0.01) << view.name;
        EXPECT_LT(e.cloud_rel_rmse, 0.01) << view.name;
        EXPECT_LT(e.opacity_mean, 0.0002) << view.name;
        EXPECT_LT(e.opacity_max, 0.01) << view.name;
    }
}

// The host's weather (a 1024² map with drift) on both sides: the GPU's uploaded map against
// the CPU reference given the same texels (csk_reference_weather).
TEST(ReferenceMatch, HostWeatherMatchesOnGpuAndCpu) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_REFERENCE, &settings);
    settings.wind_speed_mps = 15.0f;
    host::CloudSession session(gpu::vulkan());
    std::string error;
    csk_vk_weather_map_create_info map_info{};
    map_info.type = CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO;
    map_info.map_size = 1024;
    ASSERT_EQ(session.init(settings, 1, &error, [&](csk_vk_context_create_info& info) { info.next = &map_info; }),
              CSK_SUCCESS)
        << error;
    // Bands of coverage and type with empty gaps (the CPU's empty-cell skipping is exercised).
    const uint32_t n = 1024;
    std::vector<uint8_t> texels(size_t(n) * n * 4);
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            uint8_t* t = &texels[(size_t(y) * n + x) * 4];
            const double band = 0.5 + 0.5 * std::sin(x * 0.05) * std::cos(y * 0.031);
            t[0] = uint8_t(band > 0.35 ? 90 + 160 * (band - 0.35) : 0);
            t[1] = 0;
            t[2] = uint8_t((x * 3 + y) % 256);
            t[3] = 255;
        }
    csk_weather_update update{};
    update.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
    update.width = update.height = n;
    update.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
    update.texels = texels.data();
    update.data_bytes = texels.size();
    ASSERT_EQ(csk_update_weather(session.context(), &update), CSK_SUCCESS);
    ASSERT_EQ(csk_set_weather_drift(session.context(), 0.8f), CSK_SUCCESS);

    csk_reference_weather host_weather{};
    host_weather.type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
    host_weather.map_size = n;
    host_weather.texels = texels.data();
    host_weather.drift = 0.8f;
    csk_reference_options options{};
    options.next = &host_weather;
    // Steep views with a narrow field: every ray's path through this dense weather stays
    // under lavapipe's loop cap (see the top of this file) at the reference's 10 m steps.
    const View steep[] = {{"below, looking up", {2000.0, 350.0, -3000.0}, 30.0, 65.0},
                          {"above, looking down", {2000.0, 6000.0, -3000.0}, 200.0, -70.0}};
    for (const View& view : steep) {
        auto request = gpu::small_request(64, 36);
        request.camera = view.camera;
        request.pose.yaw_deg = view.yaw;
        request.pose.pitch_deg = view.pitch;
        request.pose.fov_y_deg = 30.0;
        request.time_s = 321.0;
        host::FrameResult gpu_result;
        ASSERT_EQ(session.render(request, &gpu_result, &error), CSK_SUCCESS) << error;
        std::array<double, 3> camera{};
        const csk_frame frame = host::describe_frame(request, 0, &camera);
        std::vector<float> color(gpu_result.color.size()), cloud(gpu_result.cloud.size());
        ASSERT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, &options, color.data(),
                                       cloud.data()),
                  CSK_SUCCESS)
            << csk_reference_last_error();
        const Errors e = compare(gpu_result.color, gpu_result.cloud, color, cloud);
        double opacity = 0.0;
        for (size_t i = 3; i < cloud.size(); i += 4) opacity += cloud[i];
        std::printf("host weather, %-22s rel_rmse %.4f  cloud rel_rmse %.4f  opacity max %.4f (mean opacity %.3f)\n",
                    view.name, e.rel_rmse, e.cloud_rel_rmse, e.opacity_max, opacity / (cloud.size() / 4));
        EXPECT_GT(opacity, 0.0) << view.name;
        EXPECT_LT(e.cloud_rel_rmse, 0.01) << view.name;
        EXPECT_LT(e.opacity_max, 0.01) << view.name;
    }
    // A wrong chain is refused without rendering.
    host_weather.map_size = 1000;
    std::vector<float> c(4), a(4);
    auto request = gpu::small_request(1, 1);
    std::array<double, 3> camera{};
    const csk_frame frame = host::describe_frame(request, 0, &camera);
    EXPECT_EQ(csk_reference_render(&settings, &frame, 1, 1, &options, c.data(), a.data()), CSK_ERROR_OUT_OF_RANGE);
    host_weather.map_size = n;
    host_weather.type = CSK_STRUCTURE_TYPE_FRAME;
    EXPECT_EQ(csk_reference_render(&settings, &frame, 1, 1, &options, c.data(), a.data()), CSK_ERROR_INVALID_ARGUMENT);
}

// The column incidence (0.5.4's default; on trial in 0.5.3, issue 28): the cloud pass's octaves
// beyond the first see the column of cloud above a sample, estimated from the sample's own
// density followed up its type's profile (csk_profile_column), as the CPU reference does by
// default (column_incidence 0: the presets' model); the CPU reference marches the column
// exactly with an exponent given (1). Off is CLOUDSKY_COLUMN_INCIDENCE=off and
// CSK_REFERENCE_COLUMN_INCIDENCE_OFF (lavapipe and H100: 0.368 of the deck's light left on the
// GPU and the CPU, 0.372 with the column marched; four density samples up the column gave
// 0.371, two 0.366, one 0.322). An overcast deck seen from above with the sun
// at 12 degrees, where the octaves without it are 2.3 times too bright against path tracing
// (docs/lighting.md): both sides darken it alike, and the GPU without it still matches the CPU.
TEST(ReferenceMatch, ColumnIncidenceDarkensADeckFromAboveOnGpuAsOnCpu) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_REFERENCE, &settings);
    settings.ambient = 0.0f; // the sun's term alone: the model acts on it
    settings.aerial_perspective = CSK_TOGGLE_OFF;
    const uint32_t n = 512;
    std::vector<uint8_t> texels(size_t(n) * n * 4);
    for (size_t i = 0; i < size_t(n) * n; ++i) {
        texels[i * 4 + 0] = 255; // full coverage
        texels[i * 4 + 2] = 0;   // stratus
        texels[i * 4 + 3] = 255;
    }
    auto request = gpu::small_request(32, 18);
    request.camera = {2000.0, 6000.0, -3000.0};
    request.pose.yaw_deg = 90.0;
    request.pose.pitch_deg = -60.0;
    request.pose.fov_y_deg = 30.0;
    request.sun_azimuth_deg = 90.0;
    request.sun_elevation_deg = 12.0;
    std::array<double, 3> camera{};
    const csk_frame frame = host::describe_frame(request, 0, &camera);
    auto mean_radiance = [](const std::vector<float>& cloud) {
        double sum = 0.0;
        for (size_t i = 0; i < cloud.size(); i += 4) sum += cloud[i] + cloud[i + 1] + cloud[i + 2];
        return sum / double(cloud.size() / 4);
    };
    double gpu[2] = {}, cpu[2] = {}, cpu_marched = 0.0;
    for (int on = 0; on < 2; ++on) {
        if (!on) setenv("CLOUDSKY_COLUMN_INCIDENCE", "off", 1); // on: the library's default
        host::CloudSession session(gpu::vulkan());
        std::string error;
        const csk_result init = session.init(settings, 1, &error);
        unsetenv("CLOUDSKY_COLUMN_INCIDENCE");
        ASSERT_EQ(init, CSK_SUCCESS) << error;
        gpu::upload_weather(session, texels, n);
        host::FrameResult result;
        ASSERT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
        gpu[on] = mean_radiance(result.cloud);

        csk_reference_weather host_weather{};
        host_weather.type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
        host_weather.map_size = n;
        host_weather.texels = texels.data();
        csk_reference_lighting lighting{};
        lighting.type = CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING;
        lighting.next = &host_weather;
        lighting.column_incidence = on ? 0.0f : CSK_REFERENCE_COLUMN_INCIDENCE_OFF; // 0: the presets'
        csk_reference_options options{};
        options.next = &lighting;
        std::vector<float> color(result.color.size()), cloud(result.cloud.size());
        ASSERT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, &options, color.data(),
                                       cloud.data()),
                  CSK_SUCCESS)
            << csk_reference_last_error();
        cpu[on] = mean_radiance(cloud);
        const Errors e = compare(result.color, result.cloud, color, cloud);
        EXPECT_LT(e.cloud_rel_rmse, 0.01) << "the GPU matches the CPU " << (on ? "with" : "without") << " the model";
        if (on) {
            lighting.column_incidence = 1.0f; // the column marched
            ASSERT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, &options, color.data(),
                                           cloud.data()),
                      CSK_SUCCESS)
                << csk_reference_last_error();
            cpu_marched = mean_radiance(cloud);
        }
    }
    std::printf("overcast deck from above, sun at 12 degrees, the sun's term: column incidence takes the GPU from "
                "%.4f to %.4f (%.3f), the CPU reference from %.4f to %.4f (%.3f), %.4f (%.3f) with the column marched\n",
                gpu[0], gpu[1], gpu[1] / gpu[0], cpu[0], cpu[1], cpu[1] / cpu[0], cpu_marched, cpu_marched / cpu[0]);
    ASSERT_GT(gpu[0], 0.0);
    ASSERT_GT(cpu[0], 0.0);
    EXPECT_LT(cpu[1] / cpu[0], 0.8) << "the model darkens a deck's top under a low sun";
    EXPECT_LT(gpu[1] / gpu[0], 0.8);
    EXPECT_NEAR(gpu[1] / cpu_marched, 1.0, 0.1) << "the sample's column estimate follows the column marched";
}

// Three layers and the thin high layer (0.5): a stratocumulus deck under the first layer's
// cumulus, a thin stratus deck above and cirrus at 9000 m, the default weather map (each layer
// at its own offset in it), on both sides, from between the decks looking up and from above
// them all looking down.
TEST(ReferenceMatch, ThreeLayersMatchOnGpuAndCpu) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_REFERENCE, &settings);
    settings.layer_bottom_m = 1500.0f;
    settings.layer_top_m = 3000.0f;
    settings.layer2_bottom_m = 600.0f;
    settings.layer2_top_m = 1200.0f;
    settings.layer2_coverage = 1.3f;
    settings.layer2_type = 0.5f;
    settings.layer3_bottom_m = 6000.0f;
    settings.layer3_top_m = 6400.0f;
    settings.layer3_coverage = 1.5f;
    settings.layer3_type = 0.0f;
    settings.cirrus_coverage = 0.6f; // and the thin high layer at 9000 m
    host::CloudSession session(gpu::vulkan());
    std::string error;
    ASSERT_EQ(session.init(settings, 1, &error), CSK_SUCCESS) << error;
    const View views[] = {{"between decks, looking up", {kCloudX, 1300.0, kCloudZ}, 60.0, 50.0},
                          {"above all, looking down", {0.0, 10000.0, 0.0}, 0.0, -50.0}};
    for (const View& view : views) {
        auto request = gpu::small_request(64, 36);
        request.camera = view.camera;
        request.pose.yaw_deg = view.yaw;
        request.pose.pitch_deg = view.pitch;
        double mean_opacity = 0.0;
        const Errors e = gpu_against_cpu(session, settings, request, nullptr, &mean_opacity);
        std::printf("3 layers, %-26s rel_rmse %.4f  cloud rel_rmse %.4f  opacity max %.4f mean %.5f (mean opacity "
                    "%.3f)\n",
                    view.name, e.rel_rmse, e.cloud_rel_rmse, e.opacity_max, e.opacity_mean, mean_opacity);
        EXPECT_GT(mean_opacity, 0.05) << view.name << ": the view shows cloud";
        EXPECT_LT(e.rel_rmse, 0.01) << view.name;
        EXPECT_LT(e.cloud_rel_rmse, 0.01) << view.name;
        EXPECT_LT(e.opacity_max, 0.01) << view.name;
    }
}

// The three decks of the METAR FEW012 SCT025 BKN080 (bench's high_3_layers) from 300 m toward
// the horizon, where the rays run for tens of kilometres through the decks and every in-cloud
// sample marches the decks above it too. Unbatched, lavapipe's rays there passed its loop cap
// (the top of this file): the rows at the horizon came back with no cloud where the CPU has
// opaque cloud (rel_rmse 0.050, cloud rel_rmse 0.215, opacity max 1.0, mean 0.055). Batched
// (render.cpp's march_loop_iterations_bound) they come to 0.0125, 0.058, 0.42 and 0.008 on
// lavapipe: a few horizon pixels, 30-100 km away, stay less opaque on the GPU than on the CPU.
// That residual is lavapipe's (an NVIDIA H200, 2026-12-25: 0.0008, 0.0007, 0.0005, 0.00007)
// but not its cap (a per-lane count of the loop iterations stayed under 16k with batches of 8,
// and batches of 16 or 48 leave it at 5%); the bounds sit between the two.
TEST(ReferenceMatch, ThreeDecksTowardTheHorizonMatchOnGpuAndCpu) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_REFERENCE, &settings);
    settings.coverage = 3.0f;
    gpu::metar_three_decks(&settings);
    host::CloudSession session(gpu::vulkan());
    std::string error;
    ASSERT_EQ(session.init(settings, 1, &error), CSK_SUCCESS) << error;
    auto request = gpu::small_request(32, 8);
    request.camera = {0.0, 300.0, 0.0};
    request.pose.yaw_deg = 120.0;
    request.pose.pitch_deg = 0.6;
    request.pose.fov_y_deg = 2.7;
    request.sun_azimuth_deg = 200.0;
    request.sun_elevation_deg = 40.0;
    double mean_opacity = 0.0;
    const Errors e = gpu_against_cpu(session, settings, request, nullptr, &mean_opacity);
    std::printf("3 decks toward the horizon: rel_rmse %.4f  cloud rel_rmse %.4f  opacity max %.4f mean %.5f (mean "
                "opacity %.3f)\n",
                e.rel_rmse, e.cloud_rel_rmse, e.opacity_max, e.opacity_mean, mean_opacity);
    EXPECT_GT(mean_opacity, 0.3) << "the view shows the decks";
    EXPECT_LT(e.rel_rmse, 0.02);
    EXPECT_LT(e.cloud_rel_rmse, 0.10);
    EXPECT_LT(e.opacity_max, 0.6) << "no horizon pixel lost its cloud";
    EXPECT_LT(e.opacity_mean, 0.02);
}

// Layers with weather maps of their own (0.5.1): the GPU with a shared map and layers 2 and
// 3 given their own, against the CPU given the same maps (csk_reference_layer_weather).
TEST(ReferenceMatch, LayersWithMapsOfTheirOwnMatchOnGpuAndCpu) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_REFERENCE, &settings);
    settings.layer_bottom_m = 1500.0f;
    settings.layer_top_m = 3000.0f;
    settings.layer2_bottom_m = 600.0f;
    settings.layer2_top_m = 1200.0f;
    settings.layer2_coverage = 1.0f;
    settings.layer2_type = 0.5f;
    settings.layer3_bottom_m = 6000.0f;
    settings.layer3_top_m = 6400.0f;
    settings.layer3_coverage = 1.0f;
    settings.layer3_type = 0.0f;
    host::CloudSession session(gpu::vulkan());
    std::string error;
    csk_vk_layer_weather_create_info maps{};
    maps.type = CSK_STRUCTURE_TYPE_VK_LAYER_WEATHER_CREATE_INFO;
    maps.map_count = 3;
    ASSERT_EQ(session.init(settings, 1, &error, [&](csk_vk_context_create_info& info) { info.next = &maps; }),
              CSK_SUCCESS)
        << error;
    // Three different maps: bands (every layer), stripes along x (layer 2), and for layer 3
    // a map empty but for one square of overcast.
    const uint32_t n = 512;
    std::vector<uint8_t> shared(size_t(n) * n * 4), own2(shared.size()), own3(shared.size(), 0);
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            const size_t i = (size_t(y) * n + x) * 4;
            const double band = 0.5 + 0.5 * std::sin(x * 0.05) * std::cos(y * 0.031);
            shared[i] = uint8_t(band > 0.35 ? 90 + 160 * (band - 0.35) : 0);
            shared[i + 2] = 255;
            own2[i] = uint8_t((x / 16) % 2 ? 220 : 0);
            own2[i + 2] = 128;
            own3[i] = uint8_t(x < 64 && y < 64 ? 255 : 0);
            shared[i + 3] = own2[i + 3] = own3[i + 3] = 255;
        }
    const std::vector<uint8_t>* per_layer[] = {&shared, &own2, &own3};
    for (uint32_t layer = 0; layer <= 3; ++layer) {
        if (layer == 1) continue; // layer 1 keeps the shared map
        csk_weather_layer target{};
        target.type = CSK_STRUCTURE_TYPE_WEATHER_LAYER;
        target.layer = layer;
        csk_weather_update update{};
        update.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
        update.next = layer ? &target : nullptr;
        update.width = update.height = n;
        update.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
        update.texels = per_layer[layer ? layer - 1 : 0]->data();
        update.data_bytes = shared.size();
        ASSERT_EQ(csk_update_weather(session.context(), &update), CSK_SUCCESS) << layer;
        host::FrameResult flush; // a frame carries the update (the ring holds two maps' worth)
        ASSERT_EQ(session.render(gpu::small_request(16, 9), &flush, &error), CSK_SUCCESS) << error;
    }
    csk_reference_layer_weather cpu3{};
    cpu3.type = CSK_STRUCTURE_TYPE_REFERENCE_LAYER_WEATHER;
    cpu3.layer = 3;
    cpu3.texels = own3.data();
    csk_reference_layer_weather cpu2{};
    cpu2.type = CSK_STRUCTURE_TYPE_REFERENCE_LAYER_WEATHER;
    cpu2.next = &cpu3;
    cpu2.layer = 2;
    cpu2.texels = own2.data();
    csk_reference_weather host_weather{};
    host_weather.type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
    host_weather.next = &cpu2;
    host_weather.map_size = n;
    host_weather.texels = shared.data();
    csk_reference_options options{};
    options.next = &host_weather;
    // Between the decks looking down at layer 2's stripes; above all, seeing every deck.
    const View views[] = {{"between decks, looking down", {kCloudX, 1300.0, kCloudZ}, 60.0, -40.0},
                          {"above all, looking down", {0.0, 10000.0, 0.0}, 0.0, -50.0}};
    for (const View& view : views) {
        auto request = gpu::small_request(64, 36);
        request.camera = view.camera;
        request.pose.yaw_deg = view.yaw;
        request.pose.pitch_deg = view.pitch;
        double mean_opacity = 0.0;
        const Errors e = gpu_against_cpu(session, settings, request, &options, &mean_opacity);
        std::printf("own maps, %-26s rel_rmse %.4f  cloud rel_rmse %.4f  opacity max %.4f (mean opacity %.3f)\n",
                    view.name, e.rel_rmse, e.cloud_rel_rmse, e.opacity_max, mean_opacity);
        EXPECT_GT(mean_opacity, 0.05) << view.name << ": the view shows cloud";
        EXPECT_LT(e.rel_rmse, 0.01) << view.name;
        EXPECT_LT(e.cloud_rel_rmse, 0.01) << view.name;
        EXPECT_LT(e.opacity_max, 0.01) << view.name;
    }
    // The CPU without the layers' maps renders another sky (the maps matter).
    host_weather.next = nullptr;
    auto request = gpu::small_request(64, 36);
    request.camera = views[1].camera;
    request.pose.pitch_deg = views[1].pitch;
    EXPECT_GT(gpu_against_cpu(session, settings, request, &options).cloud_rel_rmse, 0.05);
    // Bad chains are refused: a layer outside 1..4, twice the same layer, NULL texels.
    std::array<double, 3> camera{};
    const csk_frame frame = host::describe_frame(request, 0, &camera);
    std::vector<float> color(size_t(request.width) * request.height * 4);
    host_weather.next = &cpu2;
    cpu3.layer = 5;
    EXPECT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, &options, color.data(), nullptr),
              CSK_ERROR_OUT_OF_RANGE);
    cpu3.layer = 2;
    EXPECT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, &options, color.data(), nullptr),
              CSK_ERROR_INVALID_ARGUMENT);
    cpu3.layer = 3;
    cpu3.texels = nullptr;
    EXPECT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, &options, color.data(), nullptr),
              CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(csk_reference_last_error()).find("layer 3"), std::string::npos) << csk_reference_last_error();
}

// The thin high layer alone, which the sky pipeline draws (no march): GPU against CPU.
TEST(ReferenceMatch, TheThinHighLayerAloneMatchesOnGpuAndCpu) {
    gpu::ValidationCheck validation;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_REFERENCE, &settings);
    settings.coverage = 0.0f;
    settings.cirrus_coverage = 0.7f;
    settings.cirrus_altitude_m = 8000.0f;
    host::CloudSession session(gpu::vulkan());
    std::string error;
    ASSERT_EQ(session.init(settings, 1, &error), CSK_SUCCESS) << error;
    auto request = gpu::small_request(64, 36);
    request.pose.pitch_deg = 35.0;
    double mean_opacity = 0.0;
    const Errors e = gpu_against_cpu(session, settings, request, nullptr, &mean_opacity);
    std::printf("thin high layer alone: rel_rmse %.4f  cloud rel_rmse %.4f  opacity max %.4f (mean opacity %.3f)\n",
                e.rel_rmse, e.cloud_rel_rmse, e.opacity_max, mean_opacity);
    EXPECT_GT(mean_opacity, 0.01);
    EXPECT_LT(e.rel_rmse, 0.01);
    EXPECT_LT(e.cloud_rel_rmse, 0.01);
    EXPECT_LT(e.opacity_max, 0.01);
}

TEST(ReferenceMatch, CpuReferenceIsConverged) {
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_HIGH, &settings);
    auto request = gpu::small_request(48, 27);
    std::array<double, 3> camera{};
    const csk_frame frame = host::describe_frame(request, 0, &camera);
    const size_t n = size_t(request.width) * request.height * 4;
    std::vector<float> c1(n), a1(n), c2(n), a2(n);
    csk_reference_options fine{};
    fine.step_m = 4.0f;
    fine.light_step_m = 6.0f;
    ASSERT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, nullptr, c1.data(), a1.data()),
              CSK_SUCCESS);
    ASSERT_EQ(csk_reference_render(&settings, &frame, request.width, request.height, &fine, c2.data(), a2.data()),
              CSK_SUCCESS);
    const Errors e = compare(c1, a1, c2, a2);
    std::printf("default vs half steps: cloud rel_rmse %.5f opacity max %.5f\n", e.cloud_rel_rmse, e.opacity_max);
    // 0.3% (0.2% with single scattering alone): the octaves carry light deep into the
    // clouds, where the default 8 m / 12 m steps are a little further from converged.
    EXPECT_LT(e.cloud_rel_rmse, 0.003);
    EXPECT_LT(e.opacity_max, 0.002);
}

TEST(ReferenceMatch, CpuReferenceRefusesWhatTheGpuRefuses) {
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_HIGH, &settings);
    auto request = gpu::small_request(8, 8);
    std::array<double, 3> camera{};
    csk_frame frame = host::describe_frame(request, 0, &camera);
    std::vector<float> color(8 * 8 * 4, -7.0f);
    frame.camera_position[1] = std::nan("");
    EXPECT_EQ(csk_reference_render(&settings, &frame, 8, 8, nullptr, color.data(), nullptr), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_NE(std::string(csk_reference_last_error()).find("camera"), std::string::npos);
    EXPECT_EQ(color[0], -7.0f) << "nothing written on failure";
    frame = host::describe_frame(request, 0, &camera);
    settings.coverage = -1.0f;
    EXPECT_EQ(csk_reference_render(&settings, &frame, 8, 8, nullptr, color.data(), nullptr), CSK_ERROR_OUT_OF_RANGE);
    csk_settings_default(CSK_PRESET_HIGH, &settings);
    EXPECT_EQ(csk_reference_render(&settings, &frame, 0, 8, nullptr, color.data(), nullptr), CSK_ERROR_SIZE_MISMATCH);
    EXPECT_EQ(csk_reference_render(&settings, &frame, 8, 8, nullptr, nullptr, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    // Found by fuzz_frame: a ray exactly on a weather-cell boundary used to crawl forever.
    auto boundary = gpu::small_request(1, 1);
    boundary.camera = {44096.0, 1200.0, 0.0};
    boundary.pose = {-1e-15, 1.0, 60.0};
    const csk_frame on_boundary = host::describe_frame(boundary, 0, &camera);
    float pixel[4], cloud_pixel[4];
    EXPECT_EQ(csk_reference_render(&settings, &on_boundary, 1, 1, nullptr, pixel, cloud_pixel), CSK_SUCCESS);
    for (float v : pixel) EXPECT_TRUE(std::isfinite(v));

    csk_reference_options bad{};
    bad.step_m = -1.0f;
    EXPECT_EQ(csk_reference_render(&settings, &frame, 8, 8, &bad, color.data(), nullptr), CSK_ERROR_OUT_OF_RANGE);
}

} // namespace
