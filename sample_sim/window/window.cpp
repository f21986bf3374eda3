#include "window.h"

#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstring>

namespace sim {
namespace {

constexpr uint32_t kMaxSlots = 8; // acquire semaphores: one per frame in flight

std::string vk_error(const char* call, VkResult r) {
    return std::string(call) + " failed (VkResult " + std::to_string(int(r)) + ")";
}

} // namespace

Window::~Window() {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

bool Window::open(uint32_t width, uint32_t height, const std::string& title, bool* no_display, std::string* error) {
    *no_display = false;
    glfwSetErrorCallback(nullptr);
    if (!glfwInit()) {
        const char* description = nullptr;
        glfwGetError(&description);
        *no_display = true;
        *error = std::string("no display for a window (") + (description ? description : "glfwInit failed") + ")";
        return false;
    }
    if (!glfwVulkanSupported()) {
        *error = "GLFW finds no Vulkan loader for presenting";
        return false;
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    window_ = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
    if (!window_) {
        *no_display = true;
        *error = "the window could not be created";
        return false;
    }
    uint32_t count = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&count);
    instance_extensions_.assign(names, names + count);
    return true;
}

void Window::add_to(host::VulkanOptions* options) {
    for (const char* e : instance_extensions_) options->instance_extensions.push_back(e);
    options->device_extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    options->after_instance = [this](VkInstance instance, std::string* error) {
        instance_ = instance;
        const VkResult r = glfwCreateWindowSurface(instance, window_, nullptr, &surface_);
        if (r != VK_SUCCESS) *error = vk_error("glfwCreateWindowSurface", r);
        return r == VK_SUCCESS;
    };
    options->can_present = [this](VkPhysicalDevice device, uint32_t family) {
        VkBool32 supported = VK_FALSE;
        vkGetPhysicalDeviceSurfaceSupportKHR(device, family, surface_, &supported);
        return supported == VK_TRUE;
    };
}

bool Window::should_close() const { return glfwWindowShouldClose(window_); }

void Window::framebuffer_size(uint32_t* width, uint32_t* height) const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    *width = uint32_t(std::max(w, 0));
    *height = uint32_t(std::max(h, 0));
}

bool Window::create_swapchain(host::HeadlessVulkan& vulkan, bool vsync, std::string* error) {
    const VkPhysicalDevice physical = vulkan.physical_device();
    VkSurfaceCapabilitiesKHR caps{};
    vkGetPhysicalDeviceSurfaceCapabilitiesKHR(physical, surface_, &caps);
    uint32_t count = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_, &count, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(count);
    vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface_, &count, formats.data());
    if (formats.empty()) {
        *error = "the surface offers no format";
        return false;
    }
    // An sRGB format: the blit encodes the tone map's display values (tone_map.h).
    VkSurfaceFormatKHR chosen = formats[0];
    for (const auto& f : formats)
        if ((f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB) &&
            f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR)
            chosen = f;
    vkGetPhysicalDeviceSurfacePresentModesKHR(physical, surface_, &count, nullptr);
    std::vector<VkPresentModeKHR> modes(count);
    vkGetPhysicalDeviceSurfacePresentModesKHR(physical, surface_, &count, modes.data());
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR; // always supported: vsync
    if (!vsync)
        for (VkPresentModeKHR m : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
            if (std::find(modes.begin(), modes.end(), m) != modes.end()) {
                mode = m;
                break;
            }
    uint32_t w = 0, h = 0;
    framebuffer_size(&w, &h);
    VkExtent2D extent = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : VkExtent2D{w, h};
    extent.width = std::clamp(extent.width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent.height = std::clamp(extent.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT)) {
        *error = "the swapchain images cannot be transfer destinations";
        return false;
    }
    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface_;
    info.minImageCount = std::max(caps.minImageCount, 3u);
    if (caps.maxImageCount) info.minImageCount = std::min(info.minImageCount, caps.maxImageCount);
    info.imageFormat = chosen.format;
    info.imageColorSpace = chosen.colorSpace;
    info.imageExtent = extent;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                      (caps.supportedUsageFlags & VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT); // the panel draws too
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    info.presentMode = mode;
    info.clipped = VK_TRUE;
    info.oldSwapchain = swapchain_;
    VkSwapchainKHR swapchain = VK_NULL_HANDLE;
    const VkResult r = vkCreateSwapchainKHR(vulkan.device(), &info, nullptr, &swapchain);
    if (swapchain_) vkDestroySwapchainKHR(vulkan.device(), swapchain_, nullptr);
    swapchain_ = swapchain;
    if (r != VK_SUCCESS) {
        *error = vk_error("vkCreateSwapchainKHR", r);
        return false;
    }
    format_ = chosen.format;
    extent_ = extent;
    ++generation_;
    vkGetSwapchainImagesKHR(vulkan.device(), swapchain_, &count, nullptr);
    images_.resize(count);
    vkGetSwapchainImagesKHR(vulkan.device(), swapchain_, &count, images_.data());
    VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    for (VkSemaphore s : rendered_) vkDestroySemaphore(vulkan.device(), s, nullptr);
    rendered_.assign(count, VK_NULL_HANDLE);
    for (VkSemaphore& s : rendered_) vkCreateSemaphore(vulkan.device(), &semaphore, nullptr, &s);
    if (acquired_.empty()) {
        acquired_.assign(kMaxSlots, VK_NULL_HANDLE);
        for (VkSemaphore& s : acquired_) vkCreateSemaphore(vulkan.device(), &semaphore, nullptr, &s);
    }
    return true;
}

void Window::destroy(host::HeadlessVulkan& vulkan) {
    for (VkSemaphore s : rendered_) vkDestroySemaphore(vulkan.device(), s, nullptr);
    for (VkSemaphore s : acquired_) vkDestroySemaphore(vulkan.device(), s, nullptr);
    rendered_.clear();
    acquired_.clear();
    if (swapchain_) vkDestroySwapchainKHR(vulkan.device(), swapchain_, nullptr);
    swapchain_ = VK_NULL_HANDLE;
    if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
    surface_ = VK_NULL_HANDLE;
}

VkResult Window::acquire(host::HeadlessVulkan& vulkan, uint32_t slot, uint32_t* image) {
    return vkAcquireNextImageKHR(vulkan.device(), swapchain_, UINT64_MAX, acquired_[slot % kMaxSlots], VK_NULL_HANDLE,
                                 image);
}

void Window::record_copy(VkCommandBuffer cmd, const host::HostImage& color, VkImageLayout layout, uint32_t image,
                         bool overlay) const {
    VkImageMemoryBarrier b[2] = {{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER}, {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER}};
    // The colour target: cloudsky's compute writes -> transfer read (layout kept, or moved).
    b[0].srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    b[0].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    b[0].oldLayout = layout;
    b[0].newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b[0].image = color.image;
    // The swapchain image: its old contents are not needed.
    b[1].dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b[1].oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b[1].newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b[1].image = images_[image];
    for (auto& barrier : b) {
        barrier.srcQueueFamilyIndex = barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    }
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 2, b);
    VkImageBlit blit{};
    blit.srcSubresource = blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {int32_t(color.width), int32_t(color.height), 1};
    blit.dstOffsets[1] = {int32_t(extent_.width), int32_t(extent_.height), 1};
    vkCmdBlitImage(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, images_[image],
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
    b[0].srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    b[0].dstAccessMask = 0;
    b[0].oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b[0].newLayout = layout;
    b[1].srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    b[1].dstAccessMask = overlay ? VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT : 0;
    b[1].oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    b[1].newLayout = overlay ? VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL : VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    // Whatever comes next (the next frame's scene pass or cloudsky's writes) waits for the read.
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                         nullptr, 2, b);
}

VkResult Window::present(host::HeadlessVulkan& vulkan, uint32_t image) {
    VkPresentInfoKHR info{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    info.waitSemaphoreCount = 1;
    info.pWaitSemaphores = &rendered_[image];
    info.swapchainCount = 1;
    info.pSwapchains = &swapchain_;
    info.pImageIndices = &image;
    return vkQueuePresentKHR(vulkan.queue(), &info);
}

} // namespace sim
