// Soak (CTest label `stress`): thousands of frames at a tiny resolution with a random walk
// of the camera, the sun and the settings (every field: a few change every frame, one of the
// toggles and enumerations every 25th), with a cloud shadow map. No NaN,
// no growth of the library's host or GPU memory, no validation message, and no more growth
// of the process than the driver shows on its own.
// CSK_SOAK_FRAMES overrides the frame count (the CI run uses the default).
//
// Why the driver baseline: Mesa's lavapipe once grew the process by ~0.7 MB per frame,
// recompiling the cloud shader every frame for the uniform values it constant-folds; the
// library now hands CPU implementations their frame parameters in a storage buffer. The
// test measures the driver's own growth (one recorded frame submitted again and again) and
// requires the soak's growth rate to stay within it.
#include "../gpu/gpu_environment.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace {

// Resident set size of this process, in KiB (Linux).
long resident_kib() {
    std::ifstream statm("/proc/self/statm");
    long pages_total = 0, pages_resident = 0;
    statm >> pages_total >> pages_resident;
    return pages_resident * 4;
}

// A random value for a settings field, inside its range but kept cheap to render on a CPU:
// step lengths of at least 10 m, at most 300 steps and 16 light samples per ray.
double random_value(const csk_param_info& info, std::mt19937& rng) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const std::string name = info.name;
    if (info.kind == CSK_PARAM_KIND_ENUM) {
        std::uniform_int_distribution<int> pick(0, int(info.max_value));
        return pick(rng);
    }
    double lo = info.min_value, hi = info.max_value;
    if (name == "short_step_m" || name == "long_step_m") lo = 10.0;
    if (name == "max_steps") hi = 300.0;
    if (name == "light_steps") hi = 16.0;
    // Every layer's altitudes (layer_*, layer2_* .. layer4_*) as the first layer's.
    const bool bottom = name.size() > 9 && name.compare(name.size() - 9, 9, "_bottom_m") == 0;
    const bool top = name.size() > 6 && name.compare(name.size() - 6, 6, "_top_m") == 0;
    if (name.rfind("layer", 0) == 0 && bottom) hi = 8000.0;
    if (name.rfind("layer", 0) == 0 && top) {
        lo = 1.0;
        hi = 12000.0;
    }
    if (name == "max_distance_m") hi = 200000.0;
    if (name == "planet_radius_m" || name == "world_period_m" || name == "absorption" || name == "sun_intensity" ||
        name == "ambient" || name == "detail_noise_tiles" || name == "base_noise_tiles" ||
        name == "empty_samples_to_long" || name == "min_transmittance") {
        // Log-uniform across the range (0 stays possible where it is valid).
        const double l0 = std::log(std::max(lo, 1e-6)), l1 = std::log(hi);
        double v = std::exp(l0 + (l1 - l0) * unit(rng));
        if (lo == 0.0 && unit(rng) < 0.1) v = 0.0;
        return info.kind == CSK_PARAM_KIND_UINT ? std::round(v) : v;
    }
    const double v = lo + (hi - lo) * unit(rng);
    return info.kind == CSK_PARAM_KIND_UINT ? std::round(v) : v;
}

// Growth of the process per execution of one recorded frame, submitted again and again:
// what the driver does on its own.
double driver_growth_kib_per_frame(host::CloudSession& session, const host::FrameRequest& request) {
    auto& vk = gpu::vulkan();
    host::HostImage image;
    std::string error;
    vk.create_image(request.width, request.height, VK_FORMAT_R16G16B16A16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, &image,
                    &error);
    csk_view_create_info info{};
    info.width = request.width;
    info.height = request.height;
    csk_view* view = nullptr;
    csk_view_create(session.context(), &info, &view);
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = vk.command_pool();
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd;
    vkAllocateCommandBuffers(vk.device(), &alloc, &cmd);
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    vkBeginCommandBuffer(cmd, &begin);
    std::array<double, 3> camera{};
    csk_frame frame = host::describe_frame(request, 0, &camera);
    frame.view = view;
    const csk_vk_image target =
        host::describe_image(image, VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                             VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0);
    frame.color = &target;
    EXPECT_EQ(csk_vk_cmd_render(session.context(), cmd, &frame), CSK_SUCCESS);
    vkEndCommandBuffer(cmd);
    auto submit = [&]() {
        VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        si.commandBufferCount = 1;
        si.pCommandBuffers = &cmd;
        vkQueueSubmit(vk.queue(), 1, &si, VK_NULL_HANDLE);
        vkQueueWaitIdle(vk.queue());
    };
    for (int i = 0; i < 20; ++i) submit();
    const long before = resident_kib();
    const int repeats = 200;
    for (int i = 0; i < repeats; ++i) submit();
    const double rate = double(resident_kib() - before) / repeats;
    vkFreeCommandBuffers(vk.device(), vk.command_pool(), 1, &cmd);
    csk_view_destroy(view);
    vk.destroy_image(image);
    return rate;
}

TEST(Soak, RandomWalkOfCameraSunAndSettings) {
    uint32_t frames = 1500; // twice: 3,000 frames (the CI suite's time: 2 x 2,000 took 230-300 s of it)
    if (const char* env = std::getenv("CSK_SOAK_FRAMES")) frames = uint32_t(std::strtoul(env, nullptr, 10));
    gpu::ValidationCheck validation;
    host::CloudSession session(gpu::vulkan());
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_LOW, &settings);
    std::string error;
    // The cloud shadow map rides along (16 texels a side, an update every second frame): its
    // cascades and matrices through every camera, sun and setting of the walk.
    csk_vk_cloud_shadow_create_info shadow_info{};
    shadow_info.type = CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW_CREATE_INFO;
    shadow_info.resolution = 16;
    session.enable_cloud_shadow(shadow_info);
    ASSERT_EQ(session.init(settings, 3, &error), CSK_SUCCESS) << error;

    // The walk runs twice, the same sequence each time (the same random numbers from the same
    // settings, camera and sun): the first pass makes the driver compile every pipeline variant
    // the walk reaches (they are cached for the context's lifetime), the second is measured.
    // (Compiling every variant up front instead took 3.7 GB and minutes on lavapipe once
    // several layers doubled them, CSK_FLAG_SEVERAL_LAYERS.)
    const csk_settings initial_settings = settings;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> step(0.0, 1.0);
    host::FrameRequest request = gpu::small_request(12, 8);
    request.camera = {0.0, 2000.0, 0.0};
    const uint32_t seed_field_changes_every = 500; // a new seed regenerates the noise (seconds on a CPU)
    // The toggles and enumerations (long/short steps, jitter, the integrator...) pick the
    // march's pipeline variant: changing them every frame made the first pass compile a new
    // variant every few frames (57 frames of the first 400 took 0.4-0.8 s, the others 30 ms),
    // and the soak took 534 s on lavapipe (2 cores), 106 s now. A host switches them seldom;
    // here one of them changes every 25th frame, the other fields every frame.
    const uint32_t mode_field_changes_every = 25;
    std::vector<uint32_t> mode_fields;
    for (uint32_t i = 0; i < csk_param_count(); ++i) {
        csk_param_info info{};
        csk_param_get_info(i, &info);
        if (info.kind == CSK_PARAM_KIND_ENUM) mode_fields.push_back(i);
    }
    ASSERT_FALSE(mode_fields.empty());
    uint32_t seed_index = 0;
    csk_param_find("seed", &seed_index);

    long rss_after_warmup = 0;
    csk_memory_usage memory_after_warmup{};
    size_t non_finite = 0, refused = 0;
    for (int pass = 0; pass < 2; ++pass) {
        const bool measured = pass == 1;
        std::mt19937 rng(20261213);
        unit.reset();
        step.reset();
        refused = 0;
        settings = initial_settings;
        ASSERT_EQ(csk_set_settings(session.context(), &settings), CSK_SUCCESS);
        request = gpu::small_request(12, 8);
        request.camera = {0.0, 2000.0, 0.0};
        for (uint32_t frame = 0; frame < frames; ++frame) {
            // Camera: a random walk in position (metres) and angles, with occasional jumps far away.
            for (int i = 0; i < 3; ++i) request.camera[size_t(i)] += step(rng) * (i == 1 ? 200.0 : 2000.0);
            if (unit(rng) < 0.01) request.camera = {step(rng) * 1e9, std::fabs(step(rng)) * 1e5, step(rng) * 1e9};
            request.camera[1] = std::clamp(request.camera[1], -1000.0, 2e5);
            request.pose.yaw_deg += step(rng) * 20.0;
            request.pose.pitch_deg = std::clamp(request.pose.pitch_deg + step(rng) * 10.0, -90.0, 90.0);
            request.pose.fov_y_deg = std::clamp(request.pose.fov_y_deg + step(rng) * 5.0, 1.0, 170.0);
            request.sun_azimuth_deg += step(rng) * 10.0;
            request.sun_elevation_deg = std::clamp(request.sun_elevation_deg + step(rng) * 5.0, -90.0, 90.0);
            request.time_s += unit(rng) < 0.01 ? 1e7 * unit(rng) : 1.0 / 60.0;

            // Settings: a few random fields every frame; the seed only every so often.
            csk_settings next = settings;
            const int changes = 1 + int(unit(rng) * 4);
            for (int c = 0; c < changes; ++c) {
                uint32_t index = uint32_t(unit(rng) * csk_param_count()) % csk_param_count();
                if (index == seed_index && frame % seed_field_changes_every != 0) continue;
                csk_param_info info{};
                csk_param_get_info(index, &info);
                if (info.kind == CSK_PARAM_KIND_ENUM) continue;
                csk_param_set(&next, index, random_value(info, rng));
            }
            if (frame % seed_field_changes_every == 0) csk_param_set(&next, seed_index, double(rng() % 1000));
            if (frame % mode_field_changes_every == 0) {
                const uint32_t index = mode_fields[rng() % mode_fields.size()];
                csk_param_info info{};
                csk_param_get_info(index, &info);
                csk_param_set(&next, index, random_value(info, rng));
            }
            if (csk_set_settings(session.context(), &next) == CSK_SUCCESS) {
                settings = next;
            } else {
                ++refused; // an inconsistent combination (e.g. top below bottom): refused, nothing changes
            }

            host::FrameResult r;
            ASSERT_EQ(session.render(request, &r, &error), CSK_SUCCESS) << "frame " << frame << ": " << error;
            for (float v : r.color) non_finite += !std::isfinite(v) || v < 0.0f;
            for (float v : r.cloud) non_finite += !std::isfinite(v) || v < 0.0f;
            ASSERT_EQ(non_finite, 0u) << "frame " << frame;

            if (measured && frame == 20) {
                csk_get_memory_usage(session.context(), &memory_after_warmup);
                rss_after_warmup = resident_kib();
            }
        }
    }
    csk_memory_usage memory{};
    csk_get_memory_usage(session.context(), &memory);
    const long rss = resident_kib();
    csk_vk_cloud_shadow shadow{};
    std::vector<float> shadow_texels;
    ASSERT_TRUE(session.read_cloud_shadow(request.camera, &shadow, &shadow_texels, &error)) << error;
    size_t bad_shadow = 0;
    for (float v : shadow_texels) bad_shadow += !std::isfinite(v) || v < 0.0f;
    EXPECT_EQ(bad_shadow, 0u) << "the cloud shadow map after the walk";
    const double soak_rate = double(rss - rss_after_warmup) / double(frames - 20);
    // The baseline's recorded frame must hold the cloud march only: same seed (no noise
    // regeneration in it), and one frame rendered first.
    csk_settings clouds{};
    csk_settings_default(CSK_PRESET_LOW, &clouds);
    clouds.seed = settings.seed;
    ASSERT_EQ(csk_set_settings(session.context(), &clouds), CSK_SUCCESS);
    host::FrameRequest baseline_request = gpu::small_request(12, 8);
    host::FrameResult first;
    ASSERT_EQ(session.render(baseline_request, &first, &error), CSK_SUCCESS) << error;
    const double driver_rate = driver_growth_kib_per_frame(session, baseline_request);
    std::printf("soak: %u frames, %zu refused setting changes, library GPU %llu -> %llu bytes, host %llu -> %llu "
                "bytes; process grew %.1f KiB/frame (driver alone, same dispatch resubmitted: %.1f KiB/frame)\n",
                frames, refused, (unsigned long long)memory_after_warmup.gpu_bytes,
                (unsigned long long)memory.gpu_bytes, (unsigned long long)memory_after_warmup.host_bytes,
                (unsigned long long)memory.host_bytes, soak_rate, driver_rate);
    EXPECT_EQ(memory.gpu_bytes, memory_after_warmup.gpu_bytes) << "the library's GPU memory must not grow";
    EXPECT_EQ(memory.host_bytes, memory_after_warmup.host_bytes) << "the library's host memory must not grow";
    // The soak's frames mix cloud and sky-only dispatches, whose driver growth is at most the
    // cloud dispatch's; anything of ours would come on top.
    EXPECT_LE(soak_rate, driver_rate * 1.1 + 16.0) << "the process grew faster than the driver alone";
}

} // namespace
