// The C boundary: argument checks that need no GPU state, then the internal objects.
#include "../context.h"
#include "../core/raw_enum.h"
#include "settings.h"

#include <cloudsky/cloudsky_vulkan.h>

namespace {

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
    if (info->next)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE, "info->next must be NULL");
    if (CSK_VERSION_MAJOR(info->header_version) != CSK_HEADER_VERSION_MAJOR || info->header_version == 0)
        return log.fail(CSK_ERROR_INCOMPATIBLE_VERSION, CSK_LOG_ID_INCOMPATIBLE_VERSION,
                        "the host was compiled against cloudsky headers %u.%u.%u; this library is %u.%u.%u "
                        "(pass CSK_HEADER_VERSION as header_version)",
                        CSK_VERSION_MAJOR(info->header_version), CSK_VERSION_MINOR(info->header_version),
                        CSK_VERSION_PATCH(info->header_version), CSK_HEADER_VERSION_MAJOR,
                        CSK_HEADER_VERSION_MINOR, CSK_HEADER_VERSION_PATCH);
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
    csk::Context* context = nullptr;
    csk_result r = csk::create_context(*info, &context);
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
    c.settings = effective;
    return CSK_SUCCESS;
}

CSK_API csk_result csk_get_settings(const csk_context* context, csk_settings* out_settings) {
    if (!context || !out_settings) return CSK_ERROR_INVALID_ARGUMENT;
    *out_settings = reinterpret_cast<const csk::Context*>(context)->settings;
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
    if (info->next)
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE, "info->next must be NULL");
    if (info->width == 0 || info->height == 0 || info->width > csk::kMaxViewSize || info->height > csk::kMaxViewSize)
        return c.logger.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_VIEW_SIZE_OUT_OF_RANGE,
                             "view size %ux%u is outside 1..%u per side", info->width, info->height,
                             csk::kMaxViewSize);
    csk::View* view = nullptr;
    csk_result r = csk::create_view(c, *info, &view);
    if (r == CSK_SUCCESS) *out_view = reinterpret_cast<csk_view*>(view);
    return r;
}

CSK_API void csk_view_destroy(csk_view* view) {
    csk::destroy_view(reinterpret_cast<csk::View*>(view));
}

CSK_API csk_result csk_vk_cmd_render(csk_context* context, VkCommandBuffer command_buffer, const csk_frame* frame) {
    if (!context) return CSK_ERROR_INVALID_ARGUMENT;
    auto& c = *reinterpret_cast<csk::Context*>(context);
    if (!command_buffer || !frame)
        return c.logger.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER,
                             "csk_vk_cmd_render: command_buffer and frame must not be NULL");
    return csk::record_frame(c, command_buffer, *frame);
}

CSK_API csk_result csk_view_get_timings(const csk_view* view, csk_timings* out_timings) {
    if (!view || !out_timings) return CSK_ERROR_INVALID_ARGUMENT;
    if (!csk::has_type(*out_timings, CSK_STRUCTURE_TYPE_TIMINGS)) return CSK_ERROR_INVALID_ARGUMENT;
    return csk::read_timings(*reinterpret_cast<const csk::View*>(view), out_timings);
}

CSK_API csk_result csk_get_memory_usage(const csk_context* context, csk_memory_usage* out_usage) {
    if (!context || !out_usage) return CSK_ERROR_INVALID_ARGUMENT;
    if (!csk::has_type(*out_usage, CSK_STRUCTURE_TYPE_MEMORY_USAGE)) return CSK_ERROR_INVALID_ARGUMENT;
    const auto& c = *reinterpret_cast<const csk::Context*>(context);
    out_usage->gpu_noise_bytes = c.noise_bytes();
    out_usage->gpu_weather_bytes = c.weather.bytes;
    out_usage->gpu_view_bytes = 0;
    for (const csk::View* v = c.views; v; v = v->next_view) out_usage->gpu_view_bytes += v->gpu_bytes();
    out_usage->gpu_bytes = out_usage->gpu_noise_bytes + out_usage->gpu_weather_bytes + out_usage->gpu_view_bytes +
                           c.unused_cloud_target.bytes;
    out_usage->host_bytes = c.host.bytes_in_use();
    return CSK_SUCCESS;
}

} // extern "C"
