#include "cloud_pass.h"

#include "../vk/vk_pipeline.h"

#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba8_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba16f_rgba8_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba8_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba32f_rgba8_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba8_ubo.h"
#include "cloudsky_spirv/csk_spv_clouds_rgba8_rgba8_ssbo.h"

#include <cstring>

namespace csk {
namespace {

const VkFormat kOutputFormats[kOutputFormatCount] = {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT,
                                                     VK_FORMAT_R8G8B8A8_UNORM};

// [colour format][cloud format], frame parameters in a uniform buffer (GPUs) or a storage buffer (CPUs).
const vk::ShaderCode kWithUniformBuffer[kOutputFormatCount][kOutputFormatCount] = CSK_OUTPUT_VARIANTS(clouds, ubo);
const vk::ShaderCode kWithStorageBuffer[kOutputFormatCount][kOutputFormatCount] = CSK_OUTPUT_VARIANTS(clouds, ssbo);

} // namespace

const VkFormat kDepthFormats[kDepthFormatCount] = {VK_FORMAT_D16_UNORM, VK_FORMAT_D32_SFLOAT,
                                                   VK_FORMAT_X8_D24_UNORM_PACK32, VK_FORMAT_D24_UNORM_S8_UINT,
                                                   VK_FORMAT_D32_SFLOAT_S8_UINT};

bool depth_format_has_stencil(VkFormat format) {
    return format == VK_FORMAT_D24_UNORM_S8_UINT || format == VK_FORMAT_D32_SFLOAT_S8_UINT;
}

bool CloudPass::supports_depth(uint32_t format) const {
    for (uint32_t i = 0; i < kDepthFormatCount; ++i)
        if (uint32_t(kDepthFormats[i]) == format) return depth_supported_[i];
    return false;
}

csk_result create_output_modules(const PassEnvironment& env, const OutputVariants& with_uniform_buffer,
                                 const OutputVariants& with_storage_buffer, const char* what, OutputModules& out) {
    const OutputVariants& variants = env.frame_params_in_storage_buffer ? with_storage_buffer : with_uniform_buffer;
    for (uint32_t i = 0; i < kOutputFormatCount; ++i) {
        for (uint32_t j = 0; j < kOutputFormatCount; ++j) {
            csk_result r = vk::create_shader_module(env.device, variants[i][j], what, &out[i][j]);
            if (r != CSK_SUCCESS) return r;
        }
    }
    return CSK_SUCCESS;
}

void destroy_output_modules(const PassEnvironment& env, OutputModules& modules) {
    const vk::Device& d = env.device;
    for (auto& row : modules)
        for (VkShaderModule& m : row) {
            if (m) d.fn.vkDestroyShaderModule(d.device, m, d.allocator);
            m = VK_NULL_HANDLE;
        }
}

bool output_format_from_vk(uint32_t format, OutputFormat* out) {
    for (uint32_t i = 0; i < kOutputFormatCount; ++i) {
        if (uint32_t(kOutputFormats[i]) == format) {
            *out = OutputFormat(i);
            return true;
        }
    }
    return false;
}

csk_result CloudPass::create(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    for (uint32_t i = 0; i < kOutputFormatCount; ++i) {
        VkFormatProperties props{};
        d.fn.vkGetPhysicalDeviceFormatProperties(d.physical_device, kOutputFormats[i], &props);
        format_supported_[i] = (props.optimalTilingFeatures & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT) != 0;
    }
    for (uint32_t i = 0; i < kDepthFormatCount; ++i) {
        VkFormatProperties props{};
        d.fn.vkGetPhysicalDeviceFormatProperties(d.physical_device, kDepthFormats[i], &props);
        depth_supported_[i] = (props.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT) != 0;
    }

    csk_result r = vk::create_image(d, VK_IMAGE_TYPE_2D, VK_FORMAT_R16G16B16A16_SFLOAT, {1, 1, 1},
                                    VK_IMAGE_USAGE_STORAGE_BIT, "unused cloud target", &unused_cloud_target_);
    if (r != CSK_SUCCESS) return r;

    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = VK_FILTER_LINEAR;
    sampler.minFilter = VK_FILTER_LINEAR;
    sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    sampler.maxLod = 0.0f;
    VkResult vr = d.fn.vkCreateSampler(d.device, &sampler, d.allocator, &sampler_);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateSampler", "noise sampler");
    VkSamplerCreateInfo depth_sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    depth_sampler.magFilter = depth_sampler.minFilter = VK_FILTER_NEAREST;
    depth_sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    depth_sampler.addressModeU = depth_sampler.addressModeV = depth_sampler.addressModeW =
        VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    vr = d.fn.vkCreateSampler(d.device, &depth_sampler, d.allocator, &depth_sampler_);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateSampler", "scene depth sampler");

    const VkShaderStageFlags stage = VK_SHADER_STAGE_COMPUTE_BIT;
    VkDescriptorSetLayoutBinding bindings[] = {
        {CSK_BINDING_FRAME_UNIFORMS, env.frame_params_type(), 1, stage, nullptr},
        {CSK_BINDING_BASE_NOISE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_DETAIL_NOISE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_WEATHER, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_OUT_COLOR, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_OUT_CLOUD, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_SCENE_DEPTH, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_WEATHER_TARGET, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_TRANSMITTANCE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_VIEW, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_AERIAL, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_CLOUD_SHADOW, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_LAYER_SHADOW, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_AERIAL_SUN, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_SHAFTS, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
    };
    csk_result result = create_pass_layouts(env, bindings, uint32_t(sizeof bindings / sizeof bindings[0]), "cloud pass", &set_layout_, &layout_);
    if (result == CSK_SUCCESS)
        result = create_output_modules(env, kWithUniformBuffer, kWithStorageBuffer, "cloud pass", modules_);
    return result;
}

void CloudPass::destroy(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    for (auto& by_color : pipelines_)
        for (vk::FlagPipelines& pipelines : by_color) pipelines.destroy(d, env.host);
    destroy_output_modules(env, modules_);
    if (layout_) d.fn.vkDestroyPipelineLayout(d.device, layout_, d.allocator);
    if (set_layout_) d.fn.vkDestroyDescriptorSetLayout(d.device, set_layout_, d.allocator);
    if (sampler_) d.fn.vkDestroySampler(d.device, sampler_, d.allocator);
    if (depth_sampler_) d.fn.vkDestroySampler(d.device, depth_sampler_, d.allocator);
    depth_sampler_ = VK_NULL_HANDLE;
    layout_ = VK_NULL_HANDLE;
    set_layout_ = VK_NULL_HANDLE;
    sampler_ = VK_NULL_HANDLE;
    vk::destroy_image(d, unused_cloud_target_);
}

csk_result CloudPass::create_view(const PassEnvironment& env, CloudViewState* out) const {
    const vk::Device& d = env.device;
    const uint32_t n = env.frames_in_flight;
    // One frame-parameter slot per frame in flight, aligned for dynamic offsets.
    const VkDeviceSize align = env.frame_params_in_storage_buffer ? d.properties.limits.minStorageBufferOffsetAlignment
                                                                  : d.properties.limits.minUniformBufferOffsetAlignment;
    out->uniform_stride = (sizeof(gpu::FrameUniforms) + align - 1) / align * align;
    csk_result r = vk::create_mapped_buffer(d, out->uniform_stride * n,
                                            env.frame_params_in_storage_buffer ? VK_BUFFER_USAGE_STORAGE_BUFFER_BIT
                                                                               : VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                                            "view frame parameters", &out->uniforms);
    if (r != CSK_SUCCESS) return r;

    return create_frame_sets(env, set_layout_, 12, 2, "view", &out->pool, out->sets);
}

void CloudPass::destroy_view(const PassEnvironment& env, CloudViewState& view) const {
    const vk::Device& d = env.device;
    if (view.pool) d.fn.vkDestroyDescriptorPool(d.device, view.pool, d.allocator);
    vk::destroy_buffer(d, view.uniforms);
    view = CloudViewState{};
}

csk_result CloudPass::pipeline(const PassEnvironment& env, OutputFormat color, OutputFormat cloud, uint32_t flags,
                               VkPipeline* out) {
    return pipelines_[uint32_t(color)][uint32_t(cloud)].get(env.device, env.pipeline_cache, env.host,
                                                             modules_[uint32_t(color)][uint32_t(cloud)], layout_, flags,
                                                             "cloud pass", out);
}

void CloudPass::record_initialisation(const PassEnvironment& env, VkCommandBuffer cmd) const {
    // The stand-in cloud image is never written (CSK_FLAG_CLOUD_OUTPUT off), but it has to be
    // in the layout its descriptor names, and validation counts the shader's (compiled-out)
    // store as a write.
    VkImageMemoryBarrier b = barrier_to_rewrite(unused_cloud_target_.image);
    env.device.fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                       0, 0, nullptr, 0, nullptr, 1, &b);
}

void CloudPass::record(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing, CloudViewState& view,
                       uint32_t slot, const gpu::FrameUniforms& uniforms, VkPipeline pipeline,
                       const CloudPassImages& images, uint32_t width, uint32_t height, uint32_t parts) const {
    const vk::Functions& fn = env.device.fn;
    // The host has waited for the frame that used this slot last, so it is free to overwrite.
    std::memcpy(static_cast<char*>(view.uniforms.mapped()) + slot * view.uniform_stride, &uniforms, sizeof uniforms);
    VkDescriptorBufferInfo frame_params{view.uniforms.buffer, 0, sizeof(gpu::FrameUniforms)};
    const VkDescriptorImageInfo image_infos[14] = {
        {sampler_, images.base_noise, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {sampler_, images.detail_noise, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {sampler_, images.weather, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {VK_NULL_HANDLE, images.color, VK_IMAGE_LAYOUT_GENERAL},
        {VK_NULL_HANDLE, images.cloud ? images.cloud : unused_cloud_target_.view, VK_IMAGE_LAYOUT_GENERAL},
        scene_depth_descriptor(images.scene_depth, images.stand_in),
        {sampler_, images.weather_target, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        images.sky.transmittance,
        images.sky.sky_view,
        images.sky.aerial,
        images.sky.cloud_shadow,
        images.layer_shadow,
        images.sky.aerial_sun,
        images.sky.shafts,
    };
    VkWriteDescriptorSet writes[15];
    for (uint32_t i = 0; i < 15; ++i) {
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = view.sets[slot];
        // CSK_BINDING_FRAME_UNIFORMS .. CSK_BINDING_WEATHER_TARGET (0..7), then the sky's and
        // the cloud shadow, the layer shadow, the aerial volume's sun and the light shafts (10..16)
        writes[i].dstBinding = i < 8 ? i : i + 2;
        writes[i].descriptorCount = 1;
        writes[i].descriptorType = i == 0                    ? env.frame_params_type()
                                   : i == 4 || i == 5 ? VK_DESCRIPTOR_TYPE_STORAGE_IMAGE
                                                      : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        if (i == 0) writes[i].pBufferInfo = &frame_params;
        else writes[i].pImageInfo = &image_infos[i - 1];
    }
    fn.vkUpdateDescriptorSets(env.device.device, 15, writes, 0, nullptr);

    timing.begin_pass(kTimingName);
    const uint32_t dynamic_offset = uint32_t(slot * view.uniform_stride);
    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &view.sets[slot], 1,
                               &dynamic_offset);
    fn.vkCmdDispatch(cmd, (width + CSK_IMAGE_GROUP - 1) / CSK_IMAGE_GROUP, (height + CSK_IMAGE_GROUP - 1) / CSK_IMAGE_GROUP,
                     parts);
    timing.end_pass();
}

} // namespace csk
