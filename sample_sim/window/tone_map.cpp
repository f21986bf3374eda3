#include "tone_map.h"

#include "tone_map_comp.h" // generated: kToneMapComp_spv (sample_sim/CMakeLists.txt)

namespace sim {
namespace {

struct Push {
    float exposure;
    uint32_t encode_srgb;
};

bool check(VkResult r, const char* what, std::string* error) {
    if (r == VK_SUCCESS) return true;
    *error = std::string("tone map: ") + what + " failed (VkResult " + std::to_string(int(r)) + ")";
    return false;
}

} // namespace

ToneMap::~ToneMap() {
    destroy();
}

bool ToneMap::init(host::HeadlessVulkan& vulkan, std::string* error) {
    vulkan_ = &vulkan;
    const VkDevice device = vulkan.device();
    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = sampler.minFilter = VK_FILTER_NEAREST; // texelFetch: one texel per pixel
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    if (!check(vkCreateSampler(device, &sampler, nullptr, &sampler_), "vkCreateSampler", error)) return false;
    const VkDescriptorSetLayoutBinding bindings[2] = {
        {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
        {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}};
    VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.bindingCount = 2;
    set_info.pBindings = bindings;
    if (!check(vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout_), "vkCreateDescriptorSetLayout",
               error))
        return false;
    const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push)};
    VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &set_layout_;
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push;
    if (!check(vkCreatePipelineLayout(device, &layout_info, nullptr, &layout_), "vkCreatePipelineLayout", error))
        return false;
    VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    module_info.codeSize = sizeof kToneMapComp_spv;
    module_info.pCode = kToneMapComp_spv;
    VkShaderModule module = VK_NULL_HANDLE;
    if (!check(vkCreateShaderModule(device, &module_info, nullptr, &module), "vkCreateShaderModule", error))
        return false;
    VkComputePipelineCreateInfo pipeline{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    pipeline.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    pipeline.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pipeline.stage.module = module;
    pipeline.stage.pName = "main";
    pipeline.layout = layout_;
    const VkResult r = vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &pipeline, nullptr, &pipeline_);
    vkDestroyShaderModule(device, module, nullptr);
    if (!check(r, "vkCreateComputePipelines", error)) return false;
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1},
                                           {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1}};
    VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool.maxSets = 1;
    pool.poolSizeCount = 2;
    pool.pPoolSizes = sizes;
    if (!check(vkCreateDescriptorPool(device, &pool, nullptr, &pool_), "vkCreateDescriptorPool", error)) return false;
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = pool_;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &set_layout_;
    return check(vkAllocateDescriptorSets(device, &alloc, &set_), "vkAllocateDescriptorSets", error);
}

void ToneMap::destroy() {
    if (!vulkan_) return;
    const VkDevice device = vulkan_->device();
    if (output_.image) vulkan_->destroy_image(output_);
    if (pool_) vkDestroyDescriptorPool(device, pool_, nullptr);
    if (pipeline_) vkDestroyPipeline(device, pipeline_, nullptr);
    if (layout_) vkDestroyPipelineLayout(device, layout_, nullptr);
    if (set_layout_) vkDestroyDescriptorSetLayout(device, set_layout_, nullptr);
    if (sampler_) vkDestroySampler(device, sampler_, nullptr);
    sampler_ = VK_NULL_HANDLE;
    set_layout_ = VK_NULL_HANDLE;
    layout_ = VK_NULL_HANDLE;
    pipeline_ = VK_NULL_HANDLE;
    pool_ = VK_NULL_HANDLE;
    set_ = VK_NULL_HANDLE;
    mapped_from_ = VK_NULL_HANDLE;
    vulkan_ = nullptr;
}

bool ToneMap::record(VkCommandBuffer cmd, const host::HostImage& color, VkImageLayout layout, float exposure,
                     bool encode_srgb, std::string* error) {
    if (color.image != mapped_from_) {
        // The frame's image was remade (a resize): frames in flight may still use the output.
        vkDeviceWaitIdle(vulkan_->device());
        if (output_.image) vulkan_->destroy_image(output_);
        mapped_from_ = VK_NULL_HANDLE;
        if (!vulkan_->create_image(color.width, color.height, VK_FORMAT_R16G16B16A16_SFLOAT,
                                   VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, &output_, error))
            return false;
        const VkDescriptorImageInfo radiance{sampler_, color.view, VK_IMAGE_LAYOUT_GENERAL};
        const VkDescriptorImageInfo display{VK_NULL_HANDLE, output_.view, VK_IMAGE_LAYOUT_GENERAL};
        VkWriteDescriptorSet writes[2] = {{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}, {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}};
        writes[0].dstSet = writes[1].dstSet = set_;
        writes[0].dstBinding = 0;
        writes[0].descriptorCount = 1;
        writes[0].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        writes[0].pImageInfo = &radiance;
        writes[1].dstBinding = 1;
        writes[1].descriptorCount = 1;
        writes[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
        writes[1].pImageInfo = &display;
        vkUpdateDescriptorSets(vulkan_->device(), 2, writes, 0, nullptr);
        mapped_from_ = color.image;
    }
    VkImageMemoryBarrier b[2] = {{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER}, {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER}};
    // The frame: cloudsky's (or the scene's copy's) writes -> sampled, in GENERAL.
    b[0].srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    b[0].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    b[0].oldLayout = layout;
    b[0].newLayout = VK_IMAGE_LAYOUT_GENERAL;
    b[0].image = color.image;
    // The output: rewritten whole (the previous frame's blit of it came first in the queue).
    b[1].dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    b[1].oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b[1].newLayout = VK_IMAGE_LAYOUT_GENERAL;
    b[1].image = output_.image;
    for (auto& barrier : b) {
        barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    }
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0, nullptr, 2, b);
    const Push push{exposure, encode_srgb ? 1u : 0u};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set_, 0, nullptr);
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
    vkCmdDispatch(cmd, (color.width + 7) / 8, (color.height + 7) / 8, 1);
    // The frame back to its layout; whatever comes next (the read back, the next frame's
    // writes) waits for the shader's reads.
    b[0].srcAccessMask = VK_ACCESS_SHADER_READ_BIT;
    b[0].dstAccessMask = 0;
    b[0].oldLayout = VK_IMAGE_LAYOUT_GENERAL;
    b[0].newLayout = layout;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr,
                         0, nullptr, 1, b);
    return true;
}

} // namespace sim
