// The Vulkan entry points the library calls, loaded from the host's
// vkGetInstanceProcAddr / vkGetDeviceProcAddr: no loader is linked into the host.
#pragma once

#ifndef VK_NO_PROTOTYPES
#define VK_NO_PROTOTYPES
#endif
#include <vulkan/vulkan_core.h>

namespace csk::vk {

#define CSK_VK_INSTANCE_FUNCTIONS(X)                                                               \
    X(vkGetDeviceProcAddr)                                                                         \
    X(vkGetPhysicalDeviceProperties)                                                               \
    X(vkGetPhysicalDeviceMemoryProperties)                                                         \
    X(vkGetPhysicalDeviceFormatProperties)                                                         \
    X(vkGetPhysicalDeviceQueueFamilyProperties)

#define CSK_VK_DEVICE_FUNCTIONS(X)                                                                 \
    X(vkCreateImage)                                                                               \
    X(vkDestroyImage)                                                                              \
    X(vkCreateImageView)                                                                           \
    X(vkDestroyImageView)                                                                          \
    X(vkCreateBuffer)                                                                              \
    X(vkDestroyBuffer)                                                                             \
    X(vkGetImageMemoryRequirements)                                                                \
    X(vkGetBufferMemoryRequirements)                                                               \
    X(vkAllocateMemory)                                                                            \
    X(vkFreeMemory)                                                                                \
    X(vkBindImageMemory)                                                                           \
    X(vkBindBufferMemory)                                                                          \
    X(vkMapMemory)                                                                                 \
    X(vkUnmapMemory)                                                                               \
    X(vkCreateSampler)                                                                             \
    X(vkDestroySampler)                                                                            \
    X(vkCreateDescriptorSetLayout)                                                                 \
    X(vkDestroyDescriptorSetLayout)                                                                \
    X(vkCreatePipelineLayout)                                                                      \
    X(vkDestroyPipelineLayout)                                                                     \
    X(vkCreateShaderModule)                                                                        \
    X(vkDestroyShaderModule)                                                                       \
    X(vkCreateComputePipelines)                                                                    \
    X(vkDestroyPipeline)                                                                           \
    X(vkCreatePipelineCache)                                                                       \
    X(vkDestroyPipelineCache)                                                                      \
    X(vkCreateDescriptorPool)                                                                      \
    X(vkDestroyDescriptorPool)                                                                     \
    X(vkAllocateDescriptorSets)                                                                    \
    X(vkUpdateDescriptorSets)                                                                      \
    X(vkCreateQueryPool)                                                                           \
    X(vkDestroyQueryPool)                                                                          \
    X(vkGetQueryPoolResults)                                                                       \
    X(vkCmdBindPipeline)                                                                           \
    X(vkCmdBindDescriptorSets)                                                                     \
    X(vkCmdPushConstants)                                                                          \
    X(vkCmdDispatch)                                                                               \
    X(vkCmdPipelineBarrier)                                                                        \
    X(vkCmdResetQueryPool)                                                                         \
    X(vkCmdFillBuffer)                                                                             \
    X(vkCmdCopyImage)                                                                              \
    X(vkCmdCopyBufferToImage)                                                                      \
    X(vkCmdWriteTimestamp)

struct Functions {
#define CSK_VK_DECLARE(name) PFN_##name name = nullptr;
    CSK_VK_INSTANCE_FUNCTIONS(CSK_VK_DECLARE)
    CSK_VK_DEVICE_FUNCTIONS(CSK_VK_DECLARE)
#undef CSK_VK_DECLARE

    // Loads every entry point; returns the name of the first that is missing, or nullptr.
    const char* load(PFN_vkGetInstanceProcAddr get_instance_proc_addr,
                     PFN_vkGetDeviceProcAddr get_device_proc_addr, VkInstance instance,
                     VkDevice device);
};

// "VK_ERROR_OUT_OF_DEVICE_MEMORY" etc., for log messages.
const char* result_name(VkResult result);

} // namespace csk::vk
