// A minimal headless Vulkan host for our samples, tests and benchmark: instance (with the
// Khronos validation layer on request), device with one compute queue, and the few
// helpers they need. Not part of cloudsky's API.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace host {

struct VulkanOptions {
    bool validation = false;      // enable VK_LAYER_KHRONOS_validation and count its messages
    bool synchronization = false; // also its synchronization validation
    std::string device_filter;    // substring of the device name; empty: first discrete, else first
    // Presentation (the windowed host): extensions to enable, a hook run right after the
    // instance is created (to make the window's surface), and which queue families can
    // present; the queue family chosen must then be one of them.
    std::vector<const char*> instance_extensions, device_extensions;
    std::function<bool(VkInstance, std::string* error)> after_instance;
    std::function<bool(VkPhysicalDevice, uint32_t family)> can_present;
};

// An image the host owns and shares with cloudsky.
struct HostImage {
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkImageUsageFlags usage = 0;
    uint32_t width = 0, height = 0;
};

// A host-visible, mapped buffer (staging for uploads).
struct HostBuffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    void* mapped = nullptr;
    VkDeviceSize size = 0;
};

// Whether `format` is a depth(-stencil) format: its view and copies take the depth aspect.
bool is_depth_format(VkFormat format);

class HeadlessVulkan {
  public:
    HeadlessVulkan() = default;
    ~HeadlessVulkan();
    HeadlessVulkan(const HeadlessVulkan&) = delete;
    HeadlessVulkan& operator=(const HeadlessVulkan&) = delete;

    // Returns false and fills `error` when no usable device exists.
    bool init(const VulkanOptions& options, std::string* error);

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physical_device() const { return physical_device_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queue_family() const { return queue_family_; }
    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    std::string driver_description() const; // e.g. "Mesa 22.3.6" or the packed driver version
    uint32_t api_version() const { return api_version_; }

    // Validation messages (warnings and errors) seen so far, with their text. Collected from
    // any thread; read them while no other thread calls Vulkan.
    const std::vector<std::string>& validation_messages() const { return messages_; }
    // Drops the messages from index `first` on (for tests that provoke one on purpose).
    void forget_validation_messages_from(size_t first) {
        if (first < messages_.size()) messages_.resize(first);
    }

    bool create_image(uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage, HostImage* out,
                      std::string* error);
    void destroy_image(HostImage& image);
    bool create_host_buffer(VkDeviceSize size, VkBufferUsageFlags usage, HostBuffer* out, std::string* error);
    void destroy_buffer(HostBuffer& buffer);

    // One-off command buffer: records with `record`, submits and waits.
    bool run_commands(const std::function<void(VkCommandBuffer)>& record, std::string* error);

    // Fills a whole image (one mip, one layer) with `bytes` as the image stores texels, and
    // leaves it in `layout`, ready for `stage` / `access` (a one-off command buffer, waited for).
    bool upload(const HostImage& image, const void* bytes, size_t size, VkImageLayout layout,
                VkPipelineStageFlags stage, VkAccessFlags access, std::string* error);

    // Copies a whole RGBA32F image (in TRANSFER_SRC_OPTIMAL layout) to host memory.
    bool read_rgba32f(const HostImage& image, std::vector<float>* pixels, std::string* error);
    // The same for any format: `pixel_bytes` per pixel, as the image stores them.
    bool read_bytes(const HostImage& image, uint32_t pixel_bytes, std::vector<uint8_t>* bytes, std::string* error);

    VkCommandPool command_pool() const { return command_pool_; }
    uint32_t find_memory_type(uint32_t bits, VkMemoryPropertyFlags flags) const;

  private:
    static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT types,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    uint32_t api_version_ = VK_API_VERSION_1_1;
    VkCommandPool command_pool_ = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memory_properties_{};
    std::string driver_name_;
    std::vector<std::string> messages_;
    std::mutex messages_mutex_;
};

} // namespace host
