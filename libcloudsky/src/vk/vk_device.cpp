#include "vk_device.h"

#include <algorithm>

namespace csk::vk {
namespace {

bool find_memory_type(const Device& d, uint32_t type_bits, VkMemoryPropertyFlags required,
                      uint32_t* out_index) {
    for (uint32_t i = 0; i < d.memory_properties.memoryTypeCount; ++i) {
        if ((type_bits & (1u << i)) &&
            (d.memory_properties.memoryTypes[i].propertyFlags & required) == required) {
            *out_index = i;
            return true;
        }
    }
    return false;
}

// Returns memory to whoever gave it.
void release(const Device& d, Memory& memory) {
    if (!memory.memory) return;
    if (memory.from_host) {
        csk_vk_memory_allocation allocation{memory.memory, memory.offset, memory.mapped, memory.host_data};
        d.memory_callbacks.free(d.memory_callbacks.user_data, &allocation);
    } else {
        d.fn.vkFreeMemory(d.device, memory.memory, d.allocator); // unmaps
    }
    d.allocated_bytes -= memory.bytes;
    d.allocation_count -= 1;
    memory = Memory{};
}

// Allocates memory for `requirements` with `required` properties, mapped when they include
// HOST_VISIBLE. Through the host's callbacks when it gave them: what they return is checked
// before it is bound, so a host mistake is reported here rather than by the validation layer.
// A resource this large gains from a block of its own (the host's dedicated-allocation hint):
// the noise volumes, the weather maps, full-resolution history images.
constexpr VkDeviceSize kDedicatedHintBytes = 4u << 20;

csk_result allocate(const Device& d, const VkMemoryRequirements& requirements, VkMemoryPropertyFlags required,
                    bool image, const char* what, Memory* out) {
    uint32_t type_index = 0;
    if (!find_memory_type(d, requirements.memoryTypeBits, required, &type_index))
        return d.logger->fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                              "no memory type with properties 0x%x for %s", unsigned(required), what);
    const bool host_visible = (required & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) != 0;
    Memory memory;
    memory.bytes = requirements.size;
    if (d.memory_callbacks.allocate) {
        csk_vk_memory_request request{};
        request.size = requirements.size;
        request.alignment = requirements.alignment;
        request.memory_type_index = type_index;
        request.properties = required;
        request.purpose = what;
        request.memory_type_bits = requirements.memoryTypeBits;
        // Host-visible rings are written by the CPU and read once by the GPU: device-local
        // host-visible memory (resizable BAR) is better where there is some, never required.
        const bool host_visible_ring = (required & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) != 0;
        request.preferred_properties = host_visible_ring ? VkMemoryPropertyFlags(VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT) : 0u;
        request.resource_is_image = image ? 1u : 0u;
        request.prefers_dedicated = requirements.size >= kDedicatedHintBytes ? 1u : 0u;
        // What every frame samples (images) matters most when memory is oversubscribed.
        request.priority = image ? 1.0f : 0.5f;
        csk_vk_memory_allocation given{};
        VkResult r = d.memory_callbacks.allocate(d.memory_callbacks.user_data, &request, &given);
        if (r != VK_SUCCESS) return vulkan_failure(d, r, "the host's memory_callbacks.allocate", what);
        memory.memory = given.memory;
        memory.offset = given.offset;
        memory.mapped = given.mapped;
        memory.host_data = given.host_data;
        memory.from_host = true;
        const char* problem = nullptr;
        if (!given.memory) problem = "returned VK_SUCCESS with a null VkDeviceMemory";
        else if (requirements.alignment && given.offset % requirements.alignment != 0)
            problem = "returned an offset that is not a multiple of the requested alignment";
        else if (host_visible && !given.mapped)
            problem = "returned no mapped pointer for host-visible memory";
        if (problem) {
            if (given.memory) {
                d.allocated_bytes += memory.bytes; // release() subtracts it again
                d.allocation_count += 1;
                release(d, memory);
            } else {
                // Still a successful allocate: its free is owed (the host's own handle may hold a block).
                d.memory_callbacks.free(d.memory_callbacks.user_data, &given);
            }
            return d.logger->fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_HOST_MEMORY_CALLBACK,
                                  "the host's memory_callbacks.allocate %s (for %s, %llu bytes)", problem, what,
                                  static_cast<unsigned long long>(requirements.size));
        }
    } else {
        VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        info.allocationSize = requirements.size;
        info.memoryTypeIndex = type_index;
        VkResult r = d.fn.vkAllocateMemory(d.device, &info, d.allocator, &memory.memory);
        if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkAllocateMemory", what);
        if (host_visible) {
            r = d.fn.vkMapMemory(d.device, memory.memory, 0, VK_WHOLE_SIZE, 0, &memory.mapped);
            if (r != VK_SUCCESS) {
                d.fn.vkFreeMemory(d.device, memory.memory, d.allocator);
                return vulkan_failure(d, r, "vkMapMemory", what);
            }
        }
    }
    d.allocated_bytes += memory.bytes;
    d.allocation_count += 1;
    *out = memory;
    return CSK_SUCCESS;
}

} // namespace

csk_result vulkan_failure(const Device& d, VkResult result, const char* call, const char* what) {
    if (result == VK_ERROR_OUT_OF_HOST_MEMORY)
        return d.logger->fail(CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_LOG_ID_OUT_OF_HOST_MEMORY,
                              "%s for %s: %s", call, what, result_name(result));
    if (result == VK_ERROR_OUT_OF_DEVICE_MEMORY)
        return d.logger->fail(CSK_ERROR_OUT_OF_DEVICE_MEMORY, CSK_LOG_ID_OUT_OF_DEVICE_MEMORY,
                              "%s for %s: %s", call, what, result_name(result));
    return d.logger->fail(CSK_ERROR_VULKAN, CSK_LOG_ID_VULKAN_CALL_FAILED, "%s for %s: %s (%d)",
                          call, what, result_name(result), int(result));
}

csk_result create_image(const Device& d, VkImageType type, VkFormat format, VkExtent3D extent,
                        VkImageUsageFlags usage, const char* what, Image* out, VkFormat storage_format,
                        uint32_t array_layers) {
    Image image;
    image.format = format;
    image.extent = extent;
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    if (storage_format != VK_FORMAT_UNDEFINED) info.flags = VK_IMAGE_CREATE_MUTABLE_FORMAT_BIT;
    info.imageType = type;
    info.format = format;
    info.extent = extent;
    info.mipLevels = 1;
    info.arrayLayers = std::max(array_layers, 1u);
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkResult r = d.fn.vkCreateImage(d.device, &info, d.allocator, &image.image);
    if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkCreateImage", what);

    VkMemoryRequirements requirements;
    d.fn.vkGetImageMemoryRequirements(d.device, image.image, &requirements);
    csk_result cr = allocate(d, requirements, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, true, what, &image.memory);
    if (cr != CSK_SUCCESS) {
        destroy_image(d, image);
        return cr;
    }
    r = d.fn.vkBindImageMemory(d.device, image.image, image.memory.memory, image.memory.offset);
    if (r != VK_SUCCESS) {
        destroy_image(d, image);
        return vulkan_failure(d, r, "vkBindImageMemory", what);
    }

    VkImageViewCreateInfo view_info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view_info.image = image.image;
    view_info.viewType = type == VK_IMAGE_TYPE_3D ? VK_IMAGE_VIEW_TYPE_3D
                         : array_layers   ? VK_IMAGE_VIEW_TYPE_2D_ARRAY
                                          : VK_IMAGE_VIEW_TYPE_2D;
    view_info.format = format;
    view_info.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, std::max(array_layers, 1u)};
    r = d.fn.vkCreateImageView(d.device, &view_info, d.allocator, &image.view);
    if (r == VK_SUCCESS && storage_format != VK_FORMAT_UNDEFINED) {
        view_info.format = storage_format;
        r = d.fn.vkCreateImageView(d.device, &view_info, d.allocator, &image.storage_view);
    }
    if (r != VK_SUCCESS) {
        destroy_image(d, image);
        return vulkan_failure(d, r, "vkCreateImageView", what);
    }
    *out = image;
    return CSK_SUCCESS;
}

void destroy_image(const Device& d, Image& image) {
    if (image.storage_view) d.fn.vkDestroyImageView(d.device, image.storage_view, d.allocator);
    if (image.view) d.fn.vkDestroyImageView(d.device, image.view, d.allocator);
    if (image.image) d.fn.vkDestroyImage(d.device, image.image, d.allocator);
    release(d, image.memory);
    image = Image{};
}

csk_result create_mapped_buffer(const Device& d, VkDeviceSize size, VkBufferUsageFlags usage,
                                const char* what, Buffer* out) {
    Buffer buffer;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkResult r = d.fn.vkCreateBuffer(d.device, &info, d.allocator, &buffer.buffer);
    if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkCreateBuffer", what);
    VkMemoryRequirements requirements;
    d.fn.vkGetBufferMemoryRequirements(d.device, buffer.buffer, &requirements);
    csk_result cr = allocate(d, requirements,
                             VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, false,
                             what, &buffer.memory);
    if (cr != CSK_SUCCESS) {
        destroy_buffer(d, buffer);
        return cr;
    }
    r = d.fn.vkBindBufferMemory(d.device, buffer.buffer, buffer.memory.memory, buffer.memory.offset);
    if (r != VK_SUCCESS) {
        destroy_buffer(d, buffer);
        return vulkan_failure(d, r, "vkBindBufferMemory", what);
    }
    *out = buffer;
    return CSK_SUCCESS;
}

void destroy_buffer(const Device& d, Buffer& buffer) {
    if (buffer.buffer) d.fn.vkDestroyBuffer(d.device, buffer.buffer, d.allocator);
    release(d, buffer.memory);
    buffer = Buffer{};
}

} // namespace csk::vk
