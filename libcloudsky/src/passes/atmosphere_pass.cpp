#include "atmosphere_pass.h"

#include "cloudsky_spirv/csk_spv_atmosphere_aerial.h"
#include "cloudsky_spirv/csk_spv_atmosphere_multiscattering.h"
#include "cloudsky_spirv/csk_spv_atmosphere_sky_view.h"
#include "cloudsky_spirv/csk_spv_atmosphere_transmittance.h"

#include <cstring>
#include <utility>

namespace csk {
namespace {

constexpr VkFormat kTableFormat = VK_FORMAT_R16G16B16A16_SFLOAT;

csk_result create_pipeline(const PassEnvironment& env, VkPipelineLayout layout, vk::ShaderCode code,
                           const char* what, VkPipeline* out) {
    VkShaderModule module = VK_NULL_HANDLE;
    csk_result r = vk::create_shader_module(env.device, code, what, &module);
    if (r != CSK_SUCCESS) return r;
    r = vk::create_compute_pipeline(env.device, env.pipeline_cache, module, layout, 0, what, out);
    env.device.fn.vkDestroyShaderModule(env.device.device, module, env.device.allocator);
    return r;
}

csk_result create_set(const PassEnvironment& env, VkDescriptorSetLayout layout, const char* what,
                      VkDescriptorPool* pool, VkDescriptorSet* set) {
    const vk::Device& d = env.device;
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 5};
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = 1;
    info.poolSizeCount = 1;
    info.pPoolSizes = &size;
    VkResult vr = d.fn.vkCreateDescriptorPool(d.device, &info, d.allocator, pool);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateDescriptorPool", what);
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = *pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &layout;
    vr = d.fn.vkAllocateDescriptorSets(d.device, &alloc, set);
    return vr == VK_SUCCESS ? CSK_SUCCESS : vk::vulkan_failure(d, vr, "vkAllocateDescriptorSets", what);
}

// Points `count` storage-image bindings (0, 1, ...) of `set` at `views`, in GENERAL.
void write_storage_images(const vk::Device& d, VkDescriptorSet set, const VkImageView* views, uint32_t count) {
    VkDescriptorImageInfo infos[5];
    VkWriteDescriptorSet writes[5];
    for (uint32_t i = 0; i < count; ++i) {
        infos[i] = {VK_NULL_HANDLE, views[i], VK_IMAGE_LAYOUT_GENERAL};
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = set;
        writes[i].dstBinding = i;
        writes[i].descriptorCount = 1;
        writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
        writes[i].pImageInfo = &infos[i];
    }
    d.fn.vkUpdateDescriptorSets(d.device, count, writes, 0, nullptr);
}

uint32_t groups(uint32_t n) {
    return (n + CSK_IMAGE_GROUP - 1) / CSK_IMAGE_GROUP;
}

// Whether a view's table must be computed by recording `serial` for `inputs`, and if so
// records that it will be. While the inputs stay the same the first writer is kept: every
// later recording until the content is proven computes the same content again, so any of
// them executing proves it (the timeline's marker only grows).
bool needs_recompute(const vk::Timeline& timeline, uint32_t serial, const gpu::AtmospherePush& inputs,
                     AtmosphereTableContent* content) {
    const bool same = content->known && std::memcmp(&content->inputs, &inputs, sizeof inputs) == 0;
    if (same && timeline.has_completed(content->first_writer)) return false;
    if (!same) *content = {true, inputs, serial};
    return true;
}

} // namespace

csk_result AtmospherePass::create(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    csk_result r = vk::create_image(d, VK_IMAGE_TYPE_2D, kTableFormat,
                                    {CSK_TRANSMITTANCE_WIDTH, CSK_TRANSMITTANCE_HEIGHT, 1}, usage,
                                    "sky transmittance LUT", &transmittance_);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_2D, kTableFormat, {CSK_MULTISCATTERING_SIZE, CSK_MULTISCATTERING_SIZE, 1},
                             usage, "sky multiple-scattering LUT", &multiscattering_);
    if (r != CSK_SUCCESS) return r;

    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
    sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    sampler.maxLod = 0.0f;
    VkResult vr = d.fn.vkCreateSampler(d.device, &sampler, d.allocator, &sampler_);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateSampler", "sky tables sampler");

    const VkShaderStageFlags stage = VK_SHADER_STAGE_COMPUTE_BIT;
    const VkDescriptorSetLayoutBinding bindings[] = {
        {CSK_BINDING_ATMO_TRANSMITTANCE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_ATMO_MULTISCATTERING, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_ATMO_SKY_VIEW, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_ATMO_AERIAL, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_ATMO_AERIAL_SUN, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
    };
    VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.bindingCount = 5;
    set_info.pBindings = bindings;
    vr = d.fn.vkCreateDescriptorSetLayout(d.device, &set_info, d.allocator, &set_layout_);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateDescriptorSetLayout", "atmosphere pass");
    const VkPushConstantRange push{stage, 0, sizeof(gpu::AtmospherePush)};
    VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &set_layout_;
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push;
    vr = d.fn.vkCreatePipelineLayout(d.device, &layout_info, d.allocator, &layout_);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreatePipelineLayout", "atmosphere pass");

    r = create_pipeline(env, layout_, {csk_spv_atmosphere_transmittance, sizeof csk_spv_atmosphere_transmittance},
                        "sky transmittance LUT", &transmittance_pipeline_);
    if (r == CSK_SUCCESS)
        r = create_pipeline(env, layout_,
                            {csk_spv_atmosphere_multiscattering, sizeof csk_spv_atmosphere_multiscattering},
                            "sky multiple-scattering LUT", &multiscattering_pipeline_);
    if (r == CSK_SUCCESS)
        r = create_pipeline(env, layout_, {csk_spv_atmosphere_sky_view, sizeof csk_spv_atmosphere_sky_view},
                            "sky-view LUT", &sky_view_pipeline_);
    if (r == CSK_SUCCESS)
        r = create_pipeline(env, layout_, {csk_spv_atmosphere_aerial, sizeof csk_spv_atmosphere_aerial},
                            "aerial-perspective volume", &aerial_pipeline_);
    if (r == CSK_SUCCESS) r = create_set(env, set_layout_, "sky tables", &pool_, &tables_set_);
    if (r != CSK_SUCCESS) return r;
    // The tables' shaders use bindings 0 and 1 only.
    const VkImageView tables[2] = {transmittance_.view, multiscattering_.view};
    write_storage_images(d, tables_set_, tables, 2);
    return CSK_SUCCESS;
}

void AtmospherePass::destroy(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    for (VkPipeline* p : {&transmittance_pipeline_, &multiscattering_pipeline_, &sky_view_pipeline_, &aerial_pipeline_}) {
        if (*p) d.fn.vkDestroyPipeline(d.device, *p, d.allocator);
        *p = VK_NULL_HANDLE;
    }
    if (pool_) d.fn.vkDestroyDescriptorPool(d.device, pool_, d.allocator);
    if (layout_) d.fn.vkDestroyPipelineLayout(d.device, layout_, d.allocator);
    if (set_layout_) d.fn.vkDestroyDescriptorSetLayout(d.device, set_layout_, d.allocator);
    if (sampler_) d.fn.vkDestroySampler(d.device, sampler_, d.allocator);
    pool_ = VK_NULL_HANDLE;
    layout_ = VK_NULL_HANDLE;
    set_layout_ = VK_NULL_HANDLE;
    sampler_ = VK_NULL_HANDLE;
    tables_set_ = VK_NULL_HANDLE;
    vk::destroy_image(d, transmittance_);
    vk::destroy_image(d, multiscattering_);
}

csk_result AtmospherePass::create_view(const PassEnvironment& env, AtmosphereViewState* out) const {
    const vk::Device& d = env.device;
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    csk_result r = vk::create_image(d, VK_IMAGE_TYPE_2D, kTableFormat, {CSK_SKY_VIEW_WIDTH, CSK_SKY_VIEW_HEIGHT, 1},
                                    usage, "view sky-view LUT", &out->sky_view);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_3D, kTableFormat, {CSK_AERIAL_SIZE, CSK_AERIAL_SIZE, CSK_AERIAL_SIZE},
                             usage, "view aerial-perspective volume", &out->aerial);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_3D, kTableFormat, {CSK_AERIAL_SIZE, CSK_AERIAL_SIZE, CSK_AERIAL_SIZE},
                             usage, "view aerial-perspective volume (sun)", &out->aerial_sun);
    if (r == CSK_SUCCESS) r = create_set(env, set_layout_, "view sky tables", &out->pool, &out->set);
    if (r != CSK_SUCCESS) return r;
    const VkImageView views[5] = {transmittance_.view, multiscattering_.view, out->sky_view.view, out->aerial.view,
                                  out->aerial_sun.view};
    write_storage_images(d, out->set, views, 5);
    return CSK_SUCCESS;
}

void AtmospherePass::destroy_view(const PassEnvironment& env, AtmosphereViewState& view) const {
    const vk::Device& d = env.device;
    if (view.pool) d.fn.vkDestroyDescriptorPool(d.device, view.pool, d.allocator);
    vk::destroy_image(d, view.sky_view);
    vk::destroy_image(d, view.aerial);
    vk::destroy_image(d, view.aerial_sun);
    view = AtmosphereViewState{};
}

void AtmospherePass::record_tables(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing) const {
    const vk::Functions& fn = env.device.fn;
    const VkPipelineStageFlags compute = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    timing.begin_pass(kTablesTimingName);
    // Rewritten whole (passes/pass.h: barrier_to_rewrite).
    VkImageMemoryBarrier into[2] = {barrier_to_rewrite(transmittance_.image),
                                    barrier_to_rewrite(multiscattering_.image)};
    fn.vkCmdPipelineBarrier(cmd, compute, compute, 0, 0, nullptr, 0, nullptr, 2, into);
    const gpu::AtmospherePush push{};
    fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &tables_set_, 0, nullptr);
    fn.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, transmittance_pipeline_);
    fn.vkCmdDispatch(cmd, groups(CSK_TRANSMITTANCE_WIDTH), groups(CSK_TRANSMITTANCE_HEIGHT), 1);
    VkImageMemoryBarrier written = image_barrier(transmittance_.image, VK_ACCESS_SHADER_WRITE_BIT,
                                                 VK_ACCESS_SHADER_READ_BIT, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL);
    fn.vkCmdPipelineBarrier(cmd, compute, compute, 0, 0, nullptr, 0, nullptr, 1, &written);
    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, multiscattering_pipeline_);
    fn.vkCmdDispatch(cmd, groups(CSK_MULTISCATTERING_SIZE), groups(CSK_MULTISCATTERING_SIZE), 1);
    written = image_barrier(multiscattering_.image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                            VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL);
    fn.vkCmdPipelineBarrier(cmd, compute, compute, 0, 0, nullptr, 0, nullptr, 1, &written);
    timing.end_pass();
}

void AtmospherePass::record_view(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing,
                                 const vk::Timeline& timeline, AtmosphereViewState& view,
                                 const gpu::AtmospherePush& push) const {
    const vk::Functions& fn = env.device.fn;
    const VkPipelineStageFlags compute = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    // The sky-view LUT depends on the sun and the camera's radius only; the aerial volume on
    // every push constant. Compared bit for bit: the frame setup computes them the same way
    // from the same frame parameters.
    gpu::AtmospherePush sky_view_inputs{};
    sky_view_inputs.sun_radius = push.sun_radius;
    const bool sky_view_stale = needs_recompute(timeline, timing.serial(), sky_view_inputs, &view.sky_view_content);
    const bool aerial_stale = needs_recompute(timeline, timing.serial(), push, &view.aerial_content);
    timing.begin_pass(kTimingName);
    if (sky_view_stale || aerial_stale) {
        VkImageMemoryBarrier into[3], written[3];
        uint32_t count = 0;
        for (const auto& [stale, image] : {std::pair{sky_view_stale, &view.sky_view}, std::pair{aerial_stale, &view.aerial},
                                           std::pair{aerial_stale, &view.aerial_sun}}) {
            if (!stale) continue;
            into[count] = barrier_to_rewrite(image->image);
            written[count++] = image_barrier(image->image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                                             VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL);
        }
        fn.vkCmdPipelineBarrier(cmd, compute, compute, 0, 0, nullptr, 0, nullptr, count, into);
        fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &view.set, 0, nullptr);
        fn.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
        if (sky_view_stale) {
            fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, sky_view_pipeline_);
            fn.vkCmdDispatch(cmd, groups(CSK_SKY_VIEW_WIDTH), groups(CSK_SKY_VIEW_HEIGHT), 1);
        }
        if (aerial_stale) {
            fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, aerial_pipeline_);
            fn.vkCmdDispatch(cmd, groups(CSK_AERIAL_SIZE), groups(CSK_AERIAL_SIZE), 1);
        }
        fn.vkCmdPipelineBarrier(cmd, compute, compute, 0, 0, nullptr, 0, nullptr, count, written);
    }
    // A table kept from an earlier recording was made readable by that recording's barrier,
    // which orders it before everything later in the queue.
    timing.end_pass();
}

} // namespace csk
