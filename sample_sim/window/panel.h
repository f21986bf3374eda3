// The windowed sample's tuning panel (Dear ImGui, its GLFW and Vulkan backends): every cloud
// setting live, read from csk_param_* (no hand-kept list), preset switching, weather
// scenarios (METAR reports through cloudsky_metar.h, a front as a timed transition), sun and
// time of day, per-pass GPU times and a frame-time graph. Drawn over the frame in its own
// render pass; F1 hides it.
#pragma once

#include "host/camera.h"
#include "window.h"

#include <cloudsky/cloudsky.h>

#include <map>
#include <string>
#include <vector>

namespace sim {

struct PanelView {
    double sun_azimuth_deg = 35.0, sun_elevation_deg = 25.0;
    bool time_of_day = false; // the sun follows `hour` (a day from sunrise at 6 to sunset at 18)
    double hour = 10.0;
};

class Panel {
  public:
    ~Panel();
    // false with `error`; the sample then runs without a panel.
    bool init(Window& window, host::HeadlessVulkan& vulkan, std::string* error);
    void destroy(host::HeadlessVulkan& vulkan);
    bool active() const { return device_ != VK_NULL_HANDLE; }

    // Builds this frame's panel, applying what the user changed to `context` (settings,
    // weather) and to `view` (the sun). `passes` are the newest per-pass GPU times.
    void build(csk_context* context, const std::map<std::string, double>& passes, double frame_ms, PanelView* view,
               const std::string& status);
    bool wants_keyboard() const;
    bool visible() const { return visible_; }
    // Draws the built panel over swapchain image `image` (left in TRANSFER_DST_OPTIMAL by
    // Window::record_copy with `overlay`), ending in PRESENT_SRC.
    void record(VkCommandBuffer cmd, const Window& window, uint32_t image);

  private:
    bool make_framebuffers(const Window& window, std::string* error);
    void destroy_framebuffers();
    void apply_metar(csk_context* context, const char* report, double transition_s);

    VkDevice device_ = VK_NULL_HANDLE;
    GLFWwindow* glfw_ = nullptr;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkRenderPass render_pass_ = VK_NULL_HANDLE;
    std::vector<VkImageView> views_;
    std::vector<VkFramebuffer> framebuffers_;
    uint32_t generation_ = 0;
    bool visible_ = true, toggle_key_ = false;
    std::vector<float> frame_history_;
    std::string message_; // the last refusal, shown in the panel
};

} // namespace sim
