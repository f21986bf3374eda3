#include "temporal_pass.h"

#include "../vk/vk_pipeline.h"

#include <algorithm>

#include <array>

#include "cloudsky_spirv/csk_spv_temporal_rgba16f_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba16f_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba16f_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba16f_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba16f_rgba8_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba16f_rgba8_ssbo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba32f_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba32f_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba32f_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba32f_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba32f_rgba8_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba32f_rgba8_ssbo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba8_rgba16f_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba8_rgba16f_ssbo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba8_rgba32f_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba8_rgba32f_ssbo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba8_rgba8_ubo.h"
#include "cloudsky_spirv/csk_spv_temporal_rgba8_rgba8_ssbo.h"

namespace csk {
namespace {

// [colour format][cloud format], frame parameters in a uniform buffer (GPUs) or a storage buffer (CPUs).
const vk::ShaderCode kWithUniformBuffer[kOutputFormatCount][kOutputFormatCount] = CSK_OUTPUT_VARIANTS(temporal, ubo);
const vk::ShaderCode kWithStorageBuffer[kOutputFormatCount][kOutputFormatCount] = CSK_OUTPUT_VARIANTS(temporal, ssbo);

constexpr uint32_t kBindingCount = 16;

std::array<vk::Image*, 6> all_images(TemporalViewState& view) {
    return {&view.march_color, &view.march_depth, &view.history[0], &view.history[1], &view.samples[0],
            &view.samples[1]};
}

} // namespace

csk_result TemporalPass::create(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = VK_FILTER_LINEAR;
    sampler.minFilter = VK_FILTER_LINEAR;
    sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    sampler.maxLod = 0.0f;
    VkResult vr = d.fn.vkCreateSampler(d.device, &sampler, d.allocator, &sampler_);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateSampler", "temporal pass");

    const VkShaderStageFlags stage = VK_SHADER_STAGE_COMPUTE_BIT;
    const VkDescriptorSetLayoutBinding bindings[kBindingCount] = {
        {CSK_BINDING_FRAME_UNIFORMS, env.frame_params_type(), 1, stage, nullptr},
        {CSK_BINDING_MARCH_COLOR, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_MARCH_DEPTH, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_HISTORY_IN, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_OUT_COLOR, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_OUT_CLOUD, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_HISTORY_OUT, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_SAMPLES_IN, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SAMPLES_OUT, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_TEMPORAL_SCENE_DEPTH, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_TRANSMITTANCE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_VIEW, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_AERIAL, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_CLOUD_SHADOW, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_AERIAL_SUN, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SKY_SHAFTS, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
    };
    csk_result result = create_pass_layouts(env, bindings, kBindingCount, "temporal pass", &set_layout_, &layout_);
    if (result == CSK_SUCCESS)
        result = create_output_modules(env, kWithUniformBuffer, kWithStorageBuffer, "temporal pass", modules_);
    return result;
}

void TemporalPass::destroy(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    for (auto& by_color : pipelines_)
        for (vk::FlagPipelines& pipelines : by_color) pipelines.destroy(d, env.host);
    destroy_output_modules(env, modules_);
    if (layout_) d.fn.vkDestroyPipelineLayout(d.device, layout_, d.allocator);
    if (set_layout_) d.fn.vkDestroyDescriptorSetLayout(d.device, set_layout_, d.allocator);
    if (sampler_) d.fn.vkDestroySampler(d.device, sampler_, d.allocator);
    layout_ = VK_NULL_HANDLE;
    set_layout_ = VK_NULL_HANDLE;
    sampler_ = VK_NULL_HANDLE;
}

csk_result TemporalPass::create_view(const PassEnvironment& env, TemporalViewState* out) const {
    return create_frame_sets(env, set_layout_, 11, 4, "view (temporal)", &out->pool, out->sets);
}

void TemporalPass::destroy_view(const PassEnvironment& env, TemporalViewState& view) const {
    const vk::Device& d = env.device;
    destroy_images(env, view);
    if (view.pool) d.fn.vkDestroyDescriptorPool(d.device, view.pool, d.allocator);
    view.pool = VK_NULL_HANDLE;
}

void TemporalPass::destroy_images(const PassEnvironment& env, TemporalViewState& view) const {
    for (vk::Image* image : all_images(view)) vk::destroy_image(env.device, *image);
    view.allocated_bytes = 0;
    view.width = view.height = 0;
    view.layout_recorded = false;
}

csk_result TemporalPass::ensure_images(const PassEnvironment& env, TemporalViewState& view, uint32_t width,
                                       uint32_t height) const {
    if (view.width == width && view.height == height) return CSK_SUCCESS;
    const vk::Device& d = env.device;
    destroy_images(env, view);
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    const VkFormat format = VK_FORMAT_R16G16B16A16_SFLOAT;
    // The march images hold a 2x2 pattern's samples, or the parts of a 4x4 pattern's rays side
    // by side (csk_settings.march_segments, up to kMaxMarchParts): sized for the most parts, so
    // that a change of settings never remakes images that frames in flight use.
    const VkExtent3D march{std::max((width + 1) / 2, kMaxMarchParts * ((width + 3) / 4)), (height + 1) / 2, 1};
    const VkExtent3D full{width, height, 1};
    csk_result r = vk::create_image(d, VK_IMAGE_TYPE_2D, format, march, usage, "view march samples", &view.march_color);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_2D, format, march, usage, "view march distances", &view.march_depth);
    if (r == CSK_SUCCESS) r = vk::create_image(d, VK_IMAGE_TYPE_2D, format, full, usage, "view history", &view.history[0]);
    if (r == CSK_SUCCESS) r = vk::create_image(d, VK_IMAGE_TYPE_2D, format, full, usage, "view history", &view.history[1]);
    for (vk::Image& counts : view.samples)
        if (r == CSK_SUCCESS)
            r = vk::create_image(d, VK_IMAGE_TYPE_2D, VK_FORMAT_R8G8B8A8_UNORM, full, usage, "view history sample counts",
                                 &counts);
    if (r != CSK_SUCCESS) {
        for (vk::Image* image : all_images(view)) vk::destroy_image(d, *image);
        return r;
    }
    view.width = width;
    view.height = height;
    uint64_t bytes = 0;
    for (vk::Image* image : all_images(view)) bytes += image->bytes();
    view.allocated_bytes = bytes;
    return CSK_SUCCESS;
}

csk_result TemporalPass::pipeline(const PassEnvironment& env, OutputFormat color, OutputFormat cloud, uint32_t flags,
                                  VkPipeline* out) {
    return pipelines_[uint32_t(color)][uint32_t(cloud)].get(env.device, env.pipeline_cache, env.host,
                                                             modules_[uint32_t(color)][uint32_t(cloud)], layout_, flags,
                                                             "temporal pass", out);
}

void TemporalPass::record(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing,
                          TemporalViewState& view, uint32_t slot, const vk::Buffer& frame_params,
                          VkDeviceSize frame_params_offset, VkDeviceSize frame_params_size, VkPipeline pipeline,
                          const TemporalPassImages& images) const {
    const vk::Functions& fn = env.device.fn;
    const uint32_t read = view.history_read, write = 1 - view.history_read;
    VkDescriptorBufferInfo params{frame_params.buffer, 0, frame_params_size};
    // A host that wants no cloud image gets the history written twice: harmless, and no
    // stand-in image is needed (the shader's store is compiled out without CLOUD_OUTPUT).
    const VkDescriptorImageInfo image_infos[kBindingCount - 1] = {
        {sampler_, view.march_color.view, VK_IMAGE_LAYOUT_GENERAL},
        {sampler_, view.march_depth.view, VK_IMAGE_LAYOUT_GENERAL},
        {sampler_, view.history[read].view, VK_IMAGE_LAYOUT_GENERAL},
        {sampler_, view.samples[read].view, VK_IMAGE_LAYOUT_GENERAL},
        {VK_NULL_HANDLE, images.color, VK_IMAGE_LAYOUT_GENERAL},
        {VK_NULL_HANDLE, images.cloud ? images.cloud : view.history[write].view, VK_IMAGE_LAYOUT_GENERAL},
        {VK_NULL_HANDLE, view.history[write].view, VK_IMAGE_LAYOUT_GENERAL},
        {VK_NULL_HANDLE, view.samples[write].view, VK_IMAGE_LAYOUT_GENERAL},
        images.scene_depth,
        images.sky.transmittance,
        images.sky.sky_view,
        images.sky.aerial,
        images.sky.cloud_shadow,
        images.sky.aerial_sun,
        images.sky.shafts,
    };
    const uint32_t binding_of[kBindingCount - 1] = {CSK_BINDING_MARCH_COLOR, CSK_BINDING_MARCH_DEPTH,
                                                    CSK_BINDING_HISTORY_IN,  CSK_BINDING_SAMPLES_IN,
                                                    CSK_BINDING_OUT_COLOR,   CSK_BINDING_OUT_CLOUD,
                                                    CSK_BINDING_HISTORY_OUT, CSK_BINDING_SAMPLES_OUT,
                                                    CSK_BINDING_TEMPORAL_SCENE_DEPTH, CSK_BINDING_SKY_TRANSMITTANCE,
                                                    CSK_BINDING_SKY_VIEW,    CSK_BINDING_SKY_AERIAL,
                                                    CSK_BINDING_CLOUD_SHADOW, CSK_BINDING_SKY_AERIAL_SUN,
                                                    CSK_BINDING_SKY_SHAFTS};
    VkWriteDescriptorSet writes[kBindingCount];
    for (uint32_t i = 0; i < kBindingCount; ++i) {
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = view.sets[slot];
        writes[i].descriptorCount = 1;
        if (i == 0) {
            writes[i].dstBinding = CSK_BINDING_FRAME_UNIFORMS;
            writes[i].descriptorType = env.frame_params_type();
            writes[i].pBufferInfo = &params;
        } else {
            writes[i].dstBinding = binding_of[i - 1];
            writes[i].descriptorType = i <= 4 || i >= 9 ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER
                                                         : VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
            writes[i].pImageInfo = &image_infos[i - 1];
        }
    }
    fn.vkUpdateDescriptorSets(env.device.device, kBindingCount, writes, 0, nullptr);

    timing.begin_pass(kTimingName);
    const uint32_t dynamic_offset = uint32_t(frame_params_offset);
    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &view.sets[slot], 1,
                               &dynamic_offset);
    fn.vkCmdDispatch(cmd, (view.width + CSK_IMAGE_GROUP - 1) / CSK_IMAGE_GROUP,
                     (view.height + CSK_IMAGE_GROUP - 1) / CSK_IMAGE_GROUP, 1);
    timing.end_pass();
    view.history_read = write;
}

} // namespace csk
