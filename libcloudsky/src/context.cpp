// Context and view lifetime: device checks, shared resources, per-view resources.
#include "context.h"

#include "api/settings.h"
#include "vk/vk_pipeline.h"

#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_noise_base.h"
#include "cloudsky_spirv/csk_spv_noise_detail.h"
#include "cloudsky_spirv/csk_spv_weather.h"

#include <cstring>

namespace csk {
namespace {

template <size_t N> vk::ShaderCode code(const uint32_t (&words)[N]) {
    return {words, sizeof(words)};
}

const VkFormat kColorFormats[] = {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT,
                                  VK_FORMAT_R8G8B8A8_UNORM};
const VkFormat kCloudFormats[] = {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT};

bool has_features(const vk::Device& d, VkFormat format, VkFormatFeatureFlags features) {
    VkFormatProperties props{};
    d.fn.vkGetPhysicalDeviceFormatProperties(d.physical_device, format, &props);
    return (props.optimalTilingFeatures & features) == features;
}

csk_result check_device(Context& c, const csk_vk_context_create_info& info) {
    const vk::Device& d = c.device;
    const Logger& log = c.logger;
    if (VK_API_VERSION_MAJOR(d.properties.apiVersion) == 1 &&
        VK_API_VERSION_MINOR(d.properties.apiVersion) < 1)
        return log.fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                        "the device supports Vulkan %u.%u; cloudsky needs 1.1",
                        VK_API_VERSION_MAJOR(d.properties.apiVersion),
                        VK_API_VERSION_MINOR(d.properties.apiVersion));
    uint32_t family_count = 0;
    d.fn.vkGetPhysicalDeviceQueueFamilyProperties(d.physical_device, &family_count, nullptr);
    VkQueueFamilyProperties families[64];
    if (family_count > 64) family_count = 64;
    d.fn.vkGetPhysicalDeviceQueueFamilyProperties(d.physical_device, &family_count, families);
    if (info.queue_family_index >= family_count)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                        "queue_family_index %u does not exist (the device has %u families)",
                        info.queue_family_index, family_count);
    const VkQueueFamilyProperties& family = families[info.queue_family_index];
    if (!(family.queueFlags & VK_QUEUE_COMPUTE_BIT))
        return log.fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                        "queue family %u does not support compute", info.queue_family_index);
    c.device.timestamp_valid_bits = family.timestampValidBits;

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
    for (uint32_t i = 0; i < uint32_t(ColorFormat::Count); ++i)
        c.color_format_supported[i] = has_features(d, kColorFormats[i], VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT);
    for (uint32_t i = 0; i < uint32_t(CloudFormat::Count); ++i)
        c.cloud_format_supported[i] = has_features(d, kCloudFormats[i], VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT);
    return CSK_SUCCESS;
}

csk_result create_shared_images(Context& c) {
    const vk::Device& d = c.device;
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    // Sampled as UNORM, written through a UINT view: the generation passes round each texel
    // themselves. A float stored into a UNORM image may be truncated instead of rounded (the
    // NVIDIA driver does), which biases every texel by half a step (docs/validation.md).
    const VkFormat sampled = VK_FORMAT_R8G8B8A8_UNORM, written = VK_FORMAT_R8G8B8A8_UINT;
    csk_result r = vk::create_image(d, VK_IMAGE_TYPE_3D, sampled,
                                    {CSK_BASE_NOISE_SIZE, CSK_BASE_NOISE_SIZE, CSK_BASE_NOISE_SIZE},
                                    usage, "base noise", &c.base_noise, written);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_3D, sampled,
                             {CSK_DETAIL_NOISE_SIZE, CSK_DETAIL_NOISE_SIZE, CSK_DETAIL_NOISE_SIZE},
                             usage, "detail noise", &c.detail_noise, written);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_2D, sampled, {CSK_WEATHER_SIZE, CSK_WEATHER_SIZE, 1}, usage,
                             "weather map", &c.weather, written);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_2D, VK_FORMAT_R16G16B16A16_SFLOAT, {1, 1, 1},
                             VK_IMAGE_USAGE_STORAGE_BIT, "unused cloud target", &c.unused_cloud_target);
    if (r != CSK_SUCCESS) return r;

    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = VK_FILTER_LINEAR;
    sampler.minFilter = VK_FILTER_LINEAR;
    sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    sampler.maxLod = 0.0f;
    VkResult vr = d.fn.vkCreateSampler(d.device, &sampler, d.allocator, &c.sampler);
    return vr == VK_SUCCESS ? CSK_SUCCESS : vk::vulkan_failure(d, vr, "vkCreateSampler", "noise sampler");
}

csk_result create_generation_passes(Context& c) {
    const vk::Device& d = c.device;
    VkDescriptorSetLayoutBinding binding{CSK_BINDING_GEN_TARGET, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1,
                                         VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.bindingCount = 1;
    set_info.pBindings = &binding;
    VkResult r = d.fn.vkCreateDescriptorSetLayout(d.device, &set_info, d.allocator, &c.gen_set_layout);
    if (r != VK_SUCCESS) return vk::vulkan_failure(d, r, "vkCreateDescriptorSetLayout", "generation");

    VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::GenPushConstants)};
    VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &c.gen_set_layout;
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push;
    r = d.fn.vkCreatePipelineLayout(d.device, &layout_info, d.allocator, &c.gen_pipeline_layout);
    if (r != VK_SUCCESS) return vk::vulkan_failure(d, r, "vkCreatePipelineLayout", "generation");

    VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 3};
    VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = 3;
    pool_info.poolSizeCount = 1;
    pool_info.pPoolSizes = &pool_size;
    r = d.fn.vkCreateDescriptorPool(d.device, &pool_info, d.allocator, &c.gen_pool);
    if (r != VK_SUCCESS) return vk::vulkan_failure(d, r, "vkCreateDescriptorPool", "generation");
    VkDescriptorSetLayout layouts[3] = {c.gen_set_layout, c.gen_set_layout, c.gen_set_layout};
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = c.gen_pool;
    alloc.descriptorSetCount = 3;
    alloc.pSetLayouts = layouts;
    r = d.fn.vkAllocateDescriptorSets(d.device, &alloc, c.gen_sets);
    if (r != VK_SUCCESS) return vk::vulkan_failure(d, r, "vkAllocateDescriptorSets", "generation");

    const vk::Image* targets[3] = {&c.base_noise, &c.detail_noise, &c.weather};
    VkDescriptorImageInfo images[3];
    VkWriteDescriptorSet writes[3];
    for (int i = 0; i < 3; ++i) {
        images[i] = {VK_NULL_HANDLE, targets[i]->storage_view, VK_IMAGE_LAYOUT_GENERAL};
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = c.gen_sets[i];
        writes[i].dstBinding = CSK_BINDING_GEN_TARGET;
        writes[i].descriptorCount = 1;
        writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
        writes[i].pImageInfo = &images[i];
    }
    d.fn.vkUpdateDescriptorSets(d.device, 3, writes, 0, nullptr);

    const vk::ShaderCode shaders[3] = {code(csk_spv_noise_base), code(csk_spv_noise_detail),
                                       code(csk_spv_weather)};
    const char* names[3] = {"base noise generation", "detail noise generation", "weather generation"};
    for (int i = 0; i < 3; ++i) {
        VkShaderModule module = VK_NULL_HANDLE;
        csk_result cr = vk::create_shader_module(d, shaders[i], names[i], &module);
        if (cr != CSK_SUCCESS) return cr;
        cr = vk::create_compute_pipeline(d, c.pipeline_cache, module, c.gen_pipeline_layout, 0, names[i],
                                         &c.gen_pipelines[i]);
        d.fn.vkDestroyShaderModule(d.device, module, d.allocator);
        if (cr != CSK_SUCCESS) return cr;
    }
    return CSK_SUCCESS;
}

csk_result create_cloud_pass(Context& c) {
    const vk::Device& d = c.device;
    const VkShaderStageFlags stage = VK_SHADER_STAGE_COMPUTE_BIT;
    VkDescriptorSetLayoutBinding bindings[] = {
        {CSK_BINDING_FRAME_UNIFORMS, c.frame_params_descriptor_type(), 1, stage, nullptr},
        {CSK_BINDING_BASE_NOISE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_DETAIL_NOISE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_WEATHER, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_OUT_COLOR, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_OUT_CLOUD, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
    };
    VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.bindingCount = uint32_t(sizeof bindings / sizeof bindings[0]);
    set_info.pBindings = bindings;
    VkResult r = d.fn.vkCreateDescriptorSetLayout(d.device, &set_info, d.allocator, &c.cloud_set_layout);
    if (r != VK_SUCCESS) return vk::vulkan_failure(d, r, "vkCreateDescriptorSetLayout", "cloud pass");
    VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &c.cloud_set_layout;
    r = d.fn.vkCreatePipelineLayout(d.device, &layout_info, d.allocator, &c.cloud_pipeline_layout);
    if (r != VK_SUCCESS) return vk::vulkan_failure(d, r, "vkCreatePipelineLayout", "cloud pass");

    const vk::ShaderCode with_uniform_buffer[3][2] = {
        {code(csk_spv_clouds_rgba16f_rgba16f_ubo), code(csk_spv_clouds_rgba16f_rgba32f_ubo)},
        {code(csk_spv_clouds_rgba32f_rgba16f_ubo), code(csk_spv_clouds_rgba32f_rgba32f_ubo)},
        {code(csk_spv_clouds_rgba8_rgba16f_ubo), code(csk_spv_clouds_rgba8_rgba32f_ubo)},
    };
    const vk::ShaderCode with_storage_buffer[3][2] = {
        {code(csk_spv_clouds_rgba16f_rgba16f_ssbo), code(csk_spv_clouds_rgba16f_rgba32f_ssbo)},
        {code(csk_spv_clouds_rgba32f_rgba16f_ssbo), code(csk_spv_clouds_rgba32f_rgba32f_ssbo)},
        {code(csk_spv_clouds_rgba8_rgba16f_ssbo), code(csk_spv_clouds_rgba8_rgba32f_ssbo)},
    };
    const auto& variants = c.frame_params_in_storage_buffer ? with_storage_buffer : with_uniform_buffer;
    for (uint32_t i = 0; i < uint32_t(ColorFormat::Count); ++i) {
        for (uint32_t j = 0; j < uint32_t(CloudFormat::Count); ++j) {
            csk_result cr = vk::create_shader_module(d, variants[i][j], "cloud pass", &c.cloud_modules[i][j]);
            if (cr != CSK_SUCCESS) return cr;
        }
    }
    const size_t table = size_t(ColorFormat::Count) * size_t(CloudFormat::Count) * kCloudFlagCombinations;
    c.cloud_pipelines = static_cast<VkPipeline*>(c.host.allocate(table * sizeof(VkPipeline), alignof(VkPipeline)));
    if (!c.cloud_pipelines)
        return c.logger.fail(CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_LOG_ID_OUT_OF_HOST_MEMORY,
                             "out of host memory for the pipeline table");
    for (size_t i = 0; i < table; ++i) c.cloud_pipelines[i] = VK_NULL_HANDLE;
    return CSK_SUCCESS;
}

} // namespace

csk_result create_context(const csk_vk_context_create_info& info, Context** out) {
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

    vk::Device& d = c->device;
    d.instance = info.instance;
    d.physical_device = info.physical_device;
    d.device = info.device;
    d.allocator = info.vk_allocator;
    d.logger = &c->logger;
    if (const char* missing = d.fn.load(info.get_instance_proc_addr, info.get_device_proc_addr,
                                        info.instance, info.device)) {
        c->logger.log(CSK_LOG_LEVEL_ERROR, CSK_LOG_ID_FUNCTION_NOT_LOADED,
                      "could not load %s from the host's Vulkan", missing);
        destroy_context(c);
        return CSK_ERROR_UNSUPPORTED_DEVICE;
    }
    d.fn.vkGetPhysicalDeviceProperties(d.physical_device, &d.properties);
    d.fn.vkGetPhysicalDeviceMemoryProperties(d.physical_device, &d.memory_properties);
    c->frame_params_in_storage_buffer = d.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;

    r = check_device(*c, info);
    if (r == CSK_SUCCESS) {
        VkPipelineCacheCreateInfo cache_info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
        VkResult vr = d.fn.vkCreatePipelineCache(d.device, &cache_info, d.allocator, &c->pipeline_cache);
        if (vr != VK_SUCCESS) r = vk::vulkan_failure(d, vr, "vkCreatePipelineCache", "context");
    }
    if (r == CSK_SUCCESS) r = create_shared_images(*c);
    if (r == CSK_SUCCESS) r = create_generation_passes(*c);
    if (r == CSK_SUCCESS) r = create_cloud_pass(*c);
    if (r != CSK_SUCCESS) {
        destroy_context(c);
        return r;
    }
    c->logger.log(CSK_LOG_LEVEL_INFO, CSK_LOG_ID_CONTEXT_CREATED,
                  "cloudsky context on %s: %u frames in flight, %.1f MiB of GPU memory",
                  d.properties.deviceName, c->frames_in_flight,
                  double(c->noise_bytes() + c->weather.bytes + c->unused_cloud_target.bytes) / (1024.0 * 1024.0));
    *out = c;
    return CSK_SUCCESS;
}

void destroy_context(Context* c) {
    if (!c) return;
    while (c->views) destroy_view(c->views);
    const vk::Device& d = c->device;
    if (d.device && d.fn.vkDestroyPipeline) {
        if (c->cloud_pipelines) {
            const size_t table = size_t(ColorFormat::Count) * size_t(CloudFormat::Count) * kCloudFlagCombinations;
            for (size_t i = 0; i < table; ++i)
                if (c->cloud_pipelines[i]) d.fn.vkDestroyPipeline(d.device, c->cloud_pipelines[i], d.allocator);
        }
        for (auto& row : c->cloud_modules)
            for (VkShaderModule m : row)
                if (m) d.fn.vkDestroyShaderModule(d.device, m, d.allocator);
        if (c->cloud_pipeline_layout) d.fn.vkDestroyPipelineLayout(d.device, c->cloud_pipeline_layout, d.allocator);
        if (c->cloud_set_layout) d.fn.vkDestroyDescriptorSetLayout(d.device, c->cloud_set_layout, d.allocator);
        for (VkPipeline p : c->gen_pipelines)
            if (p) d.fn.vkDestroyPipeline(d.device, p, d.allocator);
        if (c->gen_pool) d.fn.vkDestroyDescriptorPool(d.device, c->gen_pool, d.allocator);
        if (c->gen_pipeline_layout) d.fn.vkDestroyPipelineLayout(d.device, c->gen_pipeline_layout, d.allocator);
        if (c->gen_set_layout) d.fn.vkDestroyDescriptorSetLayout(d.device, c->gen_set_layout, d.allocator);
        if (c->pipeline_cache) d.fn.vkDestroyPipelineCache(d.device, c->pipeline_cache, d.allocator);
        if (c->sampler) d.fn.vkDestroySampler(d.device, c->sampler, d.allocator);
        vk::destroy_image(d, c->base_noise);
        vk::destroy_image(d, c->detail_noise);
        vk::destroy_image(d, c->weather);
        vk::destroy_image(d, c->unused_cloud_target);
    }
    if (c->cloud_pipelines) {
        const size_t table = size_t(ColorFormat::Count) * size_t(CloudFormat::Count) * kCloudFlagCombinations;
        c->host.free(c->cloud_pipelines, table * sizeof(VkPipeline));
        c->cloud_pipelines = nullptr;
    }
    HostMemory host = c->host;
    host.destroy(c);
}

csk_result create_view(Context& c, const csk_view_create_info& info, View** out) {
    const vk::Device& d = c.device;
    View* v = c.host.create<View>();
    if (!v) return c.logger.fail(CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_LOG_ID_OUT_OF_HOST_MEMORY, "out of host memory");
    v->context = &c;
    v->width = info.width;
    v->height = info.height;
    v->next_view = c.views;
    c.views = v;

    // Uniforms: one slot per frame in flight, aligned for dynamic offsets.
    const VkDeviceSize align = c.frame_params_in_storage_buffer ? d.properties.limits.minStorageBufferOffsetAlignment
                                                                : d.properties.limits.minUniformBufferOffsetAlignment;
    v->uniform_stride = (sizeof(gpu::FrameUniforms) + align - 1) / align * align;
    csk_result r = vk::create_mapped_buffer(d, v->uniform_stride * c.frames_in_flight,
                                            c.frame_params_in_storage_buffer ? VK_BUFFER_USAGE_STORAGE_BUFFER_BIT
                                                                                     : VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                                            "view uniforms", &v->uniforms);
    if (r != CSK_SUCCESS) {
        destroy_view(v);
        return r;
    }

    VkDescriptorPoolSize sizes[] = {
        {c.frame_params_descriptor_type(), c.frames_in_flight},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 3 * c.frames_in_flight},
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 2 * c.frames_in_flight},
    };
    VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = c.frames_in_flight;
    pool_info.poolSizeCount = 3;
    pool_info.pPoolSizes = sizes;
    VkResult vr = d.fn.vkCreateDescriptorPool(d.device, &pool_info, d.allocator, &v->pool);
    if (vr == VK_SUCCESS) {
        VkDescriptorSetLayout layouts[kMaxFramesInFlight];
        for (uint32_t i = 0; i < c.frames_in_flight; ++i) layouts[i] = c.cloud_set_layout;
        VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        alloc.descriptorPool = v->pool;
        alloc.descriptorSetCount = c.frames_in_flight;
        alloc.pSetLayouts = layouts;
        vr = d.fn.vkAllocateDescriptorSets(d.device, &alloc, v->sets);
    }
    if (vr == VK_SUCCESS && d.timestamp_valid_bits != 0) {
        VkQueryPoolCreateInfo query_info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        query_info.queryType = VK_QUERY_TYPE_TIMESTAMP;
        query_info.queryCount = 2 * CSK_MAX_PASSES * c.frames_in_flight;
        vr = d.fn.vkCreateQueryPool(d.device, &query_info, d.allocator, &v->queries);
    }
    if (vr != VK_SUCCESS) {
        r = vk::vulkan_failure(d, vr, "descriptor pool / query pool creation", "view");
        destroy_view(v);
        return r;
    }
    *out = v;
    return CSK_SUCCESS;
}

void destroy_view(View* v) {
    if (!v) return;
    Context& c = *v->context;
    const vk::Device& d = c.device;
    for (View** link = &c.views; *link; link = &(*link)->next_view) {
        if (*link == v) {
            *link = v->next_view;
            break;
        }
    }
    if (v->queries) d.fn.vkDestroyQueryPool(d.device, v->queries, d.allocator);
    if (v->pool) d.fn.vkDestroyDescriptorPool(d.device, v->pool, d.allocator);
    vk::destroy_buffer(d, v->uniforms);
    c.host.destroy(v);
}

} // namespace csk
