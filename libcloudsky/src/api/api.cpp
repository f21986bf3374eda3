// The C boundary: argument checks that need no GPU state, then the internal objects.
#include "../context.h"
#include "../core/raw_enum.h"
#include "../struct_chain.h"
#include "settings.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <cmath>

namespace {

// Before 1.0 layouts may change between minor versions: only our own major.minor. From 1.0
// on, any header of our major with a minor no newer than ours.
bool header_version_accepted(uint32_t version) {
    if (version == 0 || CSK_VERSION_MAJOR(version) != CSK_HEADER_VERSION_MAJOR) return false;
    if (CSK_HEADER_VERSION_MAJOR == 0) return CSK_VERSION_MINOR(version) == CSK_HEADER_VERSION_MINOR;
    return CSK_VERSION_MINOR(version) <= CSK_HEADER_VERSION_MINOR;
}

// Logging before a context exists goes to the create info's callback.
csk::Logger creation_logger(const csk_vk_context_create_info* info) {
    return info ? csk::Logger{info->log, info->log_user_data} : csk::Logger{};
}

} // namespace

extern "C" {

CSK_API uint32_t csk_get_version(void) {
    return CSK_HEADER_VERSION; // the library is built from the headers it ships
}

CSK_API const char* csk_result_to_string(csk_result result) {
    switch (result) {
    case CSK_SUCCESS: return "CSK_SUCCESS";
    case CSK_NOT_READY: return "CSK_NOT_READY";
    case CSK_NOT_AVAILABLE: return "CSK_NOT_AVAILABLE";
    case CSK_ERROR_INVALID_ARGUMENT: return "CSK_ERROR_INVALID_ARGUMENT";
    case CSK_ERROR_OUT_OF_RANGE: return "CSK_ERROR_OUT_OF_RANGE";
    case CSK_ERROR_UNSUPPORTED_FORMAT: return "CSK_ERROR_UNSUPPORTED_FORMAT";
    case CSK_ERROR_SIZE_MISMATCH: return "CSK_ERROR_SIZE_MISMATCH";
    case CSK_ERROR_UNSUPPORTED_DEVICE: return "CSK_ERROR_UNSUPPORTED_DEVICE";
    case CSK_ERROR_INCOMPATIBLE_VERSION: return "CSK_ERROR_INCOMPATIBLE_VERSION";
    case CSK_ERROR_INVALID_STATE: return "CSK_ERROR_INVALID_STATE";
    case CSK_ERROR_OUT_OF_HOST_MEMORY: return "CSK_ERROR_OUT_OF_HOST_MEMORY";
    case CSK_ERROR_OUT_OF_DEVICE_MEMORY: return "CSK_ERROR_OUT_OF_DEVICE_MEMORY";
    case CSK_ERROR_VULKAN: return "CSK_ERROR_VULKAN";
    default: return "CSK_RESULT_UNKNOWN";
    }
}

CSK_API csk_result csk_vk_context_create(const csk_vk_context_create_info* info, csk_context** out_context) {
    const csk::Logger log = creation_logger(info);
    if (out_context) *out_context = nullptr;
    if (!info || !out_context)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                        "csk_vk_context_create: info and out_context must not be NULL");
    if (!csk::has_type(*info, CSK_STRUCTURE_TYPE_VK_CONTEXT_CREATE_INFO))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "info->type is %u, expected CSK_STRUCTURE_TYPE_VK_CONTEXT_CREATE_INFO or 0",
                        csk::raw_enum(info->type));
    static const csk_structure_type extension_types[] = {CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO,
                                                         CSK_STRUCTURE_TYPE_VK_LAYER_WEATHER_CREATE_INFO};
    static const char* const extension_names[] = {"csk_vk_weather_map_create_info",
                                                  "csk_vk_layer_weather_create_info"};
    const void* extensions[2] = {};
    csk_result r = csk::check_chain_of(log, info->next, "info", "csk_vk_context_create_info", extension_types,
                                       extension_names, 2, extensions);
    if (r != CSK_SUCCESS) return r;
    csk::WeatherMapConfig weather;
    r = csk::weather_map_config(log, static_cast<const csk_vk_weather_map_create_info*>(extensions[0]),
                                static_cast<const csk_vk_layer_weather_create_info*>(extensions[1]), &weather);
    if (r != CSK_SUCCESS) return r;
    if (!header_version_accepted(info->header_version))
        return log.fail(CSK_ERROR_INCOMPATIBLE_VERSION, CSK_LOG_ID_INCOMPATIBLE_VERSION,
                        "the host was compiled against cloudsky headers %u.%u.%u; this library is %u.%u.%u and "
                        "accepts %s (pass CSK_HEADER_VERSION as header_version)",
                        CSK_VERSION_MAJOR(info->header_version), CSK_VERSION_MINOR(info->header_version),
                        CSK_VERSION_PATCH(info->header_version), CSK_HEADER_VERSION_MAJOR,
                        CSK_HEADER_VERSION_MINOR, CSK_HEADER_VERSION_PATCH,
                        CSK_HEADER_VERSION_MAJOR == 0 ? "headers of its own major.minor (before 1.0 layouts change)"
                                                      : "headers of its major with a minor no newer than its own");
    if (!info->instance || !info->physical_device || !info->device || !info->get_instance_proc_addr)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                        "info->instance, physical_device, device and get_instance_proc_addr are required");
    if (info->frames_in_flight > csk::kMaxFramesInFlight)
        return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_OUT_OF_RANGE,
                        "info->frames_in_flight is %u, valid range is 1..%u (0 = 2)", info->frames_in_flight,
                        csk::kMaxFramesInFlight);
    if (info->api_version != 0 && VK_API_VERSION_MAJOR(info->api_version) == 1 &&
        VK_API_VERSION_MINOR(info->api_version) < 1)
        return log.fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                        "info->api_version is below Vulkan 1.1, which cloudsky's shaders need");
    if (info->allocator && (!info->allocator->allocate != !info->allocator->free))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                        "info->allocator must set both allocate and free, or neither");
    if (info->memory_callbacks && (!info->memory_callbacks->allocate != !info->memory_callbacks->free))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                        "info->memory_callbacks must set both allocate and free, or neither");
    csk::Context* context = nullptr;
    r = csk::create_context(*info, weather, &context);
    if (r == CSK_SUCCESS) *out_context = reinterpret_cast<csk_context*>(context);
    return r;
}

CSK_API void csk_context_destroy(csk_context* context) {
    csk::destroy_context(reinterpret_cast<csk::Context*>(context));
}

CSK_API csk_result csk_set_settings(csk_context* context, const csk_settings* settings) {
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    csk::Problem problem;
    csk_settings effective;
    csk_result r = csk::validate_settings(settings, &effective, &problem);
    if (r != CSK_SUCCESS) return c.logger.fail(r, problem.id, "csk_set_settings: %s", problem.message);
    if (csk::look_partially_zeroed(*settings))
        c.logger.log(CSK_LOG_LEVEL_WARNING, CSK_LOG_ID_SETTINGS_LOOK_PARTIAL, csk::kLookPartiallyZeroed,
                     "csk_set_settings");
    std::lock_guard<std::mutex> lock(c.mutex);
    c.settings = effective;
    return CSK_SUCCESS;
}

CSK_API csk_result csk_get_settings(const csk_context* context, csk_settings* out_settings) {
    if (!context || !out_settings) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *const_cast<csk::Context*>(reinterpret_cast<const csk::Context*>(context));
    std::lock_guard<std::mutex> lock(c.mutex);
    *out_settings = c.settings;
    return CSK_SUCCESS;
}

CSK_API csk_result csk_view_create(csk_context* context, const csk_view_create_info* info, csk_view** out_view) {
    if (out_view) *out_view = nullptr;
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    if (!info || !out_view)
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                             "csk_view_create: info and out_view must not be NULL");
    if (!csk::has_type(*info, CSK_STRUCTURE_TYPE_VIEW_CREATE_INFO))
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                             "info->type is %u, expected CSK_STRUCTURE_TYPE_VIEW_CREATE_INFO or 0",
                             csk::raw_enum(info->type));
    const csk_structure_type extension_types[2] = {CSK_STRUCTURE_TYPE_VIEW_TIMINGS_CREATE_INFO,
                                                   CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW_CREATE_INFO};
    const char* const extension_names[2] = {"csk_view_timings_create_info", "csk_vk_cloud_shadow_create_info"};
    const void* extensions[2] = {};
    csk_result r = csk::check_chain_of(c.logger, info->next, "info", "csk_view_create_info", extension_types,
                                       extension_names, 2, extensions);
    if (r != CSK_SUCCESS) return r;
    uint32_t frames_kept = CSK_DEFAULT_FRAMES_KEPT;
    if (const auto* timings = static_cast<const csk_view_timings_create_info*>(extensions[0])) {
        if (timings->frames_kept > CSK_MAX_FRAMES_KEPT)
            return c.logger.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_OUT_OF_RANGE,
                                 "csk_view_timings_create_info.frames_kept is %u; valid range is 0..%u (0 = %u)",
                                 timings->frames_kept, CSK_MAX_FRAMES_KEPT, CSK_DEFAULT_FRAMES_KEPT);
        if (timings->frames_kept) frames_kept = timings->frames_kept;
    }
    csk::ShadowConfig shadow;
    const auto* shadow_info = static_cast<const csk_vk_cloud_shadow_create_info*>(extensions[1]);
    if (shadow_info) {
        csk::Problem problem;
        if (!csk::shadow_config_from(*shadow_info, &shadow, &problem))
            return c.logger.fail(CSK_ERROR_OUT_OF_RANGE, problem.id, "%s", problem.message);
    }
    if (info->width == 0 || info->height == 0 || info->width > csk::kMaxViewSize || info->height > csk::kMaxViewSize)
        return c.logger.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_VIEW_SIZE_OUT_OF_RANGE,
                             "view size %ux%u is outside 1..%u per side", info->width, info->height,
                             csk::kMaxViewSize);
    csk::View* view = nullptr;
    r = csk::create_view(c, *info, frames_kept, shadow_info ? &shadow : nullptr, &view);
    if (r == CSK_SUCCESS) *out_view = reinterpret_cast<csk_view*>(view);
    return r;
}

CSK_API csk_result csk_vk_view_get_cloud_shadow(const csk_view* view, const double camera_position[3],
                                                csk_vk_cloud_shadow* out_shadow) {
    if (!view) return CSK_ERROR_INVALID_ARGUMENT;
    const auto& v = *reinterpret_cast<const csk::View*>(view);
    const csk::Logger& log = v.context->logger;
    if (!camera_position || !out_shadow)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                        "csk_vk_view_get_cloud_shadow: camera_position and out_shadow must not be NULL");
    if (!csk::has_type(*out_shadow, CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "out_shadow->type is %u, expected CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW or 0",
                        csk::raw_enum(out_shadow->type));
    csk_result r = csk::check_chain(log, out_shadow->next, "out_shadow", "csk_vk_cloud_shadow");
    if (r != CSK_SUCCESS) return r;
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(camera_position[i]))
            return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_NOT_FINITE,
                            "csk_vk_view_get_cloud_shadow: camera_position[%d] is not finite", i);
    const csk::ShadowViewState& s = v.shadow;
    if (!s.enabled)
        return log.fail(CSK_ERROR_INVALID_STATE, CSK_LOG_ID_NO_CLOUD_SHADOW,
                        "csk_vk_view_get_cloud_shadow: the view was created without a csk_vk_cloud_shadow_create_info");
    csk_vk_cloud_shadow out{};
    out.type = CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW;
    out.image = s.map.image;
    out.view = s.map.view;
    out.format = VK_FORMAT_R16G16B16A16_SFLOAT;
    out.layout = VK_IMAGE_LAYOUT_GENERAL;
    out.cascade_count = s.config.cascades;
    out.resolution = s.config.resolution;
    out.ready = s.recorded ? 1u : 0u;
    out.margin = 1.5f / float(s.config.resolution);
    const glm::dvec3 camera(camera_position[0], camera_position[1], camera_position[2]);
    for (uint32_t c = 0; c < s.config.cascades; ++c) {
        out.extent_m[c] = float(csk::cascade_extent(s.config, c));
        if (!s.recorded || !s.cascades[c].written) continue;
        const glm::mat4 m(csk::shadow_from_camera(s.cascades[c], camera));
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) out.shadow_from_camera[c][col * 4 + row] = m[col][row];
    }
    out.frame_index = s.frame_index;
    *out_shadow = out;
    return CSK_SUCCESS;
}

CSK_API csk_result csk_view_resize(csk_view* view, uint32_t width, uint32_t height) {
    if (!view) return CSK_ERROR_INVALID_ARGUMENT;
    auto& v = *reinterpret_cast<csk::View*>(view);
    if (width == 0 || height == 0 || width > csk::kMaxViewSize || height > csk::kMaxViewSize)
        return v.context->logger.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_VIEW_SIZE_OUT_OF_RANGE,
                                      "csk_view_resize: %ux%u is outside 1..%u per side", width, height,
                                      csk::kMaxViewSize);
    return csk::resize_view(v, width, height);
}

CSK_API void csk_view_destroy(csk_view* view) {
    csk::destroy_view(reinterpret_cast<csk::View*>(view));
}

CSK_API csk_result csk_vk_cmd_prepare(csk_context* context, VkCommandBuffer command_buffer) {
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    if (!command_buffer)
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                             "csk_vk_cmd_prepare: command_buffer must not be NULL");
    return csk::record_prepare(c, command_buffer);
}

CSK_API csk_result csk_vk_prepare_submitted(csk_context* context) {
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    std::lock_guard<std::mutex> lock(c.mutex);
    if (c.init.prepare_first_serial != 0 && c.init.seed == c.settings.seed) c.init.confirmed = true;
    return CSK_SUCCESS;
}

CSK_API csk_result csk_vk_cmd_render(csk_context* context, VkCommandBuffer command_buffer, const csk_frame* frame) {
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    if (!command_buffer || !frame)
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                             "csk_vk_cmd_render: command_buffer and frame must not be NULL");
    return csk::record_frame(c, command_buffer, *frame);
}

CSK_API csk_result csk_update_weather(csk_context* context, const csk_weather_update* update) {
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    if (!update)
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "csk_update_weather: update is NULL");
    if (!csk::has_type(*update, CSK_STRUCTURE_TYPE_WEATHER_UPDATE))
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                             "update->type is %u, expected CSK_STRUCTURE_TYPE_WEATHER_UPDATE or 0",
                             csk::raw_enum(update->type));
    int map = csk::kAllMaps;
    csk_result r = csk::weather_update_target(c.logger, update->next, "update", "csk_weather_update",
                                              c.weather.map_count(), &map);
    if (r != CSK_SUCCESS) return r;
    std::lock_guard<std::mutex> lock(c.mutex);
    return c.weather.stage(c.env(), c.logger, *update, map);
}

CSK_API csk_result csk_set_weather_drift(csk_context* context, float wind_fraction) {
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    if (!(wind_fraction >= 0.0f && wind_fraction <= 4.0f))
        return c.logger.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_OUT_OF_RANGE,
                             "csk_set_weather_drift: wind_fraction is %g; valid range is 0..4", double(wind_fraction));
    std::lock_guard<std::mutex> lock(c.mutex);
    c.weather.set_drift(wind_fraction);
    return CSK_SUCCESS;
}

CSK_API csk_result csk_get_weather_state(const csk_context* context, csk_weather_state* out_state) {
    if (!context || !out_state) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *const_cast<csk::Context*>(reinterpret_cast<const csk::Context*>(context));
    if (!csk::has_type(*out_state, CSK_STRUCTURE_TYPE_WEATHER_STATE) || out_state->next) return CSK_ERROR_INVALID_ARGUMENT;
    std::lock_guard<std::mutex> lock(c.mutex);
    c.weather.state(out_state);
    return CSK_SUCCESS;
}

CSK_API csk_result csk_vk_cmd_update_weather(csk_context* context, VkCommandBuffer command_buffer,
                                             const csk_vk_weather_image_update* update) {
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    if (!command_buffer || !update)
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                             "csk_vk_cmd_update_weather: command_buffer and update must not be NULL");
    if (csk::raw_enum(update->type) != CSK_STRUCTURE_TYPE_VK_WEATHER_IMAGE_UPDATE)
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                             "update->type is %u, expected CSK_STRUCTURE_TYPE_VK_WEATHER_IMAGE_UPDATE",
                             csk::raw_enum(update->type));
    int map = csk::kAllMaps;
    csk_result r = csk::weather_update_target(c.logger, update->next, "update", "csk_vk_weather_image_update",
                                              c.weather.map_count(), &map);
    if (r != CSK_SUCCESS) return r;
    return csk::record_weather_image_update(c, command_buffer, *update, map);
}

namespace {

csk_result check_timings_struct(const csk::Logger& log, const csk_timings* out) {
    if (!csk::has_type(*out, CSK_STRUCTURE_TYPE_TIMINGS))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "out_timings->type is %u, expected CSK_STRUCTURE_TYPE_TIMINGS or 0", csk::raw_enum(out->type));
    return csk::check_chain(log, out->next, "out_timings", "csk_timings");
}

} // namespace

CSK_API csk_result csk_get_prepare_timings(const csk_context* context, csk_timings* out_timings) {
    if (!context || !out_timings) return CSK_ERROR_INVALID_ARGUMENT;
    const auto& c = *reinterpret_cast<const csk::Context*>(context);
    csk_result r = check_timings_struct(c.logger, out_timings);
    return r == CSK_SUCCESS ? c.init.prepare_timeline.read_newest(c.device, out_timings) : r;
}

CSK_API csk_result csk_view_get_timings(const csk_view* view, csk_timings* out_timings) {
    if (!view || !out_timings) return CSK_ERROR_INVALID_ARGUMENT;
    const auto& v = *reinterpret_cast<const csk::View*>(view);
    csk_result r = check_timings_struct(v.context->logger, out_timings);
    return r == CSK_SUCCESS ? v.timeline.read_newest(v.context->device, out_timings) : r;
}

CSK_API csk_result csk_view_get_frame_timings(const csk_view* view, uint64_t frame_index, csk_timings* out_timings) {
    if (!view || !out_timings) return CSK_ERROR_INVALID_ARGUMENT;
    const auto& v = *reinterpret_cast<const csk::View*>(view);
    csk_result r = check_timings_struct(v.context->logger, out_timings);
    if (r != CSK_SUCCESS) return r;
    // A frame no longer held is an answer, not a mistake: no log (a reader thread that falls
    // behind would flood it).
    return v.timeline.read_frame(v.context->device, frame_index, out_timings);
}

CSK_API csk_result csk_get_memory_usage(const csk_context* context, csk_memory_usage* out_usage) {
    if (!context || !out_usage) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *const_cast<csk::Context*>(reinterpret_cast<const csk::Context*>(context));
    if (!csk::has_type(*out_usage, CSK_STRUCTURE_TYPE_MEMORY_USAGE))
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                             "out_usage->type is %u, expected CSK_STRUCTURE_TYPE_MEMORY_USAGE or 0",
                             csk::raw_enum(out_usage->type));
    csk_result r = csk::check_chain(c.logger, out_usage->next, "out_usage", "csk_memory_usage");
    if (r != CSK_SUCCESS) return r;
    std::lock_guard<std::mutex> lock(c.mutex);
    out_usage->gpu_noise_bytes = c.noise.gpu_bytes() + c.atmosphere.gpu_bytes();
    out_usage->gpu_weather_bytes = c.weather.gpu_bytes();
    out_usage->gpu_view_bytes = 0;
    for (const csk::View* v = c.views; v; v = v->next_view)
        out_usage->gpu_view_bytes += v->atmosphere.gpu_bytes() + v->clouds.gpu_bytes() + v->temporal.gpu_bytes() +
                                     v->shadow.gpu_bytes() + v->layer_shadow.gpu_bytes() +
                                     v->timeline.gpu_bytes();
    out_usage->gpu_bytes = c.device.allocated_bytes.load();
    out_usage->gpu_allocation_count = c.device.allocation_count.load();
    out_usage->host_bytes = c.host.bytes_in_use();
    return CSK_SUCCESS;
}

} // extern "C"
