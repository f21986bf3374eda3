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

} // namespace csk::vk
