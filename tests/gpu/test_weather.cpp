// The weather API on lavapipe, validation on: sub-rectangle updates that change only their
// region, empty and full maps, timed transitions, copies from a host image, 1,000 frames of
// updates with 3 in flight (no wait, no leak), periodicity at 10^7 m, and refused updates
// that leave the weather exactly as it was.
//
// Most tests look straight down from above the layer with the sun overhead, wind 0, no
// jitter and no temporal pattern: then each pixel sees one column of the map, its light
// rays stay in that column, and an image is a pure function of the map.
#include "gpu_environment.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>

namespace {

constexpr uint32_t kWidth = 48, kHeight = 48;
constexpr uint32_t kMap = 512;
constexpr double kPeriod = 65536.0; // the presets' world period

struct Texel {
    uint8_t r, g, b, a;
};

// A session of its own: these tests make the weather the host's, which the shared session's
// other users must not see.
host::CloudSession& weather_session() {
    static std::unique_ptr<host::CloudSession> session;
    if (!session) {
        session = std::make_unique<host::CloudSession>(gpu::vulkan());
        csk_settings s{};
        csk_settings_default(CSK_PRESET_HIGH, &s);
        std::string error;
        EXPECT_EQ(session->init(s, 3, &error), CSK_SUCCESS) << error;
        gpu::at_teardown([] { session.reset(); });
    }
    return *session;
}

// The look-down settings (see the file comment).
void set_column_settings(host::CloudSession& session) {
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    s.wind_speed_mps = 0.0f;
    s.jitter = CSK_TOGGLE_OFF;
    s.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    ASSERT_EQ(csk_set_weather_drift(session.context(), 0.0f), CSK_SUCCESS);
}

// 6 km up over the middle of the map, looking down (the layer is 1500-4000 m).
host::FrameRequest look_down(double time_s = 10.0) {
    host::FrameRequest r = gpu::small_request(kWidth, kHeight);
    r.camera = {kPeriod / 2, 6000.0, kPeriod / 2};
    r.pose = {0.0, -89.0, 60.0};
    r.sun_azimuth_deg = 0.0;
    r.sun_elevation_deg = 90.0;
    r.time_s = time_s;
    return r;
}

host::FrameResult render(host::CloudSession& session, const host::FrameRequest& request) {
    host::FrameResult result;
    std::string error;
    EXPECT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
    return result;
}

csk_weather_update rgba8_update(uint32_t x, uint32_t y, uint32_t w, uint32_t h, const std::vector<Texel>& texels,
                                double transition_s = 0.0) {
    csk_weather_update u{};
    u.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
    u.x = x;
    u.y = y;
    u.width = w;
    u.height = h;
    u.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
    u.texels = texels.data();
    u.data_bytes = texels.size() * sizeof(Texel);
    u.transition_s = transition_s;
    return u;
}

csk_result stage(host::CloudSession& session, csk_weather_update u) {
    return csk_update_weather(session.context(), &u);
}

// The whole map set to one texel value.
void fill_map(host::CloudSession& session, Texel value, double transition_s = 0.0) {
    const std::vector<Texel> texels(size_t(kMap) * kMap, value);
    const csk_weather_update u = rgba8_update(0, 0, kMap, kMap, texels, transition_s);
    ASSERT_EQ(csk_update_weather(session.context(), &u), CSK_SUCCESS);
}

csk_weather_state weather_state(host::CloudSession& session) {
    csk_weather_state s{};
    s.type = CSK_STRUCTURE_TYPE_WEATHER_STATE;
    EXPECT_EQ(csk_get_weather_state(session.context(), &s), CSK_SUCCESS);
    return s;
}

double mean_opacity(const host::FrameResult& r) {
    double sum = 0.0;
    for (size_t i = 3; i < r.cloud.size(); i += 4) sum += r.cloud[i];
    return sum / double(r.width * r.height);
}

// Texel coordinate (bilinear: the texel whose centre is below) of world position x.
double texel_of(double world) {
    const double wrapped = world - std::floor(world / kPeriod) * kPeriod;
    return wrapped / kPeriod * kMap - 0.5;
}

// Whether pixel (x, y) of `request` can read map texels within `margin` of the region:
// its view ray between the layer's bottom and top, in texel coordinates.
bool pixel_sees_region(const host::FrameRequest& request, uint32_t x, uint32_t y, uint32_t rx, uint32_t ry,
                       uint32_t rw, uint32_t rh, double margin) {
    const std::array<double, 3> d = host::pixel_ray(request, x, y);
    double lo_u = 1e30, hi_u = -1e30, lo_v = 1e30, hi_v = -1e30;
    for (double altitude : {1500.0, 4000.0}) {
        const double t = (request.camera[1] - altitude) / -d[1];
        const double u = texel_of(request.camera[0] + t * d[0]), v = texel_of(request.camera[2] + t * d[2]);
        lo_u = std::min(lo_u, u);
        hi_u = std::max(hi_u, u);
        lo_v = std::min(lo_v, v);
        hi_v = std::max(hi_v, v);
    }
    return hi_u + margin >= rx && lo_u - margin <= rx + rw - 1 && hi_v + margin >= ry && lo_v - margin <= ry + rh - 1;
}

TEST(Weather, SubRectangleChangesOnlyItsRegion) {
    gpu::ValidationCheck validation;
    host::CloudSession& session = weather_session();
    set_column_settings(session);
    // Scattered weather everywhere (a pattern of texels), so that every pixel has cloud to lose.
    std::vector<Texel> map(size_t(kMap) * kMap);
    for (uint32_t j = 0; j < kMap; ++j)
        for (uint32_t i = 0; i < kMap; ++i)
            map[size_t(j) * kMap + i] = {uint8_t(((i / 3 + j / 5) % 4) * 60), 0, uint8_t((i * 7 + j) % 256), 255};
    ASSERT_EQ(stage(session, rgba8_update(0, 0, kMap, kMap, map)), CSK_SUCCESS);
    const host::FrameRequest request = look_down();
    const host::FrameResult before = render(session, request);

    // A 12 x 12 block under the view's centre becomes full cumulus.
    const uint32_t rx = 250, ry = 250, rw = 12, rh = 12;
    const std::vector<Texel> block(size_t(rw) * rh, Texel{255, 0, 255, 255});
    ASSERT_EQ(stage(session, rgba8_update(rx, ry, rw, rh, block)), CSK_SUCCESS);
    const host::FrameResult after = render(session, request);

    uint32_t outside = 0, outside_changed = 0, inside_changed = 0;
    for (uint32_t y = 0; y < kHeight; ++y)
        for (uint32_t x = 0; x < kWidth; ++x) {
            const size_t p = (size_t(y) * kWidth + x) * 4;
            const bool same = std::memcmp(&before.color[p], &after.color[p], 16) == 0 &&
                              std::memcmp(&before.cloud[p], &after.cloud[p], 16) == 0;
            // Two texels of margin: the bilinear footprint, and rays that leave the column.
            if (!pixel_sees_region(request, x, y, rx, ry, rw, rh, 2.0)) {
                ++outside;
                if (!same) ++outside_changed;
            } else if (!same && pixel_sees_region(request, x, y, rx, ry, rw, rh, -1.0)) {
                ++inside_changed;
            }
        }
    std::printf("region update: %u pixels outside the region, %u of them changed; %u inside changed\n", outside,
                outside_changed, inside_changed);
    EXPECT_GT(outside, kWidth * kHeight / 4);
    EXPECT_EQ(outside_changed, 0u);
    EXPECT_GT(inside_changed, 20u);
}

TEST(Weather, EmptyMapHasNoCloudAndAFullOneHasCloud) {
    gpu::ValidationCheck validation;
    host::CloudSession& session = weather_session();
    set_column_settings(session);
    fill_map(session, {0, 0, 255, 255});
    const host::FrameResult empty = render(session, look_down());
    float most = 0.0f;
    for (size_t i = 3; i < empty.cloud.size(); i += 4) most = std::max(most, empty.cloud[i]);
    EXPECT_EQ(most, 0.0f);

    fill_map(session, {255, 0, 255, 255});
    const host::FrameResult full = render(session, look_down());
    const double opacity = mean_opacity(full);
    std::printf("mean cloud opacity looking down: empty map %.4f, full map %.4f\n", double(most), opacity);
    EXPECT_GT(opacity, 0.5);
    const csk_weather_state state = weather_state(session);
    EXPECT_EQ(state.host_owned, 1u);
    EXPECT_EQ(state.map_size, kMap);
}

TEST(Weather, TransitionReachesItsTargetAndIsMonotonic) {
    gpu::ValidationCheck validation;
    host::CloudSession& session = weather_session();
    set_column_settings(session);
    fill_map(session, {255, 0, 255, 255});
    const host::FrameResult full = render(session, look_down(50.0)); // the target, rendered at once
    fill_map(session, {0, 0, 255, 255});
    render(session, look_down(99.0));

    // From empty to full over 8 s, starting with the frame at t = 100.
    fill_map(session, {255, 0, 255, 255}, 8.0);
    std::vector<double> opacities;
    host::FrameResult previous, last;
    float previous_blend = 0.0f;
    for (int k = 0; k <= 6; ++k) {
        const double t = 100.0 + 2.0 * k;
        last = render(session, look_down(t));
        const csk_weather_state state = weather_state(session);
        const double expected_blend = std::min(1.0, (t - 100.0) / 8.0);
        EXPECT_NEAR(state.blend, expected_blend, 1e-6) << "at t = " << t;
        EXPECT_EQ(state.transition_running, t < 108.0 ? 1u : 0u) << "at t = " << t;
        if (k > 0) {
            // More coverage, more cloud in every pixel, up to the march's step placement (the
            // adaptive steps move with the density): no pixel loses more than 0.01 of opacity.
            float most_lost = 0.0f;
            for (size_t i = 3; i < last.cloud.size(); i += 4) most_lost = std::max(most_lost, previous.cloud[i] - last.cloud[i]);
            EXPECT_LT(most_lost, 0.01f) << "between t = " << t - 2.0 << " and " << t;
            EXPECT_GE(mean_opacity(last), mean_opacity(previous)) << "between t = " << t - 2.0 << " and " << t;
            EXPECT_GE(state.blend, previous_blend);
        }
        previous_blend = state.blend;
        opacities.push_back(mean_opacity(last));
        previous = last;
    }
    std::printf("transition, mean opacity every 2 s:");
    for (double o : opacities) std::printf(" %.4f", o);
    std::printf("\n");
    EXPECT_EQ(opacities.front(), 0.0);
    EXPECT_GT(opacities[2], 0.0);
    // At and after its end the map is the target: the same image as the target set at once.
    EXPECT_EQ(std::memcmp(last.color.data(), full.color.data(), full.color.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(last.cloud.data(), full.cloud.data(), full.cloud.size() * sizeof(float)), 0);
}

TEST(Weather, ANewTransitionStartsFromTheBlendOfTheMoment) {
    gpu::ValidationCheck validation;
    host::CloudSession& session = weather_session();
    set_column_settings(session);
    fill_map(session, {0, 0, 255, 255});
    render(session, look_down(199.0));
    fill_map(session, {255, 0, 255, 255}, 8.0);
    render(session, look_down(200.0));
    const host::FrameResult half = render(session, look_down(204.0)); // blend 0.5
    // Back to empty over 4 s, from what the frame at t = 204 showed.
    fill_map(session, {0, 0, 255, 255}, 4.0);
    const host::FrameResult start = render(session, look_down(204.0 + 1.0 / 60.0));
    const host::FrameResult end = render(session, look_down(208.5));
    const double a = mean_opacity(half), b = mean_opacity(start);
    std::printf("new transition at blend 0.5: mean opacity %.4f before, %.4f after, %.4f at its end\n", a, b,
                mean_opacity(end));
    EXPECT_GT(a, 0.05);
    EXPECT_EQ(mean_opacity(end), 0.0);
    // The blend of the moment is baked into the 8-bit map: coverage 0.5 becomes 128/255, the
    // image exactly that of such a map (the 0.2% coverage step moves this thin cloud by ~2%).
    EXPECT_NEAR(b, a, 0.03 * a);
    fill_map(session, {128, 0, 255, 255});
    const host::FrameResult baked = render(session, look_down(300.0));
    EXPECT_EQ(std::memcmp(start.cloud.data(), baked.cloud.data(), baked.cloud.size() * sizeof(float)), 0);
}

TEST(Weather, RefusedUpdatesLeaveTheWeatherAsItWas) {
    gpu::ValidationCheck validation;
    host::CloudSession& session = weather_session();
    set_column_settings(session);
    fill_map(session, {180, 0, 128, 255});
    const host::FrameRequest request = look_down(300.0);
    const host::FrameResult before = render(session, request);
    const uint64_t staged = weather_state(session).updates_staged;

    std::vector<float> floats(size_t(16) * 16 * 4, 0.5f);
    const std::vector<Texel> bytes(size_t(16) * 16, Texel{255, 0, 255, 255});
    auto float_update = [&] {
        csk_weather_update u{};
        u.x = u.y = 100;
        u.width = u.height = 16;
        u.format = CSK_WEATHER_FORMAT_RGBA32_FLOAT;
        u.texels = floats.data();
        u.data_bytes = floats.size() * sizeof(float);
        return u;
    };
    struct Case {
        const char* what;
        csk_weather_update update;
        csk_result result;
        csk_log_id id;
    };
    std::vector<Case> cases;
    {
        csk_weather_update u = float_update();
        floats[floats.size() - 4] = std::nanf(""); // the region's last texel: checked before anything is written
        cases.push_back({"a NaN texel", u, CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_WEATHER_TEXEL_OUT_OF_RANGE});
    }
    auto add = [&](const char* what, csk_weather_update u, csk_result r, csk_log_id id) { cases.push_back({what, u, r, id}); };
    {
        csk_weather_update u = rgba8_update(500, 0, 16, 16, bytes);
        add("a region that leaves the map", u, CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP);
        u = rgba8_update(0, 0, 0, 16, bytes);
        add("an empty region", u, CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP);
        u = rgba8_update(0, 0xFFFFFFF0u, 16, 16, bytes);
        add("a region far outside", u, CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP);
        u = rgba8_update(0, 0, 16, 16, bytes);
        u.data_bytes -= 1;
        add("data one byte short", u, CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_DATA_TOO_SMALL);
        u = rgba8_update(0, 0, 16, 16, bytes);
        u.row_pitch_bytes = 32;
        add("a pitch below a row", u, CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_DATA_TOO_SMALL);
        u = rgba8_update(0, 0, 16, 16, bytes);
        u.row_pitch_bytes = 128;
        add("a pitch the data cannot hold", u, CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_DATA_TOO_SMALL);
        u = rgba8_update(0, 0, 16, 16, bytes);
        u.texels = nullptr;
        add("no texels", u, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER);
        u = rgba8_update(0, 0, 16, 16, bytes);
        u.format = csk_weather_format(7);
        add("an unknown format", u, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_ENUM_VALUE);
        u = rgba8_update(0, 0, 16, 16, bytes);
        u.transition_s = -1.0;
        add("a negative transition", u, CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_WEATHER_TRANSITION);
        u.transition_s = std::nan("");
        add("a NaN transition", u, CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_WEATHER_TRANSITION);
        u = rgba8_update(0, 0, 16, 16, bytes);
        u.type = CSK_STRUCTURE_TYPE_FRAME;
        add("a wrong type", u, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE);
    }
    {
        csk_weather_update u = float_update();
        std::fill(floats.begin(), floats.end(), 0.5f);
        floats[4 * 37 + 2] = 1.5f;
        add("a type above 1", u, CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_WEATHER_TEXEL_OUT_OF_RANGE);
    }
    for (const Case& c : cases) {
        const size_t logged = session.log_messages().size();
        EXPECT_EQ(csk_update_weather(session.context(), &c.update), c.result) << c.what;
        ASSERT_GT(session.log_messages().size(), logged) << c.what << ": nothing logged";
        EXPECT_EQ(session.log_messages().back().first, c.id) << c.what << ": " << session.log_messages().back().second;
        // The NaN case must be checked with its NaN still there: restore after the loop only.
    }
    EXPECT_EQ(csk_update_weather(nullptr, &cases[0].update), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_update_weather(session.context(), nullptr), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_set_weather_drift(session.context(), std::nanf("")), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(csk_set_weather_drift(session.context(), 5.0f), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(weather_state(session).updates_staged, staged);

    const host::FrameResult after = render(session, request);
    EXPECT_EQ(std::memcmp(before.color.data(), after.color.data(), before.color.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(before.cloud.data(), after.cloud.data(), before.cloud.size() * sizeof(float)), 0);
}

TEST(Weather, AFullRingSaysNotReadyAndRecoversAfterAFrame) {
    gpu::ValidationCheck validation;
    host::CloudSession& session = weather_session();
    set_column_settings(session);
    const csk_weather_state state = weather_state(session);
    // The ring holds frames_in_flight + 1 = 4 whole-map updates.
    ASSERT_EQ(state.staging_bytes, 4 * state.staging_bytes_per_frame);
    const std::vector<Texel> texels(size_t(kMap) * kMap, Texel{200, 0, 200, 255});
    const csk_weather_update u = rgba8_update(0, 0, kMap, kMap, texels);
    for (int i = 0; i < 4; ++i) ASSERT_EQ(csk_update_weather(session.context(), &u), CSK_SUCCESS) << i;
    EXPECT_EQ(csk_update_weather(session.context(), &u), CSK_NOT_READY);
    EXPECT_EQ(session.log_messages().back().first, CSK_LOG_ID_WEATHER_STAGING_FULL);
    render(session, look_down(400.0)); // records the four and waits for them (the session's fence)
    render(session, look_down(400.5));
    EXPECT_EQ(csk_update_weather(session.context(), &u), CSK_SUCCESS);
    render(session, look_down(401.0));
    EXPECT_EQ(weather_state(session).updates_recorded, weather_state(session).updates_staged);
}

// Counts the Vulkan waits cloudsky itself makes: it must make none.
std::atomic<int> g_waits{0};
PFN_vkGetDeviceProcAddr g_real_device_proc = nullptr;
PFN_vkGetInstanceProcAddr g_real_instance_proc = nullptr;
PFN_vkWaitForFences g_real_wait_for_fences = nullptr;
PFN_vkQueueWaitIdle g_real_queue_wait_idle = nullptr;
PFN_vkDeviceWaitIdle g_real_device_wait_idle = nullptr;

VKAPI_ATTR VkResult VKAPI_CALL counting_wait_for_fences(VkDevice d, uint32_t n, const VkFence* f, VkBool32 all,
                                                        uint64_t timeout) {
    ++g_waits;
    return g_real_wait_for_fences(d, n, f, all, timeout);
}
VKAPI_ATTR VkResult VKAPI_CALL counting_queue_wait_idle(VkQueue q) {
    ++g_waits;
    return g_real_queue_wait_idle(q);
}
VKAPI_ATTR VkResult VKAPI_CALL counting_device_wait_idle(VkDevice d) {
    ++g_waits;
    return g_real_device_wait_idle(d);
}
PFN_vkVoidFunction wait_wrapper(const char* name) {
    if (std::strcmp(name, "vkWaitForFences") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&counting_wait_for_fences);
    if (std::strcmp(name, "vkQueueWaitIdle") == 0) return reinterpret_cast<PFN_vkVoidFunction>(&counting_queue_wait_idle);
    if (std::strcmp(name, "vkDeviceWaitIdle") == 0)
        return reinterpret_cast<PFN_vkVoidFunction>(&counting_device_wait_idle);
    if (std::strncmp(name, "vkWait", 6) == 0) { // vkWaitSemaphores(KHR): counted as a wait if ever asked for
        ++g_waits;
    }
    return nullptr;
}
VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL counting_device_proc(VkDevice d, const char* name) {
    if (PFN_vkVoidFunction w = wait_wrapper(name)) return w;
    return g_real_device_proc(d, name);
}
VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL counting_instance_proc(VkInstance i, const char* name) {
    if (std::strcmp(name, "vkGetDeviceProcAddr") == 0)
        return reinterpret_cast<PFN_vkVoidFunction>(&counting_device_proc);
    if (PFN_vkVoidFunction w = wait_wrapper(name)) return w;
    return g_real_instance_proc(i, name);
}

TEST(Weather, UpdatesEveryFrameFor1000FramesNeverWaitNorLeak) {
    gpu::ValidationCheck validation;
    host::HeadlessVulkan& vulkan = gpu::vulkan();
    g_real_instance_proc = vkGetInstanceProcAddr;
    g_real_device_proc = vkGetDeviceProcAddr;
    g_real_wait_for_fences = vkWaitForFences;
    g_real_queue_wait_idle = vkQueueWaitIdle;
    g_real_device_wait_idle = vkDeviceWaitIdle;
    host::CloudSession session(vulkan);
    csk_settings s{};
    csk_settings_default(CSK_PRESET_LOW, &s);
    std::string error;
    ASSERT_EQ(session.init(s, 3, &error,
                           [](csk_vk_context_create_info& info) {
                               info.get_instance_proc_addr = &counting_instance_proc;
                               info.get_device_proc_addr = &counting_device_proc;
                           }),
              CSK_SUCCESS)
        << error;
    g_waits = 0;

    std::mt19937 rng(7);
    std::vector<Texel> region(64 * 64);
    uint32_t not_ready = 0;
    csk_memory_usage after_first{}, at_end{};
    after_first.type = at_end.type = CSK_STRUCTURE_TYPE_MEMORY_USAGE;
    host::FrameRequest request = gpu::small_request(32, 18);
    request.frames = 1000;
    request.read_back = false;
    request.before_frame = [&](uint32_t k, VkCommandBuffer, std::string*) {
        for (Texel& t : region) t = {uint8_t(rng()), 0, uint8_t(rng()), 255};
        csk_weather_update u = rgba8_update(rng() % (kMap - 64), rng() % (kMap - 64), 64, 64, region,
                                            k % 3 == 0 ? 2.0 : 0.0);
        const csk_result r = csk_update_weather(session.context(), &u);
        if (r == CSK_NOT_READY) ++not_ready;
        if (k == 1) csk_get_memory_usage(session.context(), &after_first);
        return r == CSK_SUCCESS || r == CSK_NOT_READY;
    };
    host::FrameResult result;
    ASSERT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
    csk_get_memory_usage(session.context(), &at_end);
    csk_weather_state state{};
    ASSERT_EQ(csk_get_weather_state(session.context(), &state), CSK_SUCCESS);
    std::printf("1000 frames with an update each: %d waits by cloudsky, %u not ready, %llu staged, %llu recorded, "
                "%llu staging bytes in use at the end\n",
                g_waits.load(), not_ready, static_cast<unsigned long long>(state.updates_staged),
                static_cast<unsigned long long>(state.updates_recorded),
                static_cast<unsigned long long>(state.staging_bytes_in_use));
    EXPECT_EQ(g_waits.load(), 0);
    EXPECT_EQ(not_ready, 0u);
    EXPECT_EQ(state.updates_staged, 1000u);
    EXPECT_EQ(state.updates_recorded, 1000u);
    EXPECT_LE(state.staging_bytes_in_use, 4u * 64 * 64 * 4);
    EXPECT_EQ(at_end.gpu_bytes, after_first.gpu_bytes);
    EXPECT_EQ(at_end.gpu_allocation_count, after_first.gpu_allocation_count);
    EXPECT_EQ(at_end.host_bytes, after_first.host_bytes);
}

TEST(Weather, WholePeriodsAt1e7mStayExact) {
    gpu::ValidationCheck validation;
    host::CloudSession& session = weather_session();
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    s.wind_speed_mps = 12.0f;
    s.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF;
    s.jitter = CSK_TOGGLE_OFF; // the jitter follows the frame index, which differs between the two

    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    ASSERT_EQ(csk_set_weather_drift(session.context(), 1.0f), CSK_SUCCESS);
    std::vector<Texel> map(size_t(kMap) * kMap);
    for (size_t i = 0; i < map.size(); ++i) map[i] = {uint8_t((i * 2654435761u) >> 24), 0, uint8_t(i % 255), 255};
    ASSERT_EQ(stage(session, rgba8_update(0, 0, kMap, kMap, map)), CSK_SUCCESS);
    host::FrameRequest near = gpu::small_request(64, 36);
    near.time_s = 1234.5;
    near.camera = {1000.0, 900.0, -2000.0};
    host::FrameRequest far = near;
    far.camera = {1000.0 + 152 * kPeriod, 900.0, -2000.0 - 152 * kPeriod}; // 9.96e6 m out on both axes
    const host::FrameResult a = render(session, near);
    const host::FrameResult b = render(session, far);
    EXPECT_EQ(std::memcmp(a.color.data(), b.color.data(), a.color.size() * sizeof(float)), 0);
    EXPECT_GT(mean_opacity(a), 0.0);
    ASSERT_EQ(csk_set_weather_drift(session.context(), 0.0f), CSK_SUCCESS);
}

TEST(Weather, ACopyFromAHostImageEqualsTheSameUpload) {
    gpu::ValidationCheck validation;
    host::HeadlessVulkan& vulkan = gpu::vulkan();
    host::CloudSession& session = weather_session();
    set_column_settings(session);
    constexpr uint32_t n = 32;
    std::vector<Texel> texels(n * n);
    for (uint32_t i = 0; i < n * n; ++i) texels[i] = {uint8_t(i % 251), 0, uint8_t(255 - i % 200), 255};
    // The host's image, filled by a copy from a buffer.
    host::HostImage image;
    std::string error;
    ASSERT_TRUE(vulkan.create_image(n, n, VK_FORMAT_R8G8B8A8_UNORM,
                                    VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                                    &image, &error))
        << error;
    ASSERT_TRUE(vulkan.upload(image, texels.data(), texels.size() * 4, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                              VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, &error))
        << error;

    fill_map(session, {90, 0, 90, 255});
    ASSERT_EQ(stage(session, rgba8_update(240, 240, n, n, texels)), CSK_SUCCESS);
    const host::FrameResult uploaded = render(session, look_down(500.0));

    fill_map(session, {90, 0, 90, 255});
    render(session, look_down(500.5));
    csk_vk_image source = host::describe_image(image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                               VK_PIPELINE_STAGE_TRANSFER_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                               VK_PIPELINE_STAGE_TRANSFER_BIT, 0);
    source.access_before = VK_ACCESS_TRANSFER_WRITE_BIT;
    csk_vk_weather_image_update update{};
    update.type = CSK_STRUCTURE_TYPE_VK_WEATHER_IMAGE_UPDATE;
    update.source = &source;
    update.x = update.y = 240;
    // Wrong descriptions are refused before anything is recorded.
    host::FrameRequest request = look_down(500.0);
    request.before_frame = [&](uint32_t, VkCommandBuffer cmd, std::string* message) {
        csk_vk_image wrong = source;
        wrong.format = VK_FORMAT_R16G16B16A16_SFLOAT;
        csk_vk_weather_image_update bad = update;
        bad.source = &wrong;
        if (csk_vk_cmd_update_weather(session.context(), cmd, &bad) != CSK_ERROR_UNSUPPORTED_FORMAT) {
            *message = "a float image was not refused";
            return false;
        }
        bad.source = &source;
        bad.x = kMap - 8;
        if (csk_vk_cmd_update_weather(session.context(), cmd, &bad) != CSK_ERROR_SIZE_MISMATCH) {
            *message = "a region leaving the map was not refused";
            return false;
        }
        wrong = source;
        wrong.usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
        bad = update;
        bad.source = &wrong;
        if (csk_vk_cmd_update_weather(session.context(), cmd, &bad) != CSK_ERROR_INVALID_ARGUMENT) {
            *message = "an image without TRANSFER_SRC was not refused";
            return false;
        }
        return csk_vk_cmd_update_weather(session.context(), cmd, &update) == CSK_SUCCESS;
    };
    const host::FrameResult copied = render(session, request);
    EXPECT_EQ(std::memcmp(uploaded.color.data(), copied.color.data(), copied.color.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(uploaded.cloud.data(), copied.cloud.data(), copied.cloud.size() * sizeof(float)), 0);
    vulkan.destroy_image(image);
}

TEST(Weather, MapSizesAndTheirBadValues) {
    gpu::ValidationCheck validation;
    host::HeadlessVulkan& vulkan = gpu::vulkan();
    csk_settings s{};
    csk_settings_default(CSK_PRESET_LOW, &s);
    for (uint32_t size : {300u, 128u, 8192u}) {
        host::CloudSession session(vulkan);
        std::string error;
        csk_vk_weather_map_create_info map{};
        map.type = CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO;
        map.map_size = size;
        EXPECT_EQ(session.init(s, 2, &error, [&](csk_vk_context_create_info& info) { info.next = &map; }),
                  CSK_ERROR_OUT_OF_RANGE)
            << size;
    }
    host::CloudSession session(vulkan);
    std::string error;
    csk_vk_weather_map_create_info map{};
    map.type = CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO;
    map.map_size = 1024;
    ASSERT_EQ(session.init(s, 2, &error, [&](csk_vk_context_create_info& info) { info.next = &map; }), CSK_SUCCESS)
        << error;
    const csk_weather_state state = weather_state(session);
    EXPECT_EQ(state.map_size, 1024u);
    EXPECT_EQ(state.staging_bytes_per_frame, 1024u * 1024 * 4);
    csk_memory_usage usage{};
    usage.type = CSK_STRUCTURE_TYPE_MEMORY_USAGE;
    ASSERT_EQ(csk_get_memory_usage(session.context(), &usage), CSK_SUCCESS);
    EXPECT_EQ(usage.gpu_weather_bytes, 2ull * 1024 * 1024 * 4) << "the two maps; no staging before an update";
    EXPECT_EQ(state.staging_bytes, 0u);
    // The far corner of a 1024 map takes an update; one texel beyond does not.
    const std::vector<Texel> one(1, Texel{255, 0, 255, 255});
    EXPECT_EQ(stage(session, rgba8_update(1023, 1023, 1, 1, one)), CSK_SUCCESS);
    ASSERT_EQ(csk_get_memory_usage(session.context(), &usage), CSK_SUCCESS);
    EXPECT_EQ(usage.gpu_weather_bytes, 2ull * 1024 * 1024 * 4 + 3ull * 1024 * 1024 * 4) << "the ring, by the update";
    EXPECT_EQ(weather_state(session).staging_bytes, 3ull * 1024 * 1024 * 4);
    EXPECT_EQ(stage(session, rgba8_update(1024, 0, 1, 1, one)), CSK_ERROR_SIZE_MISMATCH);
    host::FrameResult result;
    EXPECT_EQ(session.render(gpu::small_request(32, 18), &result, &error), CSK_SUCCESS) << error;

    // A small per-frame budget: an update above it is refused (split it), never waited for.
    host::CloudSession small(vulkan);
    map.map_size = 256;
    map.staging_bytes_per_frame = 4096;
    ASSERT_EQ(small.init(s, 2, &error, [&](csk_vk_context_create_info& info) { info.next = &map; }), CSK_SUCCESS)
        << error;
    const std::vector<Texel> over(33 * 32, Texel{255, 0, 255, 255});
    EXPECT_EQ(stage(small, rgba8_update(0, 0, 33, 32, over)), CSK_ERROR_SIZE_MISMATCH);
    EXPECT_EQ(small.log_messages().back().first, CSK_LOG_ID_WEATHER_UPDATE_TOO_LARGE);
    EXPECT_EQ(stage(small, rgba8_update(0, 0, 32, 32, over)), CSK_SUCCESS);
    map.staging_bytes_per_frame = 100; // below the least
    host::CloudSession tiny(vulkan);
    EXPECT_EQ(tiny.init(s, 2, &error, [&](csk_vk_context_create_info& info) { info.next = &map; }),
              CSK_ERROR_OUT_OF_RANGE);
}

} // namespace
