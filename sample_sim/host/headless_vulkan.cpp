#include "headless_vulkan.h"

#include <cstring>

namespace host {
namespace {

bool layer_available(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    for (const auto& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

bool instance_extension_available(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceExtensionProperties(nullptr, &count, nullptr);
    std::vector<VkExtensionProperties> exts(count);
    vkEnumerateInstanceExtensionProperties(nullptr, &count, exts.data());
    for (const auto& e : exts)
        if (std::strcmp(e.extensionName, name) == 0) return true;
    return false;
}

std::string vk_error(const char* call, VkResult r) {
    return std::string(call) + " failed (VkResult " + std::to_string(int(r)) + ")";
}

} // namespace

VKAPI_ATTR VkBool32 VKAPI_CALL HeadlessVulkan::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                          VkDebugUtilsMessageTypeFlagsEXT,
                                                          const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                          void* user) {
    auto* self = static_cast<HeadlessVulkan*>(user);
    std::lock_guard<std::mutex> lock(self->messages_mutex_); // the layer reports from every recording thread
    self->messages_.push_back(data && data->pMessage ? data->pMessage : "(no message)");
    return VK_FALSE;
}

HeadlessVulkan::~HeadlessVulkan() {
    if (device_) {
        vkDeviceWaitIdle(device_);
        if (command_pool_) vkDestroyCommandPool(device_, command_pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
    }
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

bool HeadlessVulkan::init(const VulkanOptions& options, std::string* error) {
    uint32_t loader_version = VK_API_VERSION_1_0;
    vkEnumerateInstanceVersion(&loader_version);
    api_version_ = loader_version >= VK_API_VERSION_1_2 ? VK_API_VERSION_1_2 : VK_API_VERSION_1_1;

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "cloudsky host";
    app.apiVersion = api_version_;

    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    const char* kValidation = "VK_LAYER_KHRONOS_validation";
    if (options.validation) {
        if (!layer_available(kValidation)) {
            *error = "validation requested but VK_LAYER_KHRONOS_validation is not installed "
                     "(Debian: vulkan-validationlayers)";
            return false;
        }
        if (!instance_extension_available(VK_EXT_DEBUG_UTILS_EXTENSION_NAME)) {
            *error = "validation requested but VK_EXT_debug_utils is not available";
            return false;
        }
        layers.push_back(kValidation);
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }

    for (const char* e : options.instance_extensions) extensions.push_back(e);

    VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = &HeadlessVulkan::on_message;
    messenger_info.pUserData = this;

    VkValidationFeatureEnableEXT sync_feature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = &sync_feature;

    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledLayerCount = uint32_t(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    if (options.validation) {
        // Messages during instance creation go to the messenger too.
        info.pNext = &messenger_info;
        if (options.synchronization) messenger_info.pNext = &features;
    }
    VkResult r = vkCreateInstance(&info, nullptr, &instance_);
    if (r != VK_SUCCESS) {
        *error = vk_error("vkCreateInstance", r);
        return false;
    }
    if (options.validation) {
        messenger_info.pNext = nullptr;
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
        if (!create || create(instance_, &messenger_info, nullptr, &messenger_) != VK_SUCCESS) {
            *error = "could not create the debug messenger";
            return false;
        }
    }

    if (options.after_instance && !options.after_instance(instance_, error)) return false;

    uint32_t count = 0;
    vkEnumeratePhysicalDevices(instance_, &count, nullptr);
    std::vector<VkPhysicalDevice> devices(count);
    vkEnumeratePhysicalDevices(instance_, &count, devices.data());
    int chosen = -1;
    for (uint32_t i = 0; i < count; ++i) {
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(devices[i], &p);
        if (p.apiVersion < VK_API_VERSION_1_1) continue;
        if (!options.device_filter.empty()) {
            if (std::string(p.deviceName).find(options.device_filter) != std::string::npos) {
                chosen = int(i);
                break;
            }
            continue;
        }
        if (chosen < 0 || p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU) chosen = int(i);
        if (p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU) break;
    }
    if (chosen < 0) {
        *error = options.device_filter.empty() ? "no Vulkan 1.1 device found (Debian: mesa-vulkan-drivers)"
                                               : "no Vulkan device matches '" + options.device_filter + "'";
        return false;
    }
    physical_device_ = devices[size_t(chosen)];
    vkGetPhysicalDeviceProperties(physical_device_, &properties_);
    vkGetPhysicalDeviceMemoryProperties(physical_device_, &memory_properties_);
    if (properties_.apiVersion >= VK_API_VERSION_1_2 && api_version_ >= VK_API_VERSION_1_2) {
        VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
        VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
        props2.pNext = &driver;
        vkGetPhysicalDeviceProperties2(physical_device_, &props2);
        driver_name_ = std::string(driver.driverName) + " " + driver.driverInfo;
    }

    uint32_t family_count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_device_, &family_count, nullptr);
    std::vector<VkQueueFamilyProperties> families(family_count);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_device_, &family_count, families.data());
    int family = -1;
    for (uint32_t i = 0; i < family_count; ++i) {
        if (options.can_present && !options.can_present(physical_device_, i)) continue;
        // Prefer a family with graphics too: a real engine's main queue.
        if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
            if (family < 0 || (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT)) family = int(i);
            if (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) break;
        }
    }
    if (family < 0) {
        *error = options.can_present ? "the device has no compute queue that can present to the window"
                                     : "the device has no compute queue";
        return false;
    }
    queue_family_ = uint32_t(family);
    float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue_info.queueFamilyIndex = queue_family_;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkDeviceCreateInfo device_info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    device_info.enabledExtensionCount = uint32_t(options.device_extensions.size());
    device_info.ppEnabledExtensionNames = options.device_extensions.data();
    r = vkCreateDevice(physical_device_, &device_info, nullptr, &device_);
    if (r != VK_SUCCESS) {
        *error = vk_error("vkCreateDevice", r);
        return false;
    }
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
    VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool_info.queueFamilyIndex = queue_family_;
    r = vkCreateCommandPool(device_, &pool_info, nullptr, &command_pool_);
    if (r != VK_SUCCESS) {
        *error = vk_error("vkCreateCommandPool", r);
        return false;
    }
    return true;
}

std::string HeadlessVulkan::driver_description() const {
    if (!driver_name_.empty()) return driver_name_;
    const uint32_t v = properties_.driverVersion;
    return "driver " + std::to_string(v >> 22) + "." + std::to_string((v >> 12) & 0x3ff) + "." +
           std::to_string(v & 0xfff);
}

uint32_t HeadlessVulkan::find_memory_type(uint32_t bits, VkMemoryPropertyFlags flags) const {
    for (uint32_t i = 0; i < memory_properties_.memoryTypeCount; ++i)
        if ((bits & (1u << i)) && (memory_properties_.memoryTypes[i].propertyFlags & flags) == flags) return i;
    return UINT32_MAX;
}

bool HeadlessVulkan::create_image(uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                                  HostImage* out, std::string* error) {
    HostImage img;
    img.format = format;
    img.usage = usage;
    img.width = width;
    img.height = height;
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = format;
    info.extent = {width, height, 1};
    info.mipLevels = 1;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkResult r = vkCreateImage(device_, &info, nullptr, &img.image);
    if (r != VK_SUCCESS) {
        *error = vk_error("vkCreateImage", r);
        return false;
    }
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device_, img.image, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    r = vkAllocateMemory(device_, &alloc, nullptr, &img.memory);
    if (r == VK_SUCCESS) r = vkBindImageMemory(device_, img.image, img.memory, 0);
    if (r != VK_SUCCESS) {
        destroy_image(img);
        *error = vk_error("vkAllocateMemory/vkBindImageMemory", r);
        return false;
    }
    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = img.image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = format;
    view.subresourceRange = {is_depth_format(format) ? VkImageAspectFlags(VK_IMAGE_ASPECT_DEPTH_BIT)
                                                     : VkImageAspectFlags(VK_IMAGE_ASPECT_COLOR_BIT),
                             0, 1, 0, 1};
    r = vkCreateImageView(device_, &view, nullptr, &img.view);
    if (r != VK_SUCCESS) {
        destroy_image(img);
        *error = vk_error("vkCreateImageView", r);
        return false;
    }
    *out = img;
    return true;
}

void HeadlessVulkan::destroy_image(HostImage& image) {
    if (image.view) vkDestroyImageView(device_, image.view, nullptr);
    if (image.image) vkDestroyImage(device_, image.image, nullptr);
    if (image.memory) vkFreeMemory(device_, image.memory, nullptr);
    image = HostImage{};
}

bool is_depth_format(VkFormat format) {
    switch (format) {
    case VK_FORMAT_D16_UNORM:
    case VK_FORMAT_D32_SFLOAT:
    case VK_FORMAT_X8_D24_UNORM_PACK32:
    case VK_FORMAT_D24_UNORM_S8_UINT:
    case VK_FORMAT_D32_SFLOAT_S8_UINT:
    case VK_FORMAT_D16_UNORM_S8_UINT: return true;
    default: return false;
    }
}

bool HeadlessVulkan::create_host_buffer(VkDeviceSize size, VkBufferUsageFlags usage, HostBuffer* out,
                                        std::string* error) {
    HostBuffer b;
    b.size = size;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    VkResult r = vkCreateBuffer(device_, &info, nullptr, &b.buffer);
    if (r != VK_SUCCESS) {
        *error = vk_error("vkCreateBuffer", r);
        return false;
    }
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, b.buffer, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                                     VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    r = vkAllocateMemory(device_, &alloc, nullptr, &b.memory);
    if (r == VK_SUCCESS) r = vkBindBufferMemory(device_, b.buffer, b.memory, 0);
    if (r == VK_SUCCESS) r = vkMapMemory(device_, b.memory, 0, size, 0, &b.mapped);
    if (r != VK_SUCCESS) {
        destroy_buffer(b);
        *error = vk_error("vkAllocateMemory/vkBindBufferMemory/vkMapMemory", r);
        return false;
    }
    *out = b;
    return true;
}

void HeadlessVulkan::destroy_buffer(HostBuffer& b) {
    if (b.buffer) vkDestroyBuffer(device_, b.buffer, nullptr);
    if (b.memory) vkFreeMemory(device_, b.memory, nullptr);
    b = HostBuffer{};
}

bool HeadlessVulkan::upload(const HostImage& image, const void* bytes, size_t size, VkImageLayout layout,
                            VkPipelineStageFlags stage, VkAccessFlags access, std::string* error) {
    HostBuffer staging;
    if (!create_host_buffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, &staging, error)) return false;
    std::memcpy(staging.mapped, bytes, size);
    const bool ok = run_commands(
        [&](VkCommandBuffer cmd) {
            VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
            b.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
            b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
            b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
            b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            b.image = image.image;
            b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr,
                                 0, nullptr, 1, &b);
            VkBufferImageCopy region{};
            region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            region.imageExtent = {image.width, image.height, 1};
            vkCmdCopyBufferToImage(cmd, staging.buffer, image.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
            b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
            b.dstAccessMask = access;
            b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
            b.newLayout = layout;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, stage, 0, 0, nullptr, 0, nullptr, 1, &b);
        },
        error);
    destroy_buffer(staging);
    return ok;
}

bool HeadlessVulkan::run_commands(const std::function<void(VkCommandBuffer)>& record, std::string* error) {
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = command_pool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd;
    VkResult r = vkAllocateCommandBuffers(device_, &alloc, &cmd);
    if (r != VK_SUCCESS) {
        *error = vk_error("vkAllocateCommandBuffers", r);
        return false;
    }
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vkBeginCommandBuffer(cmd, &begin);
    record(cmd);
    vkEndCommandBuffer(cmd);
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    r = vkQueueSubmit(queue_, 1, &submit, VK_NULL_HANDLE);
    if (r == VK_SUCCESS) r = vkQueueWaitIdle(queue_);
    vkFreeCommandBuffers(device_, command_pool_, 1, &cmd);
    if (r != VK_SUCCESS) {
        *error = vk_error("vkQueueSubmit/vkQueueWaitIdle", r);
        return false;
    }
    return true;
}

bool HeadlessVulkan::read_rgba32f(const HostImage& image, std::vector<float>* pixels, std::string* error) {
    std::vector<uint8_t> bytes;
    if (!read_bytes(image, sizeof(float) * 4, &bytes, error)) return false;
    pixels->resize(size_t(image.width) * image.height * 4);
    std::memcpy(pixels->data(), bytes.data(), bytes.size());
    return true;
}

bool HeadlessVulkan::read_bytes(const HostImage& image, uint32_t pixel_bytes, std::vector<uint8_t>* bytes,
                                std::string* error) {
    const VkDeviceSize size = VkDeviceSize(image.width) * image.height * pixel_bytes;
    HostBuffer staging;
    if (!create_host_buffer(size, VK_BUFFER_USAGE_TRANSFER_DST_BIT, &staging, error)) return false;
    VkBuffer buffer = staging.buffer;
    bool ok = run_commands(
        [&](VkCommandBuffer cmd) {
            VkBufferImageCopy region{};
            region.imageSubresource = {is_depth_format(image.format) ? VkImageAspectFlags(VK_IMAGE_ASPECT_DEPTH_BIT)
                                                                     : VkImageAspectFlags(VK_IMAGE_ASPECT_COLOR_BIT),
                                       0, 0, 1};
            region.imageExtent = {image.width, image.height, 1};
            vkCmdCopyImageToBuffer(cmd, image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
            VkBufferMemoryBarrier to_host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
            to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
            to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
            to_host.srcQueueFamilyIndex = to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            to_host.buffer = buffer;
            to_host.size = VK_WHOLE_SIZE;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1,
                                 &to_host, 0, nullptr);
        },
        error);
    if (ok) {
        bytes->resize(size_t(size));
        std::memcpy(bytes->data(), staging.mapped, size_t(size));
    }
    destroy_buffer(staging);
    return ok;
}

} // namespace host
