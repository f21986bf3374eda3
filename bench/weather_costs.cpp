// cloudsky-bench --weather-costs: what the weather API costs (issue "dynamic weather"):
// the CPU time of csk_update_weather (wall clock around the call: validation, conversion,
// staging) and the GPU time of the upload it causes (the "weather_update" pass of the frame
// that carried it, GPU timestamps), for a whole 1024² map and a 64² region, 8-bit and float;
// and the frame's GPU time while a transition runs against the same frames without one.
#include "weather_costs.h"

#include "host/cloud_session.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <vector>

namespace bench {
namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int run_weather_costs(host::HeadlessVulkan& vulkan, uint32_t width, uint32_t height, uint32_t frames,
                      const std::string& json_path) {
    constexpr uint32_t kMap = 1024;
    csk_settings settings{};
    csk_settings_default(CSK_PRESET_HIGH, &settings);
    host::CloudSession session(vulkan);
    std::string error;
    csk_vk_weather_map_create_info map{};
    map.type = CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO;
    map.map_size = kMap;
    map.staging_bytes_per_frame = 16u << 20; // a whole float map converts to 4 MiB; room for both
    if (session.init(settings, 2, &error, [&](csk_vk_context_create_info& info) { info.next = &map; }) != CSK_SUCCESS ||
        session.prepare(nullptr, &error) != CSK_SUCCESS) {
        std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
        return 1;
    }
    host::FrameRequest request;
    request.width = width;
    request.height = height;
    request.camera = {0.0, 350.0, 0.0};
    request.pose = {0.0, 8.0, 60.0};
    request.sun_azimuth_deg = 35.0;
    request.sun_elevation_deg = 25.0;
    request.read_back = false;
    request.cloud_output = false;

    std::vector<uint8_t> bytes(size_t(kMap) * kMap * 4);
    std::vector<float> floats(size_t(kMap) * kMap * 4);
    for (size_t i = 0; i < bytes.size(); ++i) {
        bytes[i] = uint8_t((i * 2654435761u) >> 24);
        floats[i] = float(bytes[i]) / 255.0f;
    }
    nlohmann::json rows = nlohmann::json::array();
    const uint32_t repeats = std::max(frames, 3u);
    for (const uint32_t size : {kMap, 64u}) {
        for (const csk_weather_format format : {CSK_WEATHER_FORMAT_RGBA8_UNORM, CSK_WEATHER_FORMAT_RGBA32_FLOAT}) {
            std::vector<double> cpu_ms;
            host::FrameRequest r = request;
            r.frames = repeats;
            r.before_frame = [&](uint32_t, VkCommandBuffer, std::string* message) {
                csk_weather_update u{};
                u.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
                u.width = u.height = size;
                u.format = format;
                u.texels = format == CSK_WEATHER_FORMAT_RGBA8_UNORM ? static_cast<const void*>(bytes.data())
                                                                    : static_cast<const void*>(floats.data());
                u.row_pitch_bytes = size_t(kMap) * (format == CSK_WEATHER_FORMAT_RGBA8_UNORM ? 4 : 16);
                u.data_bytes = (size_t(size) - 1) * u.row_pitch_bytes + size_t(size) * (format == CSK_WEATHER_FORMAT_RGBA8_UNORM ? 4 : 16);
                const auto t0 = std::chrono::steady_clock::now();
                const csk_result result = csk_update_weather(session.context(), &u);
                cpu_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
                if (result != CSK_SUCCESS) *message = std::string("csk_update_weather: ") + csk_result_to_string(result);
                return result == CSK_SUCCESS;
            };
            host::FrameResult result;
            if (session.render(r, &result, &error) != CSK_SUCCESS) {
                std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                return 1;
            }
            const double gpu = median(result.passes["weather_update"].gpu_ms);
            const char* name = format == CSK_WEATHER_FORMAT_RGBA8_UNORM ? "rgba8" : "rgba32f";
            std::fprintf(stderr, "update %4u^2 %-7s: CPU %.3f ms (median of %u calls), GPU upload %.4f ms\n", size, name,
                         median(cpu_ms), repeats, gpu);
            rows.push_back({{"kind", "update"}, {"region", size}, {"format", name}, {"cpu_ms_median", median(cpu_ms)},
                            {"gpu_upload_ms_median", gpu}, {"calls", repeats}});
        }
    }
    // Frames without and with a running transition (the march samples both maps then).
    std::vector<double> frame_ms[2];
    for (int with = 0; with < 2; ++with) {
        if (with) {
            csk_weather_update u{};
            u.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
            u.width = u.height = 64;
            u.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
            u.texels = bytes.data();
            u.row_pitch_bytes = size_t(kMap) * 4;
            u.data_bytes = 63 * u.row_pitch_bytes + 64 * 4;
            u.transition_s = (frames + 5) / 60.0 * 1.5; // from the first frame on, still running at the last
            if (csk_update_weather(session.context(), &u) != CSK_SUCCESS) return 1;
        }
        host::FrameRequest r = request;
        r.frames = frames + 5;
        r.time_s = 10.0;
        host::FrameResult result;
        if (session.render(r, &result, &error) != CSK_SUCCESS) {
            std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
            return 1;
        }
        frame_ms[with].assign(result.frame_gpu_ms.begin() + std::min<size_t>(5, result.frame_gpu_ms.size()),
                              result.frame_gpu_ms.end());
    }
    csk_weather_state state{};
    csk_get_weather_state(session.context(), &state);
    std::fprintf(stderr, "frame %ux%u high: %.3f ms without a transition, %.3f ms while one runs (blend %.4f)\n", width,
                 height, median(frame_ms[0]), median(frame_ms[1]), double(state.blend));
    rows.push_back({{"kind", "transition"}, {"width", width}, {"height", height}, {"preset", "high"},
                    {"frame_gpu_ms_median_without", median(frame_ms[0])},
                    {"frame_gpu_ms_median_during", median(frame_ms[1])}, {"frames", frames}});
    const nlohmann::json document = {{"schema", "cloudsky-bench-weather/1"},
                                     {"device", vulkan.properties().deviceName},
                                     {"driver", vulkan.driver_description()},
                                     {"map_size", kMap},
                                     {"timing", "CPU: wall clock around csk_update_weather; GPU: timestamps, median"},
                                     {"rows", rows}};
    std::ofstream file(json_path);
    file << document.dump(1) << "\n";
    return file ? 0 : 1;
}

} // namespace bench
