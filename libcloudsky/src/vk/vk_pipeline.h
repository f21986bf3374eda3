// Compute pipelines from embedded SPIR-V.
#pragma once

#include "vk_device.h"

#include <cstddef>
#include <cstdint>

namespace csk::vk {

struct ShaderCode {
    const uint32_t* words;
    size_t bytes;
};

csk_result create_shader_module(const Device& d, ShaderCode code, const char* what,
                                VkShaderModule* out);

// A compute pipeline whose specialization constant 0 is `flags` (uint32).
csk_result create_compute_pipeline(const Device& d, VkPipelineCache cache, VkShaderModule module,
                                   VkPipelineLayout layout, uint32_t flags, const char* what,
                                   VkPipeline* out);

} // namespace csk::vk
