// Pass 3: temporal reconstruction and composite (shaders/temporal.comp). With a temporal
// pattern the cloud pass marches one pixel per 2x2 or 4x4 block into the view's march
// images; this pass rebuilds every pixel from them and the view's history (reprojected with
// the last camera, moved by the wind, clipped to this frame's samples), writes the new
// history, and composites the cloud layer over the analytic sky into the host's images.
//
// Per view: two full-size history images and two sample-count images (ping-pong), two march
// images (half the height, and half the width or as wide as a 4x4 pattern's parts per ray
// need: the 2x2 pattern's size, of which a 4x4 pattern uses kMaxMarchParts strips), descriptor
// sets per frame slot, and the last frame's camera. Images are created on a view's first
// temporal frame and again after csk_view_resize.
#pragma once

#include "cloud_pass.h"
#include "pass.h"

#include <atomic>

namespace csk {

// The most invocations that share a ray of the sparse march (csk_settings.march_segments).
constexpr uint32_t kMaxMarchParts = 4;

struct TemporalViewState {
    vk::Image march_color, march_depth; // this frame's samples: premultiplied + opacity; distance in R
    vk::Image history[2];               // RGBA16F, premultiplied cloud radiance + opacity
    vk::Image samples[2];               // RGBA8, R: the pixel's own samples in its history value
    uint32_t width = 0, height = 0;     // of the history images; 0: not created yet
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet sets[kMaxFramesInFlight] = {};
    uint32_t history_read = 0; // history[history_read] holds the last frame's result

    // The history images are in GENERAL once a frame that put them there was recorded: the
    // host submits what it records, or says it dropped a frame (CSK_FRAME_RESET_HISTORY on the
    // next one, which transitions them again and treats the history as void). Recorded, not
    // proven executed: a frame's image must not depend on how far the GPU has got.
    bool layout_recorded = false;

    // The images' bytes, for csk_get_memory_usage on any thread while the view's own
    // thread (re)creates them.
    std::atomic<uint64_t> allocated_bytes{0};
    VkDeviceSize gpu_bytes() const { return allocated_bytes.load(); }
};

// What one temporal frame binds.
struct TemporalPassImages {
    VkImageView color, cloud; // the host's, in GENERAL; cloud VK_NULL_HANDLE: not wanted
    VkDescriptorImageInfo scene_depth; // CloudPass::scene_depth_descriptor
    SkyTableDescriptors sky;
};

class TemporalPass {
  public:
    static constexpr const char* kTimingName = "temporal";

    csk_result create(const PassEnvironment& env);
    void destroy(const PassEnvironment& env);
    csk_result create_view(const PassEnvironment& env, TemporalViewState* out) const;
    void destroy_view(const PassEnvironment& env, TemporalViewState& view) const;

    // Creates (or re-creates, at a new size) the view's images; the GPU must not use the old
    // ones any more. Their layouts are unproven again, so the history restarts.
    csk_result ensure_images(const PassEnvironment& env, TemporalViewState& view, uint32_t width,
                             uint32_t height) const;
    void destroy_images(const PassEnvironment& env, TemporalViewState& view) const;

    // The pipeline for the host's formats and `flags` (CSK_FLAG_CLOUD_OUTPUT, CSK_FLAG_SCENE,
    // CSK_FLAG_MARCH_COST), created on first use. Under the context's lock.
    csk_result pipeline(const PassEnvironment& env, OutputFormat color, OutputFormat cloud, uint32_t flags,
                        VkPipeline* out);

    // Records the dispatch; the march images must hold this frame's samples (readable), the
    // history images and the host's images be in GENERAL.
    void record(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing, TemporalViewState& view,
                uint32_t slot, const vk::Buffer& frame_params, VkDeviceSize frame_params_offset,
                VkDeviceSize frame_params_size, VkPipeline pipeline, const TemporalPassImages& images) const;

  private:

    VkSampler sampler_ = VK_NULL_HANDLE; // bilinear, clamp to edge
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    OutputModules modules_ = {};
    vk::FlagPipelines pipelines_[kOutputFormatCount][kOutputFormatCount]; // by flags, on first use
};

} // namespace csk
