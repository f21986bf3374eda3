// The Python package's native shim: a C ABI over the project's headless host
// (host::HeadlessVulkan creates the instance, device and queue; host::CloudSession owns the
// images, command buffers and fences and renders frames through libcloudsky). Python calls
// these few functions through ctypes for the device and image plumbing, and calls the C API
// itself (csk_update_weather, csk_set_settings, csk_param_*...) on the context returned by
// pyhost_context(). No cloud logic lives here.
//
// Every function that can fail returns a csk_result and writes a message to `error`
// (`error_size` bytes, always NUL-terminated) when it is not NULL.
#include "host/camera.h"
#include "host/cloud_session.h"
#include "host/headless_vulkan.h"

#include <cloudsky/cloudsky_metar.h>
#include <cloudsky/cloudsky_reference.h>
#include <cloudsky/cloudsky_vulkan.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <string>

#define PYHOST_API extern "C" __attribute__((visibility("default")))

namespace {

// Bumped whenever a signature below changes; _native.py checks it.
constexpr uint32_t kAbiVersion = 2;
// csk_view_create_info's documented range; checked before any device work.
constexpr uint32_t kMaxSize = 16384;

void put_error(char* error, size_t error_size, const std::string& message) {
    if (!error || error_size == 0) return;
    std::snprintf(error, error_size, "%s", message.c_str());
}

} // namespace

struct pyhost_session {
    host::HeadlessVulkan vulkan;
    std::unique_ptr<host::CloudSession> session;
    uint32_t width = 0, height = 0;
    bool prepared = false;
    std::string device_name;
};

// ---- struct layouts, for _native.py's ctypes declarations ----------------------------
namespace {

struct FieldOffset {
    const char* structure;
    const char* field;
    size_t offset;
};

#define PYHOST_FIELD(s, f) {#s, #f, offsetof(s, f)},
const FieldOffset kOffsets[] = {
    PYHOST_FIELD(csk_settings, type) PYHOST_FIELD(csk_settings, next) PYHOST_FIELD(csk_settings, preset)
    PYHOST_FIELD(csk_settings, coverage) PYHOST_FIELD(csk_settings, absorption) PYHOST_FIELD(csk_settings, erosion)
    PYHOST_FIELD(csk_settings, ambient) PYHOST_FIELD(csk_settings, sun_intensity)
    PYHOST_FIELD(csk_settings, phase_g) PYHOST_FIELD(csk_settings, layer_bottom_m)
    PYHOST_FIELD(csk_settings, wind_speed_mps) PYHOST_FIELD(csk_settings, wind_direction_deg)
    PYHOST_FIELD(csk_settings, seed) PYHOST_FIELD(csk_settings, layer_top_m)
    PYHOST_FIELD(csk_settings, planet_radius_m) PYHOST_FIELD(csk_settings, world_period_m)
    PYHOST_FIELD(csk_settings, base_noise_tiles) PYHOST_FIELD(csk_settings, detail_noise_tiles)
    PYHOST_FIELD(csk_settings, light_distance_m) PYHOST_FIELD(csk_settings, max_distance_m)
    PYHOST_FIELD(csk_settings, integrator) PYHOST_FIELD(csk_settings, short_step_m)
    PYHOST_FIELD(csk_settings, long_step_m) PYHOST_FIELD(csk_settings, long_short_steps)
    PYHOST_FIELD(csk_settings, empty_samples_to_long) PYHOST_FIELD(csk_settings, step_angle_scale)
    PYHOST_FIELD(csk_settings, cheap_sample_first) PYHOST_FIELD(csk_settings, min_transmittance)
    PYHOST_FIELD(csk_settings, max_steps) PYHOST_FIELD(csk_settings, light_steps)
    PYHOST_FIELD(csk_settings, light_detail) PYHOST_FIELD(csk_settings, jitter)
    PYHOST_FIELD(csk_settings, exact_filtering) PYHOST_FIELD(csk_settings, debug_output)
    PYHOST_FIELD(csk_settings, temporal_pattern) PYHOST_FIELD(csk_settings, temporal_new_weight)
    PYHOST_FIELD(csk_settings, scattering_octaves) PYHOST_FIELD(csk_settings, octave_attenuation)
    PYHOST_FIELD(csk_settings, octave_extinction) PYHOST_FIELD(csk_settings, octave_eccentricity)
    PYHOST_FIELD(csk_settings, ambient_model) PYHOST_FIELD(csk_settings, ground_albedo)
    PYHOST_FIELD(csk_settings, aerial_perspective) PYHOST_FIELD(csk_settings, far_step_distance_m)
    PYHOST_FIELD(csk_settings, march_segments)
    PYHOST_FIELD(csk_settings, layer2_bottom_m) PYHOST_FIELD(csk_settings, layer2_top_m)
    PYHOST_FIELD(csk_settings, layer2_coverage) PYHOST_FIELD(csk_settings, layer2_type)
    PYHOST_FIELD(csk_settings, layer3_bottom_m) PYHOST_FIELD(csk_settings, layer3_top_m)
    PYHOST_FIELD(csk_settings, layer3_coverage) PYHOST_FIELD(csk_settings, layer3_type)
    PYHOST_FIELD(csk_settings, layer4_bottom_m) PYHOST_FIELD(csk_settings, layer4_top_m)
    PYHOST_FIELD(csk_settings, layer4_coverage) PYHOST_FIELD(csk_settings, layer4_type)
    PYHOST_FIELD(csk_settings, cirrus_coverage) PYHOST_FIELD(csk_settings, cirrus_altitude_m)

    PYHOST_FIELD(csk_param_info, name) PYHOST_FIELD(csk_param_info, unit) PYHOST_FIELD(csk_param_info, description)
    PYHOST_FIELD(csk_param_info, kind) PYHOST_FIELD(csk_param_info, min_value)
    PYHOST_FIELD(csk_param_info, max_value) PYHOST_FIELD(csk_param_info, default_value)
    PYHOST_FIELD(csk_param_info, zero_is_default)

    PYHOST_FIELD(csk_weather_update, type) PYHOST_FIELD(csk_weather_update, next) PYHOST_FIELD(csk_weather_update, x)
    PYHOST_FIELD(csk_weather_update, y) PYHOST_FIELD(csk_weather_update, width)
    PYHOST_FIELD(csk_weather_update, height) PYHOST_FIELD(csk_weather_update, format)
    PYHOST_FIELD(csk_weather_update, texels) PYHOST_FIELD(csk_weather_update, row_pitch_bytes)
    PYHOST_FIELD(csk_weather_update, data_bytes) PYHOST_FIELD(csk_weather_update, transition_s)

    PYHOST_FIELD(csk_weather_layer, type) PYHOST_FIELD(csk_weather_layer, next) PYHOST_FIELD(csk_weather_layer, layer)

    PYHOST_FIELD(csk_weather_state, type) PYHOST_FIELD(csk_weather_state, next)
    PYHOST_FIELD(csk_weather_state, map_size) PYHOST_FIELD(csk_weather_state, transition_running)
    PYHOST_FIELD(csk_weather_state, blend) PYHOST_FIELD(csk_weather_state, transition_start_s)
    PYHOST_FIELD(csk_weather_state, transition_end_s) PYHOST_FIELD(csk_weather_state, drift)
    PYHOST_FIELD(csk_weather_state, staging_bytes) PYHOST_FIELD(csk_weather_state, staging_bytes_per_frame)
    PYHOST_FIELD(csk_weather_state, staging_bytes_in_use) PYHOST_FIELD(csk_weather_state, updates_staged)
    PYHOST_FIELD(csk_weather_state, updates_recorded) PYHOST_FIELD(csk_weather_state, host_owned)

    PYHOST_FIELD(csk_pass_timing, name) PYHOST_FIELD(csk_pass_timing, gpu_ms)
    PYHOST_FIELD(csk_timings, type) PYHOST_FIELD(csk_timings, next) PYHOST_FIELD(csk_timings, frame_index)
    PYHOST_FIELD(csk_timings, pass_count) PYHOST_FIELD(csk_timings, passes) PYHOST_FIELD(csk_timings, total_gpu_ms)

    PYHOST_FIELD(csk_memory_usage, type) PYHOST_FIELD(csk_memory_usage, next)
    PYHOST_FIELD(csk_memory_usage, gpu_bytes) PYHOST_FIELD(csk_memory_usage, gpu_noise_bytes)
    PYHOST_FIELD(csk_memory_usage, gpu_weather_bytes) PYHOST_FIELD(csk_memory_usage, gpu_view_bytes)
    PYHOST_FIELD(csk_memory_usage, host_bytes) PYHOST_FIELD(csk_memory_usage, gpu_allocation_count)
};
#undef PYHOST_FIELD

struct StructSize {
    const char* structure;
    size_t size;
};
const StructSize kSizes[] = {
    {"csk_settings", sizeof(csk_settings)},         {"csk_param_info", sizeof(csk_param_info)},
    {"csk_weather_update", sizeof(csk_weather_update)}, {"csk_weather_state", sizeof(csk_weather_state)},
    {"csk_pass_timing", sizeof(csk_pass_timing)},   {"csk_timings", sizeof(csk_timings)},
    {"csk_memory_usage", sizeof(csk_memory_usage)}, {"csk_weather_layer", sizeof(csk_weather_layer)},
    // Used as an opaque buffer (csk_metar_parse's output, csk_metar_apply's input).
    {"csk_metar_weather", sizeof(csk_metar_weather)},
};

} // namespace

PYHOST_API uint32_t pyhost_abi_version(void) { return kAbiVersion; }

// The header version the shim was compiled against (CSK_HEADER_VERSION).
PYHOST_API uint32_t pyhost_header_version(void) { return CSK_HEADER_VERSION; }

// sizeof(csk_settings) as the C compiler lays it out.
PYHOST_API size_t pyhost_settings_size(void) { return sizeof(csk_settings); }

// sizeof of one of the structs listed above; 0 for another name.
PYHOST_API size_t pyhost_struct_size(const char* structure) {
    if (!structure) return 0;
    for (const StructSize& s : kSizes)
        if (std::strcmp(s.structure, structure) == 0) return s.size;
    return 0;
}

// offsetof(structure, field); SIZE_MAX for a pair not listed above.
PYHOST_API size_t pyhost_struct_offset(const char* structure, const char* field) {
    if (!structure || !field) return SIZE_MAX;
    for (const FieldOffset& f : kOffsets)
        if (std::strcmp(f.structure, structure) == 0 && std::strcmp(f.field, field) == 0) return f.offset;
    return SIZE_MAX;
}

// ---- sessions -------------------------------------------------------------------------

// Creates a Vulkan instance and device (the first discrete GPU, else the first device:
// lavapipe where there is no GPU; `device_filter`, when not NULL or empty, a substring of
// the device name) and a cloudsky context with `settings` (NULL: the preset defaults) for
// frames of width x height. `validation`: the Khronos validation layer, with its
// synchronization checks; its messages are kept (pyhost_validation_message).
// `weather_map_size` and `staging_bytes_per_frame` (0: the library's defaults) go to a
// chained csk_vk_weather_map_create_info, `layer_weather_maps` (0: none, one map for every
// layer) to a chained csk_vk_layer_weather_create_info's map_count. CSK_ERROR_SIZE_MISMATCH: a size outside
// 1..16384; CSK_ERROR_VULKAN: no usable device (the message says why); otherwise
// csk_vk_context_create's results. *out is NULL on error.
PYHOST_API int32_t pyhost_create(uint32_t width, uint32_t height, const csk_settings* settings, int validation,
                                 uint32_t frames_in_flight, const char* device_filter, uint32_t weather_map_size,
                                 uint64_t staging_bytes_per_frame, uint32_t layer_weather_maps, pyhost_session** out,
                                 char* error, size_t error_size) {
    if (!out) {
        put_error(error, error_size, "pyhost_create: out is NULL");
        return CSK_ERROR_INVALID_ARGUMENT;
    }
    *out = nullptr;
    if (width < 1 || width > kMaxSize || height < 1 || height > kMaxSize) {
        put_error(error, error_size,
                  "width and height must be 1..16384 (csk_view_create_info), not " + std::to_string(width) + "x" +
                      std::to_string(height));
        return CSK_ERROR_SIZE_MISMATCH;
    }
    std::unique_ptr<pyhost_session> s(new (std::nothrow) pyhost_session);
    if (!s) return CSK_ERROR_OUT_OF_HOST_MEMORY;
    s->width = width;
    s->height = height;
    host::VulkanOptions options;
    options.validation = validation != 0;
    options.synchronization = validation != 0;
    if (device_filter) options.device_filter = device_filter;
    std::string message;
    if (!s->vulkan.init(options, &message)) {
        put_error(error, error_size, "Vulkan setup failed: " + message);
        return CSK_ERROR_VULKAN;
    }
    s->device_name = std::string(s->vulkan.properties().deviceName) + " (" + s->vulkan.driver_description() + ")";
    csk_settings defaults{};
    s->session.reset(new (std::nothrow) host::CloudSession(s->vulkan));
    if (!s->session) return CSK_ERROR_OUT_OF_HOST_MEMORY;
    csk_vk_weather_map_create_info map{};
    map.type = CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO;
    map.map_size = weather_map_size;
    map.staging_bytes_per_frame = staging_bytes_per_frame;
    const bool chain_map = weather_map_size != 0 || staging_bytes_per_frame != 0;
    csk_vk_layer_weather_create_info layer_maps{};
    layer_maps.type = CSK_STRUCTURE_TYPE_VK_LAYER_WEATHER_CREATE_INFO;
    layer_maps.map_count = layer_weather_maps;
    const csk_result r = s->session->init(settings ? *settings : defaults, frames_in_flight, &message,
                                          [&](csk_vk_context_create_info& info) {
                                              const void* chain = nullptr;
                                              if (layer_weather_maps) {
                                                  layer_maps.next = chain;
                                                  chain = &layer_maps;
                                              }
                                              if (chain_map) {
                                                  map.next = chain;
                                                  chain = &map;
                                              }
                                              info.next = chain;
                                          });
    if (r != CSK_SUCCESS) {
        put_error(error, error_size, message);
        return r;
    }
    *out = s.release();
    return CSK_SUCCESS;
}

// Waits for the device, destroys the context, the images and the device. NULL is ignored.
PYHOST_API void pyhost_destroy(pyhost_session* s) { delete s; }

// The session's context, for the C API (csk_update_weather, csk_set_settings...).
PYHOST_API csk_context* pyhost_context(pyhost_session* s) { return s && s->session ? s->session->context() : nullptr; }

// The session's view: NULL until the first pyhost_render.
PYHOST_API csk_view* pyhost_view(pyhost_session* s) { return s && s->session ? s->session->view() : nullptr; }

// "llvmpipe (LLVM 15.0.6, 256 bits) (llvmpipe Mesa 22.3.6 (LLVM 15.0.6))"; valid while s lives.
PYHOST_API const char* pyhost_device_name(pyhost_session* s) { return s ? s->device_name.c_str() : ""; }

// Renders `frames` frames (frame k at time_s + k / fps, the camera at camera + velocity *
// k / fps; degrees; see host::FrameRequest), and copies the last frame's images, RGBA
// float, row after row from the top, into `color` (final linear HDR colour, alpha 1) and
// `cloud` (premultiplied cloud radiance, A = cloud opacity), width * height * 4 floats
// each; either may be NULL. `reset_history`: CSK_FRAME_RESET_HISTORY on the first frame;
// otherwise the frames continue the view's temporal history. The first call records the
// load-time generation (csk_vk_cmd_prepare) first, after any weather update staged since
// creation. Returns the first failing csk_result; on error the message names the call.
PYHOST_API int32_t pyhost_render(pyhost_session* s, const double camera[3], double yaw_deg, double pitch_deg,
                                 double fov_y_deg, double sun_azimuth_deg, double sun_elevation_deg, double time_s,
                                 double fps, const double velocity[3], uint32_t frames, int reset_history,
                                 float* color, float* cloud, char* error, size_t error_size) {
    if (!s || !s->session || !camera || !velocity) {
        put_error(error, error_size, "pyhost_render: a NULL pointer");
        return CSK_ERROR_INVALID_ARGUMENT;
    }
    if (frames < 1) {
        put_error(error, error_size, "frames must be at least 1");
        return CSK_ERROR_OUT_OF_RANGE;
    }
    std::string message;
    if (!s->prepared) {
        const csk_result r = s->session->prepare(nullptr, &message);
        if (r != CSK_SUCCESS) {
            put_error(error, error_size, message);
            return r;
        }
        s->prepared = true;
    }
    host::FrameRequest request;
    request.width = s->width;
    request.height = s->height;
    request.frames = frames;
    request.fps = fps;
    request.time_s = time_s;
    for (int i = 0; i < 3; ++i) {
        request.camera[size_t(i)] = camera[i];
        request.velocity[size_t(i)] = velocity[i];
    }
    request.pose.yaw_deg = yaw_deg;
    request.pose.pitch_deg = pitch_deg;
    request.pose.fov_y_deg = fov_y_deg;
    request.sun_azimuth_deg = sun_azimuth_deg;
    request.sun_elevation_deg = sun_elevation_deg;
    request.reset_history = reset_history != 0;
    request.read_back = color != nullptr || cloud != nullptr;
    host::FrameResult result;
    const csk_result r = s->session->render(request, &result, &message);
    if (r != CSK_SUCCESS) {
        put_error(error, error_size, message);
        return r;
    }
    const size_t floats = size_t(s->width) * s->height * 4;
    if (color && result.color.size() == floats) std::memcpy(color, result.color.data(), floats * sizeof(float));
    if (cloud && result.cloud.size() == floats) std::memcpy(cloud, result.cloud.data(), floats * sizeof(float));
    return CSK_SUCCESS;
}

// The context's log messages of level warning or error, oldest first (kept for the
// session's life): their number, and one's text (valid until the next call on s) and ID.
PYHOST_API uint32_t pyhost_log_count(pyhost_session* s) {
    return s && s->session ? uint32_t(s->session->log_messages().size()) : 0u;
}
PYHOST_API const char* pyhost_log_message(pyhost_session* s, uint32_t index, int32_t* out_id) {
    if (!s || !s->session || index >= s->session->log_messages().size()) return nullptr;
    const auto& entry = s->session->log_messages()[index];
    if (out_id) *out_id = int32_t(entry.first);
    return entry.second.c_str();
}

// The validation layer's messages (with validation on), oldest first.
PYHOST_API uint32_t pyhost_validation_count(pyhost_session* s) {
    return s ? uint32_t(s->vulkan.validation_messages().size()) : 0u;
}
PYHOST_API const char* pyhost_validation_message(pyhost_session* s, uint32_t index) {
    if (!s || index >= s->vulkan.validation_messages().size()) return nullptr;
    return s->vulkan.validation_messages()[index].c_str();
}

// ---- labels ---------------------------------------------------------------------------

// The sun's transmittance through the clouds at the camera (csk_reference_sun_transmittance,
// the CPU reference: the whole sun line through every layer, light steps of 12 m) for the
// view pyhost_render would render with these arguments and `settings`, under the weather map
// `texels` (map_size^2 RGBA8, as given to csk_update_weather; NULL: the seed's default map)
// moving at `drift` (csk_set_weather_drift). `threads`: the reference's worker threads (0:
// all). *out: 0..1, 0 where the planet hides the sun. Returns csk_reference_sun_transmittance's
// result; on error the message is csk_reference_last_error's.
PYHOST_API int32_t pyhost_sun_transmittance(const csk_settings* settings, const double camera[3], double yaw_deg,
                                            double pitch_deg, double fov_y_deg, double sun_azimuth_deg,
                                            double sun_elevation_deg, double time_s, uint32_t map_size,
                                            const uint8_t* texels, float drift, uint32_t threads, float* out,
                                            char* error, size_t error_size) {
    if (!settings || !camera || !out) {
        put_error(error, error_size, "pyhost_sun_transmittance: a NULL pointer");
        return CSK_ERROR_INVALID_ARGUMENT;
    }
    host::CameraPose pose;
    pose.yaw_deg = yaw_deg;
    pose.pitch_deg = pitch_deg;
    pose.fov_y_deg = fov_y_deg;
    const auto view = host::view_matrix(pose);
    const auto projection = host::projection_matrix(pose, 1.0);
    const auto sun = host::direction_from_angles(sun_azimuth_deg, sun_elevation_deg);
    csk_frame frame{};
    frame.type = CSK_STRUCTURE_TYPE_FRAME;
    for (int i = 0; i < 3; ++i) frame.camera_position[i] = camera[i];
    for (int i = 0; i < 16; ++i) frame.view_matrix[i] = view[size_t(i)];
    for (int i = 0; i < 16; ++i) frame.projection_matrix[i] = projection[size_t(i)];
    for (int i = 0; i < 3; ++i) frame.sun_direction[i] = float(sun[size_t(i)]);
    frame.time_s = time_s;
    csk_reference_weather weather{};
    weather.type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
    weather.map_size = map_size;
    weather.texels = texels;
    weather.drift = drift;
    csk_reference_options options{};
    options.threads = threads;
    if (texels) options.next = &weather;
    const csk_result r = csk_reference_sun_transmittance(settings, &frame, &options, 1, camera, out);
    if (r != CSK_SUCCESS) put_error(error, error_size, std::string("csk_reference_sun_transmittance: ") + csk_reference_last_error());
    return r;
}
