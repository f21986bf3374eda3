#include "vk_device.h"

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

csk_result allocate(const Device& d, const VkMemoryRequirements& requirements,
                    VkMemoryPropertyFlags required, const char* what, VkDeviceMemory* out) {
    uint32_t type_index = 0;
    if (!find_memory_type(d, requirements.memoryTypeBits, required, &type_index))
        return d.logger->fail(CSK_ERROR_UNSUPPORTED_DEVICE, CSK_LOG_ID_DEVICE_MISSING_FEATURE,
                              "no memory type with properties 0x%x for %s", unsigned(required), what);
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = requirements.size;
    info.memoryTypeIndex = type_index;
    VkResult r = d.fn.vkAllocateMemory(d.device, &info, d.allocator, out);
    if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkAllocateMemory", what);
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
                        VkImageUsageFlags usage, const char* what, Image* out, VkFormat storage_format) {
    Image image;
    image.format = format;
    image.extent = extent;
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    if (storage_format != VK_FORMAT_UNDEFINED) info.flags = VK_IMAGE_CREATE_MUTABLE_FORMAT_BIT;
    info.imageType = type;
    info.format = format;
    info.extent = extent;
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkResult r = d.fn.vkCreateImage(d.device, &info, d.allocator, &image.image);
    if (r != VK_SUCCESS) return vulkan_failure(d, r, "vkCreateImage", what);

    VkMemoryRequirements requirements;
    d.fn.vkGetImageMemoryRequirements(d.device, image.image, &requirements);
    csk_result cr = allocate(d, requirements, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, what, &image.memory);
    if (cr != CSK_SUCCESS) {
        destroy_image(d, image);
        return cr;
    }
    image.bytes = requirements.size;
    r = d.fn.vkBindImageMemory(d.device, image.image, image.memory, 0);
    if (r != VK_SUCCESS) {
        destroy_image(d, image);
        return vulkan_failure(d, r, "vkBindImageMemory", what);
    }

    VkImageViewCreateInfo view_info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view_info.image = image.image;
    view_info.viewType = type == VK_IMAGE_TYPE_3D ? VK_IMAGE_VIEW_TYPE_3D : VK_IMAGE_VIEW_TYPE_2D;
    view_info.format = format;
    view_info.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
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
    if (image.memory) d.fn.vkFreeMemory(d.device, image.memory, d.allocator);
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
                             VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                             what, &buffer.memory);
    if (cr != CSK_SUCCESS) {
        destroy_buffer(d, buffer);
        return cr;
    }
    buffer.bytes = requirements.size;
    r = d.fn.vkBindBufferMemory(d.device, buffer.buffer, buffer.memory, 0);
    if (r == VK_SUCCESS) r = d.fn.vkMapMemory(d.device, buffer.memory, 0, VK_WHOLE_SIZE, 0, &buffer.mapped);
    if (r != VK_SUCCESS) {
        destroy_buffer(d, buffer);
        return vulkan_failure(d, r, "vkBindBufferMemory/vkMapMemory", what);
    }
    *out = buffer;
    return CSK_SUCCESS;
}

void destroy_buffer(const Device& d, Buffer& buffer) {
    if (buffer.buffer) d.fn.vkDestroyBuffer(d.device, buffer.buffer, d.allocator);
    if (buffer.memory) d.fn.vkFreeMemory(d.device, buffer.memory, d.allocator); // unmaps
    buffer = Buffer{};
}

} // namespace csk::vk
