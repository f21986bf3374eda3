// The host's device as the library sees it, and the few kinds of GPU resource the
// library owns: images and buffers, one allocation each (the library holds a handful of
// resources), from the host's memory callbacks when it gave them, else vkAllocateMemory.
#pragma once

#include "../core/log.h"
#include "vk_functions.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <atomic>
#include <cstdint>

namespace csk::vk {

struct Device {
    Functions fn;
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    const VkAllocationCallbacks* allocator = nullptr;
    csk_vk_memory_callbacks memory_callbacks{}; // allocate == nullptr: our own allocations
    VkPhysicalDeviceProperties properties{};
    VkPhysicalDeviceMemoryProperties memory_properties{};
    uint32_t timestamp_valid_bits = 0;  // of the context's queue family
    VkQueueFlags queue_flags = 0;       // of the context's queue family
    uint32_t api_version = 0;          // the host's instance version
    const Logger* logger = nullptr;

    // Every live device-memory allocation, for csk_get_memory_usage. Atomic: views are
    // created and destroyed while other threads record.
    mutable std::atomic<uint64_t> allocated_bytes{0};
    mutable std::atomic<uint32_t> allocation_count{0};
};

// One piece of device memory: a whole VkDeviceMemory of ours, or the host's sub-allocation.
struct Memory {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize offset = 0;
    VkDeviceSize bytes = 0;
    void* mapped = nullptr;         // host-visible memory: the first byte, mapped
    void* host_data = nullptr;      // the host's handle for its free callback
    bool from_host = false;         // allocated through csk_vk_memory_callbacks
};

struct Image {
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkImageView storage_view = VK_NULL_HANDLE; // a second format's view, when one was asked for
    Memory memory;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent3D extent{};
    VkDeviceSize bytes() const { return memory.bytes; }
};

struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    Memory memory;
    void* mapped() const { return memory.mapped; } // host-visible buffers stay mapped
    VkDeviceSize bytes() const { return memory.bytes; }
};

// A device-local image with one mip level and one layer, and a view of it. `what` names it
// in log messages and in the host's memory callback. With a `storage_format` other than
// VK_FORMAT_UNDEFINED (of the same size class as `format`), the image is created
// mutable-format and gets a second view in that format, `storage_view`. With `array_layers`
// above 0 (2D only) it has that many layers and its view is a 2D array of them all.
csk_result create_image(const Device& d, VkImageType type, VkFormat format, VkExtent3D extent,
                        VkImageUsageFlags usage, const char* what, Image* out,
                        VkFormat storage_format = VK_FORMAT_UNDEFINED, uint32_t array_layers = 0);
void destroy_image(const Device& d, Image& image);

// A host-visible, coherent, persistently mapped buffer.
csk_result create_mapped_buffer(const Device& d, VkDeviceSize size, VkBufferUsageFlags usage,
                                const char* what, Buffer* out);
void destroy_buffer(const Device& d, Buffer& buffer);

// Maps a failed VkResult to a csk_result, logging the call that failed.
csk_result vulkan_failure(const Device& d, VkResult result, const char* call, const char* what);

} // namespace csk::vk
