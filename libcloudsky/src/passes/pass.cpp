#include "pass.h"

namespace csk {

csk_result create_pass_layouts(const PassEnvironment& env, const VkDescriptorSetLayoutBinding* bindings,
                               uint32_t binding_count, const char* what, VkDescriptorSetLayout* set_layout,
                               VkPipelineLayout* layout, uint32_t push_constant_bytes) {
    const vk::Device& d = env.device;
    VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.bindingCount = binding_count;
    set_info.pBindings = bindings;
    VkResult vr = d.fn.vkCreateDescriptorSetLayout(d.device, &set_info, d.allocator, set_layout);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateDescriptorSetLayout", what);
    VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = set_layout;
    const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_bytes};
    if (push_constant_bytes) {
        layout_info.pushConstantRangeCount = 1;
        layout_info.pPushConstantRanges = &push;
    }
    vr = d.fn.vkCreatePipelineLayout(d.device, &layout_info, d.allocator, layout);
    return vr == VK_SUCCESS ? CSK_SUCCESS : vk::vulkan_failure(d, vr, "vkCreatePipelineLayout", what);
}

csk_result create_frame_sets(const PassEnvironment& env, VkDescriptorSetLayout layout, uint32_t samplers,
                             uint32_t storage_images, const char* what, VkDescriptorPool* pool,
                             VkDescriptorSet* sets) {
    const vk::Device& d = env.device;
    const uint32_t n = env.frames_in_flight;
    const VkDescriptorPoolSize sizes[] = {
        {env.frame_params_type(), n},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, samplers * n},
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, storage_images * n},
    };
    VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = n;
    pool_info.poolSizeCount = 3;
    pool_info.pPoolSizes = sizes;
    VkResult vr = d.fn.vkCreateDescriptorPool(d.device, &pool_info, d.allocator, pool);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateDescriptorPool", what);
    VkDescriptorSetLayout layouts[kMaxFramesInFlight];
    for (uint32_t i = 0; i < n; ++i) layouts[i] = layout;
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = *pool;
    alloc.descriptorSetCount = n;
    alloc.pSetLayouts = layouts;
    vr = d.fn.vkAllocateDescriptorSets(d.device, &alloc, sets);
    return vr == VK_SUCCESS ? CSK_SUCCESS : vk::vulkan_failure(d, vr, "vkAllocateDescriptorSets", what);
}

} // namespace csk
