// Compute pipelines from embedded SPIR-V.
#pragma once

#include "vk_device.h"

#include "../core/host_memory.h"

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

// The pipelines of one shader module by their specialization flags, each created on first
// use. A frame uses a handful of flag combinations, so a short list in the host's memory
// (searched in order) serves better than a table over every combination. Not thread-safe:
// the context calls it under its lock.
class FlagPipelines {
  public:
    FlagPipelines() = default;
    FlagPipelines(const FlagPipelines&) = delete;
    FlagPipelines& operator=(const FlagPipelines&) = delete;

    csk_result get(const Device& d, VkPipelineCache cache, HostMemory& host, VkShaderModule module,
                   VkPipelineLayout layout, uint32_t flags, const char* what, VkPipeline* out);
    // Destroys every pipeline; the GPU must no longer use them.
    void destroy(const Device& d, HostMemory& host);

  private:
    struct Entry {
        uint32_t flags;
        VkPipeline pipeline;
    };
    Entry* entries_ = nullptr;
    uint32_t count_ = 0, capacity_ = 0;
};

} // namespace csk::vk

namespace csk::vk {

// A compute kernel that writes storage images (binding CSK_BINDING_GEN_TARGET) and reads
// a push-constant block: the shape of the generation passes.
struct StorageImageKernel {
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    uint32_t push_bytes = 0;
};

csk_result create_storage_image_kernel(const Device& d, VkPipelineCache cache, ShaderCode code, uint32_t push_bytes,
                                       VkImageView target, const char* what, StorageImageKernel* out);
// The same with an array of up to 4 storage images at that binding (`targets[i]` is element i).
csk_result create_storage_image_kernel(const Device& d, VkPipelineCache cache, ShaderCode code, uint32_t push_bytes,
                                       const VkImageView* targets, uint32_t target_count, const char* what,
                                       StorageImageKernel* out);
void destroy_storage_image_kernel(const Device& d, StorageImageKernel& kernel);
// Binds the kernel, pushes `push` and dispatches `groups` workgroups.
void dispatch_storage_image_kernel(const Device& d, VkCommandBuffer cmd, const StorageImageKernel& kernel,
                                   const void* push, const uint32_t groups[3]);

} // namespace csk::vk
