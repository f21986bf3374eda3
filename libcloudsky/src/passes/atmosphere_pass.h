// Pass 1c: the sky's tables (csk_atmosphere.glsl, after Hillaire 2020). Shared, generated
// with the context's initialisation: the transmittance LUT (256 x 64) and the multiple-
// scattering LUT (32 x 32), which depend on the atmosphere alone. Per view, before the
// clouds: the sky-view LUT (192 x 108: the sky from the camera's altitude) and the aerial-
// perspective volume (32^3 froxels through the view's frustum), each recomputed only when
// its inputs change (the sun, the camera's altitude, and for the volume the camera's
// orientation and projection). The cloud and temporal passes read them through sampler(),
// in GENERAL layout.
#pragma once

#include "pass.h"

#include "../vk/vk_pipeline.h"

namespace csk {

// What a view's table holds: the push constants it was computed from, and the first
// recording that computed it from them. Its content is proven once that recording (or any
// later one of the view, which recomputed the same or skipped because it was proven) has
// executed; a dropped command buffer never proves it.
struct AtmosphereTableContent {
    bool known = false;
    gpu::AtmospherePush inputs{};
    uint32_t first_writer = 0; // the view's timeline serial
};

struct AtmosphereViewState {
    vk::Image sky_view, aerial;
    vk::Image aerial_sun; // the aerial volume's single-scattered sun (rgb), for the light shafts
    AtmosphereTableContent sky_view_content, aerial_content;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;
    VkDeviceSize gpu_bytes() const { return sky_view.bytes() + aerial.bytes() + aerial_sun.bytes(); }
};

class AtmospherePass {
  public:
    static constexpr const char* kTablesTimingName = "sky_tables"; // the shared LUTs (initialisation)
    static constexpr const char* kTimingName = "sky";              // a view's LUT and volume

    csk_result create(const PassEnvironment& env);
    void destroy(const PassEnvironment& env);
    csk_result create_view(const PassEnvironment& env, AtmosphereViewState* out) const;
    void destroy_view(const PassEnvironment& env, AtmosphereViewState& view) const;

    // The shared LUTs, left in GENERAL for compute reads. Valid whatever earlier recordings
    // did (rewritten whole).
    void record_tables(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing) const;
    // The view's sky-view LUT and aerial volume for this frame, left in GENERAL for compute
    // reads (after the previous frame's reads of them in the queue). A table whose content
    // is proven to match `push` on `timeline` is not recomputed (the pass is still timed).
    void record_view(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing,
                     const vk::Timeline& timeline, AtmosphereViewState& view, const gpu::AtmospherePush& push) const;

    VkSampler sampler() const { return sampler_; } // linear, clamp to edge
    VkImageView transmittance_view() const { return transmittance_.view; }
    VkDeviceSize gpu_bytes() const { return transmittance_.bytes() + multiscattering_.bytes(); }

  private:
    vk::Image transmittance_, multiscattering_;
    VkSampler sampler_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorSet tables_set_ = VK_NULL_HANDLE;
    VkPipeline transmittance_pipeline_ = VK_NULL_HANDLE, multiscattering_pipeline_ = VK_NULL_HANDLE;
    VkPipeline sky_view_pipeline_ = VK_NULL_HANDLE, aerial_pipeline_ = VK_NULL_HANDLE;
};

} // namespace csk
