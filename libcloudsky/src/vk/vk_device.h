// The host's device as the library sees it, and the few kinds of GPU resource the
// library owns (one dedicated allocation each: the library holds a handful of resources).
#pragma once

#include "../core/log.h"
#include "vk_functions.h"

#include <cstdint>

namespace csk::vk {

struct Device {
    Functions fn;
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    const VkAllocationCallbacks* allocator = nullptr;
    VkPhysicalDeviceProperties properties{};
    VkPhysicalDeviceMemoryProperties memory_properties{};
    uint32_t timestamp_valid_bits = 0; // of the context's queue family
    const Logger* logger = nullptr;
};

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkImageView storage_view = VK_NULL_HANDLE; // a second format's view, when one was asked for
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize bytes = 0;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent3D extent{};
};

struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize bytes = 0;
    void* mapped = nullptr; // host-visible buffers stay mapped
};

// A device-local image with one mip level and one layer, and a view of it. `what` names it
// in log messages. With a `storage_format` other than VK_FORMAT_UNDEFINED (of the same
// size class as `format`), the image is created mutable-format and gets a second view in
// that format, `storage_view`.
csk_result create_image(const Device& d, VkImageType type, VkFormat format, VkExtent3D extent,
                        VkImageUsageFlags usage, const char* what, Image* out,
                        VkFormat storage_format = VK_FORMAT_UNDEFINED);
void destroy_image(const Device& d, Image& image);

// A host-visible, coherent, persistently mapped buffer.
csk_result create_mapped_buffer(const Device& d, VkDeviceSize size, VkBufferUsageFlags usage,
                                const char* what, Buffer* out);
void destroy_buffer(const Device& d, Buffer& buffer);

// Maps a failed VkResult to a csk_result, logging the call that failed.
csk_result vulkan_failure(const Device& d, VkResult result, const char* call, const char* what);

} // namespace csk::vk
