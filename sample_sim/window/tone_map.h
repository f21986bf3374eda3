// The window's tone map (shaders/tone_map.comp): cloudsky writes linear HDR radiance, which a
// swapchain cannot show as is (the physically based sky is above 1 near the horizon). Each
// frame a compute pass maps it with the PNG's exposure and curve into `output()`, which
// Window::record_copy then blits to the swapchain. The frame's own image is left as it was
// (its EXR and PNG stay the linear radiance).
#pragma once

#include "host/headless_vulkan.h"

#include <string>

namespace sim {

class ToneMap {
  public:
    ~ToneMap();
    bool init(host::HeadlessVulkan& vulkan, std::string* error);
    void destroy();

    // Records the map of `color` (sampled: VK_IMAGE_USAGE_SAMPLED_BIT; in `layout` after
    // compute or transfer writes, and left in it) into output(), which ends in GENERAL after
    // the shader's writes. A new `color` (a resize) waits for the device once, then remakes
    // the output. false with `error`.
    bool record(VkCommandBuffer cmd, const host::HostImage& color, VkImageLayout layout, float exposure,
                bool encode_srgb, std::string* error);
    const host::HostImage& output() const { return output_; }

  private:
    host::HeadlessVulkan* vulkan_ = nullptr;
    VkSampler sampler_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    VkImage mapped_from_ = VK_NULL_HANDLE; // the colour image the set and output were made for
    host::HostImage output_;
};

} // namespace sim
