// Context and view lifetime (device checks, the passes' resources, per-view resources) and
// the initialisation of shared content.
#include "context.h"

#include <cstdlib>
#include <cstring>
#include <utility>

#include "api/settings.h"

namespace csk {
namespace {

static_assert(kMaxFramesInFlight <= 8, "vk::Timeline holds 8 slots");

bool has_features(const vk::Device& d, VkFormat format, VkFormatFeatureFlags features) {
    VkFormatProperties props{};
    d.fn.vkGetPhysicalDeviceFormatProperties(d.physical_device, format, &props);
    return (props.optimalTilingFeatures & features) == features;
}

csk_result check_device(Context& c, const csk_vk_context_create_info& info) {
    const vk::Device& d = c.device;
    const Logger& log = c.logger;
    if (VK_API_VERSION_MAJOR(d.properties.apiVersion) == 1 && VK_API_VERSION_MINOR(d.properties.apiVersion) < 1)
        return log.fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                        "the device supports Vulkan %u.%u; cloudsky needs 1.1",
                        VK_API_VERSION_MAJOR(d.properties.apiVersion), VK_API_VERSION_MINOR(d.properties.apiVersion));
    uint32_t family_count = 0;
    d.fn.vkGetPhysicalDeviceQueueFamilyProperties(d.physical_device, &family_count, nullptr);
    VkQueueFamilyProperties families[64];
    if (family_count > 64) family_count = 64;
    d.fn.vkGetPhysicalDeviceQueueFamilyProperties(d.physical_device, &family_count, families);
    if (info.queue_family_index >= family_count)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NO_SUCH_QUEUE_FAMILY,
                        "queue_family_index %u does not exist (the device has %u families)", info.queue_family_index,
                        family_count);
    const VkQueueFamilyProperties& family = families[info.queue_family_index];
    if (!(family.queueFlags & VK_QUEUE_COMPUTE_BIT))
        return log.fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                        "queue family %u does not support compute", info.queue_family_index);
    c.device.timestamp_valid_bits = family.timestampValidBits;
    c.device.queue_flags = family.queueFlags;

    const VkFormatFeatureFlags volume_features = VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT |
                                                 VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT |
                                                 VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
    if (!has_features(d, VK_FORMAT_R8G8B8A8_UNORM, volume_features) ||
        !has_features(d, VK_FORMAT_R8G8B8A8_UINT, VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT))
        return log.fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                        "R8G8B8A8_UNORM lacks storage + filtered sampling or R8G8B8A8_UINT storage, "
                        "needed for the noise volumes");
    if (!has_features(d, VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT))
        return log.fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                        "R16G16B16A16_SFLOAT lacks storage image support");
    return CSK_SUCCESS;
}

} // namespace

csk_result create_context(const csk_vk_context_create_info& info, const WeatherMapConfig& weather, Context** out) {
    HostMemory host(info.allocator);
    Context* c = host.create<Context>();
    Logger logger{info.log, info.log_user_data};
    if (!c) return logger.fail(CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_LOG_ID_OUT_OF_HOST_MEMORY, "out of host memory");
    c->host = host;
    c->logger = logger;
    c->frames_in_flight = info.frames_in_flight ? info.frames_in_flight : 2;
    c->queue_family_index = info.queue_family_index;

    Problem problem;
    csk_settings defaults{};
    const csk_settings* requested = info.settings;
    if (!requested) {
        csk_settings_default(CSK_PRESET_DEFAULT, &defaults);
        requested = &defaults;
    }
    csk_result r = validate_settings(requested, &c->settings, &problem);
    if (r != CSK_SUCCESS) {
        c->logger.log(CSK_LOG_LEVEL_ERROR, problem.id, "%s", problem.message);
        destroy_context(c);
        return r;
    }
    if (look_partially_zeroed(*requested))
        c->logger.log(CSK_LOG_LEVEL_WARNING, CSK_LOG_ID_SETTINGS_LOOK_PARTIAL, kLookPartiallyZeroed,
                      "csk_vk_context_create");
    c->init.seed = c->settings.seed;

    vk::Device& d = c->device;
    d.instance = info.instance;
    d.physical_device = info.physical_device;
    d.device = info.device;
    d.allocator = info.vk_allocator;
    d.api_version = info.api_version ? info.api_version : VK_API_VERSION_1_1;
    if (info.memory_callbacks) d.memory_callbacks = *info.memory_callbacks;
    d.logger = &c->logger;
    if (const char* missing =
            d.fn.load(info.get_instance_proc_addr, info.get_device_proc_addr, info.instance, info.device)) {
        c->logger.log(CSK_LOG_LEVEL_ERROR, CSK_LOG_ID_FUNCTION_NOT_LOADED, "could not load %s from the host's Vulkan",
                      missing);
        destroy_context(c);
        return CSK_ERROR_UNSUPPORTED_DEVICE;
    }
    d.fn.vkGetPhysicalDeviceProperties(d.physical_device, &d.properties);
    d.fn.vkGetPhysicalDeviceMemoryProperties(d.physical_device, &d.memory_properties);
    c->frame_params_in_storage_buffer = d.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    c->batching_device = d.properties.deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU;
    if (const char* batching = std::getenv("CLOUDSKY_FETCH_BATCHING")) {
        const bool on = std::strcmp(batching, "on") == 0;
        if (on || std::strcmp(batching, "off") == 0) {
            c->fetch_batching = on ? Context::FetchBatching::On : Context::FetchBatching::Off;
            c->logger.log(CSK_LOG_LEVEL_INFO, CSK_LOG_ID_ENVIRONMENT_OVERRIDE, "CLOUDSKY_FETCH_BATCHING=%s", batching);
        } else {
            c->logger.log(CSK_LOG_LEVEL_WARNING, CSK_LOG_ID_ENVIRONMENT_OVERRIDE,
                          "CLOUDSKY_FETCH_BATCHING=%s ignored: it takes on or off", batching);
        }
    }

    if (const char* tile = std::getenv("CLOUDSKY_SKY_TILE")) {
        if (std::strcmp(tile, "1") == 0 || std::strcmp(tile, "2") == 0 || std::strcmp(tile, "4") == 0) {
            c->sky_tile = uint32_t(tile[0] - '0');
            c->logger.log(CSK_LOG_LEVEL_INFO, CSK_LOG_ID_ENVIRONMENT_OVERRIDE, "CLOUDSKY_SKY_TILE=%s", tile);
        } else {
            c->logger.log(CSK_LOG_LEVEL_WARNING, CSK_LOG_ID_ENVIRONMENT_OVERRIDE,
                          "CLOUDSKY_SKY_TILE=%s ignored: it takes 1, 2 or 4", tile);
        }
    }

    c->staged_temporal = false; // measured slower on an H100 too (context.h)
    c->march_parts = c->batching_device;
    c->layer_shadow_map = c->batching_device;
    for (auto [name, value] : {std::pair<const char*, bool*>{"CLOUDSKY_TEMPORAL_STAGING", &c->staged_temporal},
                               std::pair<const char*, bool*>{"CLOUDSKY_MARCH_PARTS", &c->march_parts},
                               std::pair<const char*, bool*>{"CLOUDSKY_LAYER_SHADOW_MAP", &c->layer_shadow_map},
                               std::pair<const char*, bool*>{"CLOUDSKY_LIGHT_SHAFTS", &c->light_shafts},
                               std::pair<const char*, bool*>{"CLOUDSKY_COLUMN_INCIDENCE", &c->column_incidence}}) {
        const char* setting = std::getenv(name);
        if (!setting) continue;
        const bool on = std::strcmp(setting, "on") == 0;
        if (on || std::strcmp(setting, "off") == 0) {
            *value = on;
            c->logger.log(CSK_LOG_LEVEL_INFO, CSK_LOG_ID_ENVIRONMENT_OVERRIDE, "%s=%s", name, setting);
        } else {
            c->logger.log(CSK_LOG_LEVEL_WARNING, CSK_LOG_ID_ENVIRONMENT_OVERRIDE, "%s=%s ignored: it takes on or off",
                          name, setting);
        }
    }
    if (const char* batch = std::getenv("CLOUDSKY_LIGHT_BATCH")) {
        if (std::strcmp(batch, "4") == 0 || std::strcmp(batch, "8") == 0) {
            c->light_batch = uint32_t(batch[0] - '0');
            c->logger.log(CSK_LOG_LEVEL_INFO, CSK_LOG_ID_ENVIRONMENT_OVERRIDE, "CLOUDSKY_LIGHT_BATCH=%s", batch);
        } else {
            c->logger.log(CSK_LOG_LEVEL_WARNING, CSK_LOG_ID_ENVIRONMENT_OVERRIDE,
                          "CLOUDSKY_LIGHT_BATCH=%s ignored: it takes 4 or 8", batch);
        }
    }

    r = check_device(*c, info);
    if (r == CSK_SUCCESS) {
        VkPipelineCacheCreateInfo cache_info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
        VkResult vr = d.fn.vkCreatePipelineCache(d.device, &cache_info, d.allocator, &c->pipeline_cache);
        if (vr != VK_SUCCESS) r = vk::vulkan_failure(d, vr, "vkCreatePipelineCache", "context");
    }
    const PassEnvironment env = c->env();
    if (r == CSK_SUCCESS) r = c->noise.create(env);
    if (r == CSK_SUCCESS) r = c->weather.create(env, weather);
    if (r == CSK_SUCCESS) r = c->atmosphere.create(env);
    if (r == CSK_SUCCESS) r = c->clouds.create(env);
    if (r == CSK_SUCCESS) r = c->temporal.create(env);
    if (r == CSK_SUCCESS) r = c->shadow.create(env);
    if (r == CSK_SUCCESS) r = c->init.prepare_timeline.create(d, c->host, 1, true, "prepare completion marker");
    if (r != CSK_SUCCESS) {
        destroy_context(c);
        return r;
    }
    c->logger.log(CSK_LOG_LEVEL_INFO, CSK_LOG_ID_CONTEXT_CREATED,
                  "cloudsky context on %s: %u frames in flight, %.1f MiB of GPU memory", d.properties.deviceName,
                  c->frames_in_flight, double(d.allocated_bytes.load()) / (1024.0 * 1024.0));
    *out = c;
    return CSK_SUCCESS;
}

void destroy_context(Context* c) {
    if (!c) return;
    while (c->views) destroy_view(c->views);
    const vk::Device& d = c->device;
    if (d.device && d.fn.vkDestroyPipeline) {
        const PassEnvironment env = c->env();
        c->shadow.destroy(env);
        c->temporal.destroy(env);
        c->clouds.destroy(env);
        c->atmosphere.destroy(env);
        c->weather.destroy(env);
        c->noise.destroy(env);
        c->init.prepare_timeline.destroy(d, c->host);
        if (c->pipeline_cache) d.fn.vkDestroyPipelineCache(d.device, c->pipeline_cache, d.allocator);
    }
    HostMemory host = c->host;
    host.destroy(c);
}

csk_result create_view(Context& c, const csk_view_create_info& info, uint32_t frames_kept,
                       const ShadowConfig* shadow, View** out) {
    View* v = c.host.create<View>();
    if (!v) return c.logger.fail(CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_LOG_ID_OUT_OF_HOST_MEMORY, "out of host memory");
    v->context = &c;
    v->width = info.width;
    v->height = info.height;
    csk_result r = c.atmosphere.create_view(c.env(), &v->atmosphere);
    if (r == CSK_SUCCESS) r = c.clouds.create_view(c.env(), &v->clouds);
    if (r == CSK_SUCCESS) r = c.temporal.create_view(c.env(), &v->temporal);
    if (r == CSK_SUCCESS && shadow) r = c.shadow.create_view(c.env(), *shadow, &v->shadow);
    if (r == CSK_SUCCESS) r = c.shadow.create_view(c.env(), layer_shadow_config(), &v->layer_shadow);
    if (r == CSK_SUCCESS) r = v->timeline.create(c.device, c.host, c.frames_in_flight, true, "view completion marker",
                                                     frames_kept);
    if (r == CSK_SUCCESS) r = create_temporal_images(c, *v);
    if (r != CSK_SUCCESS) {
        destroy_view(v);
        return r;
    }
    std::lock_guard<std::mutex> lock(c.mutex);
    v->next_view = c.views;
    c.views = v;
    *out = v;
    return CSK_SUCCESS;
}

csk_result create_temporal_images(Context& c, View& v) {
    bool temporal = false;
    {
        std::lock_guard<std::mutex> lock(c.mutex);
        temporal = c.settings.temporal_pattern != CSK_TEMPORAL_PATTERN_OFF;
    }
    return temporal ? c.temporal.ensure_images(c.env(), v.temporal, v.width, v.height) : CSK_SUCCESS;
}

csk_result resize_view(View& v, uint32_t width, uint32_t height) {
    if (v.width == width && v.height == height) return CSK_SUCCESS;
    Context& c = *v.context;
    // The host waited for the view's frames: its images at the old size may go now (a frame
    // that finds none, after a failure here or a change to a temporal pattern, makes them).
    c.temporal.destroy_images(c.env(), v.temporal);
    v.width = width;
    v.height = height;
    return create_temporal_images(c, v);
}

void destroy_view(View* v) {
    if (!v) return;
    Context& c = *v->context;
    {
        std::lock_guard<std::mutex> lock(c.mutex);
        for (View** link = &c.views; *link; link = &(*link)->next_view) {
            if (*link == v) {
                *link = v->next_view;
                break;
            }
        }
    }
    {
        std::lock_guard<std::mutex> lock(c.mutex);
        c.weather.forget_consumer(&v->timeline);
    }
    v->timeline.destroy(c.device, c.host);
    c.shadow.destroy_view(c.env(), v->shadow);
    c.shadow.destroy_view(c.env(), v->layer_shadow);
    c.temporal.destroy_view(c.env(), v->temporal);
    c.clouds.destroy_view(c.env(), v->clouds);
    c.atmosphere.destroy_view(c.env(), v->atmosphere);
    c.host.destroy(v);
}

bool initialisation_pending(Context& c) {
    Initialisation& init = c.init;
    if (init.seed != c.settings.seed) { // new content: earlier recordings do not count
        init.seed = c.settings.seed;
        init.confirmed = false;
        init.prepare_first_serial = 0;
        init.last_prepare_generated = false; // it generated another seed's content
        for (View* v = c.views; v; v = v->next_view) v->init_first_serial = 0;
    }
    if (init.confirmed) return false;
    // Every recording of a timeline since its first one of this content recorded it too, so
    // any finished recording from that one on proves the content exists.
    if (init.prepare_first_serial && init.prepare_timeline.has_completed(init.prepare_first_serial))
        init.confirmed = true;
    for (View* v = c.views; v && !init.confirmed; v = v->next_view)
        if (v->init_first_serial && v->timeline.has_completed(v->init_first_serial)) init.confirmed = true;
    return !init.confirmed;
}

void record_initialisation(Context& c, VkCommandBuffer cmd, vk::Recording& timing, uint32_t seed) {
    const PassEnvironment env = c.env();
    c.noise.record(env, cmd, timing, seed);
    if (c.weather.default_weather()) c.weather.record_generation(env, cmd, timing, seed);
    c.atmosphere.record_tables(env, cmd, timing);
    c.clouds.record_initialisation(env, cmd);
    c.shadow.record_initialisation(env, cmd);
}

} // namespace csk
