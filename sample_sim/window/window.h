// The windowed sample's presentation: a GLFW window, its Vulkan surface and swapchain
// (recreated on resize), and the copy of each rendered frame into it. Everything else —
// scene, flight, clouds — is the headless code (host::CloudSession): only this differs.
#pragma once

#include "host/headless_vulkan.h"

#include <string>
#include <vector>

struct GLFWwindow;

namespace sim {

class Window {
  public:
    Window() = default;
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    // Opens the window. false with `error`; *no_display when there is no display to open it on.
    bool open(uint32_t width, uint32_t height, const std::string& title, bool* no_display, std::string* error);
    // What the Vulkan device needs for presenting here (extensions, the surface, a family that presents).
    void add_to(host::VulkanOptions* options);
    // (Re)creates the swapchain at the window's size, FIFO (vsync) or MAILBOX/IMMEDIATE.
    bool create_swapchain(host::HeadlessVulkan& vulkan, bool vsync, std::string* error);
    void destroy(host::HeadlessVulkan& vulkan);

    GLFWwindow* handle() const { return window_; }
    bool should_close() const;
    // The framebuffer's size in pixels (0 x 0 while minimised).
    void framebuffer_size(uint32_t* width, uint32_t* height) const;
    uint32_t swapchain_width() const { return extent_.width; }
    uint32_t swapchain_height() const { return extent_.height; }

    // Acquires the next image, signalling the acquire semaphore of `slot`. VK_SUCCESS, or
    // VK_ERROR_OUT_OF_DATE_KHR / VK_SUBOPTIMAL_KHR (recreate the swapchain), or an error.
    VkResult acquire(host::HeadlessVulkan& vulkan, uint32_t slot, uint32_t* image);
    VkSemaphore acquired(uint32_t slot) const { return acquired_[slot]; }
    VkSemaphore rendered(uint32_t image) const { return rendered_[image]; }
    // Records the copy of `color` (in `layout`, left so) into swapchain image `image`, which
    // ends in PRESENT_SRC, or in TRANSFER_DST_OPTIMAL when `overlay` draws over it next (the
    // panel's render pass). `color` holds display values 0..1 (ToneMap's output), which the
    // blit stores as sRGB on an sRGB swapchain.
    void record_copy(VkCommandBuffer cmd, const host::HostImage& color, VkImageLayout layout, uint32_t image,
                     bool overlay = false) const;
    const std::vector<VkImage>& images() const { return images_; }
    VkFormat format() const { return format_; }
    VkExtent2D extent() const { return extent_; }
    // Bumped each time the swapchain is (re)created: its images changed.
    uint32_t generation() const { return generation_; }
    VkResult present(host::HeadlessVulkan& vulkan, uint32_t image);

  private:
    GLFWwindow* window_ = nullptr;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    VkExtent2D extent_{};
    std::vector<VkImage> images_;
    std::vector<VkSemaphore> acquired_, rendered_;
    std::vector<const char*> instance_extensions_;
    uint32_t generation_ = 0;
};

} // namespace sim
