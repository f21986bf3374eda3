#include "vk_pipeline.h"

namespace csk::vk {

csk_result create_shader_module(const Device& d, ShaderCode code, const char* what,
                                VkShaderModule* out) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = code.bytes;
    info.pCode = code.words;
    VkResult r = d.fn.vkCreateShaderModule(d.device, &info, d.allocator, out);
    return r == VK_SUCCESS ? CSK_SUCCESS : vulkan_failure(d, r, "vkCreateShaderModule", what);
}

csk_result create_compute_pipeline(const Device& d, VkPipelineCache cache, VkShaderModule module,
                                   VkPipelineLayout layout, uint32_t flags, const char* what,
                                   VkPipeline* out) {
    VkSpecializationMapEntry entry{0, 0, sizeof(uint32_t)};
    VkSpecializationInfo specialization{1, &entry, sizeof flags, &flags};
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = module;
    info.stage.pName = "main";
    info.stage.pSpecializationInfo = &specialization;
    info.layout = layout;
    VkResult r = d.fn.vkCreateComputePipelines(d.device, cache, 1, &info, d.allocator, out);
    return r == VK_SUCCESS ? CSK_SUCCESS : vulkan_failure(d, r, "vkCreateComputePipelines", what);
}

csk_result FlagPipelines::get(const Device& d, VkPipelineCache cache, HostMemory& host, VkShaderModule module,
                              VkPipelineLayout layout, uint32_t flags, const char* what, VkPipeline* out) {
    for (uint32_t i = 0; i < count_; ++i) {
        if (entries_[i].flags == flags) {
            *out = entries_[i].pipeline;
            return CSK_SUCCESS;
        }
    }
    if (count_ == capacity_) {
        const uint32_t capacity = capacity_ ? 2 * capacity_ : 16;
        auto* grown = static_cast<Entry*>(host.allocate(capacity * sizeof(Entry), alignof(Entry)));
        if (!grown)
            return d.logger->fail(CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_LOG_ID_OUT_OF_HOST_MEMORY,
                                  "out of host memory for the %s's pipeline list", what);
        for (uint32_t i = 0; i < count_; ++i) grown[i] = entries_[i];
        if (entries_) host.free(entries_, capacity_ * sizeof(Entry));
        entries_ = grown;
        capacity_ = capacity;
    }
    VkPipeline pipeline = VK_NULL_HANDLE;
    csk_result r = create_compute_pipeline(d, cache, module, layout, flags, what, &pipeline);
    if (r != CSK_SUCCESS) return r;
    entries_[count_++] = {flags, pipeline};
    *out = pipeline;
    return CSK_SUCCESS;
}

void FlagPipelines::destroy(const Device& d, HostMemory& host) {
    for (uint32_t i = 0; i < count_; ++i) d.fn.vkDestroyPipeline(d.device, entries_[i].pipeline, d.allocator);
    if (entries_) host.free(entries_, capacity_ * sizeof(Entry));
    entries_ = nullptr;
    count_ = capacity_ = 0;
}

} // namespace csk::vk

#include "csk_shader_interface.h"

namespace csk::vk {

csk_result create_storage_image_kernel(const Device& d, VkPipelineCache cache, ShaderCode code, uint32_t push_bytes,
                                       VkImageView target, const char* what, StorageImageKernel* out) {
    return create_storage_image_kernel(d, cache, code, push_bytes, &target, 1, what, out);
}

csk_result create_storage_image_kernel(const Device& d, VkPipelineCache cache, ShaderCode code, uint32_t push_bytes,
                                       const VkImageView* targets, uint32_t target_count, const char* what,
                                       StorageImageKernel* out) {
    StorageImageKernel k;
    k.push_bytes = push_bytes;
    *out = k;
    VkDescriptorSetLayoutBinding binding{CSK_BINDING_GEN_TARGET, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, target_count,
                                         VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.bindingCount = 1;
    set_info.pBindings = &binding;
    VkResult r = d.fn.vkCreateDescriptorSetLayout(d.device, &set_info, d.allocator, &out->set_layout);
    if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkCreateDescriptorSetLayout", what);

    VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
    VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &out->set_layout;
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push;
    r = d.fn.vkCreatePipelineLayout(d.device, &layout_info, d.allocator, &out->layout);
    if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkCreatePipelineLayout", what);

    VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, target_count};
    VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool_info.maxSets = 1;
    pool_info.poolSizeCount = 1;
    pool_info.pPoolSizes = &pool_size;
    r = d.fn.vkCreateDescriptorPool(d.device, &pool_info, d.allocator, &out->pool);
    if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkCreateDescriptorPool", what);
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = out->pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &out->set_layout;
    r = d.fn.vkAllocateDescriptorSets(d.device, &alloc, &out->set);
    if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkAllocateDescriptorSets", what);
    VkDescriptorImageInfo images[4];
    if (target_count > 4) return vulkan_failure(d, VK_ERROR_INITIALIZATION_FAILED, "too many targets", what);
    for (uint32_t i = 0; i < target_count; ++i) images[i] = {VK_NULL_HANDLE, targets[i], VK_IMAGE_LAYOUT_GENERAL};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = out->set;
    write.dstBinding = CSK_BINDING_GEN_TARGET;
    write.descriptorCount = target_count;
    write.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    write.pImageInfo = images;
    d.fn.vkUpdateDescriptorSets(d.device, 1, &write, 0, nullptr);

    VkShaderModule module = VK_NULL_HANDLE;
    csk_result cr = create_shader_module(d, code, what, &module);
    if (cr != CSK_SUCCESS) return cr;
    cr = create_compute_pipeline(d, cache, module, out->layout, 0, what, &out->pipeline);
    d.fn.vkDestroyShaderModule(d.device, module, d.allocator);
    return cr;
}

void destroy_storage_image_kernel(const Device& d, StorageImageKernel& k) {
    if (k.pipeline) d.fn.vkDestroyPipeline(d.device, k.pipeline, d.allocator);
    if (k.pool) d.fn.vkDestroyDescriptorPool(d.device, k.pool, d.allocator);
    if (k.layout) d.fn.vkDestroyPipelineLayout(d.device, k.layout, d.allocator);
    if (k.set_layout) d.fn.vkDestroyDescriptorSetLayout(d.device, k.set_layout, d.allocator);
    k = StorageImageKernel{};
}

void dispatch_storage_image_kernel(const Device& d, VkCommandBuffer cmd, const StorageImageKernel& k,
                                   const void* push, const uint32_t groups[3]) {
    d.fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, k.pipeline);
    d.fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, k.layout, 0, 1, &k.set, 0, nullptr);
    d.fn.vkCmdPushConstants(cmd, k.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, k.push_bytes, push);
    d.fn.vkCmdDispatch(cmd, groups[0], groups[1], groups[2]);
}

} // namespace csk::vk
