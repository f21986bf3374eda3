// Renders frames with cloudsky on a HeadlessVulkan device, the way an engine would: the
// host owns the images and command buffers, cloudsky records into them. Shared by
// cloudsky-sim, cloudsky-bench and the GPU tests. Not part of cloudsky's API.
#pragma once

#include "camera.h"
#include "headless_vulkan.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace host {

struct FrameRequest {
    uint32_t width = 1280, height = 720;
    uint32_t frames = 1;  // frames rendered; the last one is read back
    double fps = 60.0;    // frame k is at time_s + k / fps
    double time_s = 0.0;
    std::array<double, 3> camera{0.0, 0.0, 0.0};
    std::array<double, 3> velocity{0.0, 0.0, 0.0}; // m/s: the camera flies during the frames
    CameraPose pose;
    // A scripted flight instead: the camera position and pose at t seconds after frame 0
    // (camera, velocity and pose above are then unused).
    std::function<void(double t, std::array<double, 3>* camera, CameraPose* pose)> path;
    double sun_azimuth_deg = 0.0, sun_elevation_deg = 45.0;
    VkFormat color_format = VK_FORMAT_R32G32B32A32_SFLOAT;
    bool read_back = true;    // read the last frame's images into the result
    bool cloud_output = true; // also write the cloud image (needed for read_back's cloud and opacity)
    // CSK_FRAME_RESET_HISTORY on the first frame: each request is its own sequence unless
    // the caller continues the last one.
    bool reset_history = true;
    // A host scene (depth-aware compositing): for a pixel's view ray (camera position, unit
    // direction), the distance to the surface it meets and that surface's colour; false where
    // it meets none. Each frame the session draws it into a depth image (scene_depth_format,
    // standard or reversed Z) and into the colour target (RGBA32F only), and passes the depth
    // to cloudsky in a csk_vk_scene. Empty: no scene, sky and clouds over everything.
    std::function<bool(const std::array<double, 3>& camera, const std::array<double, 3>& dir, double* distance,
                       std::array<float, 4>* color)>
        scene;
    VkFormat scene_depth_format = VK_FORMAT_D32_SFLOAT;
    // Or a scene drawn on the GPU (cloudsky-sim's raster renderer): records into `cmd` the
    // drawing of colour into `color` and depth (D32, standard Z) into `depth` for a camera at
    // `camera`, leaving them as SceneRenderer::record does. The EXR Z of the result is then
    // read back from that depth.
    std::function<bool(VkCommandBuffer cmd, const HostImage& color, const HostImage& depth,
                       const std::array<double, 3>& camera, const CameraPose& pose, std::string* error)>
        draw_scene;
    bool reversed_z = false; // the projection (and so the depth): reversed Z, infinite far plane
    // csk_vk_scene.composite: cloudsky composites over the scene in the colour image (true),
    // or writes the cloud over black there for the host to composite (false).
    bool composite_over_scene = true;
    // Called for frame k after its slot's fence and before csk_vk_cmd_render, with the frame's
    // command buffer recording (weather updates, a host's own work); false stops the render.
    std::function<bool(uint32_t k, VkCommandBuffer cmd, std::string* error)> before_frame;
    // Presentation (the windowed host): called after csk_vk_cmd_render with the frame's
    // command buffer still recording and the colour target in `layout` after compute writes
    // (GENERAL; TRANSFER_SRC_OPTIMAL on the last frame of a finishing call): it may read the
    // target (compute or transfer) and must leave it in that layout. The frame's
    // submission then waits for `wait_semaphore` (at `wait_stage`) and signals
    // `signal_semaphore` (either may be VK_NULL_HANDLE).
    std::function<bool(uint32_t k, VkCommandBuffer cmd, const HostImage& color, VkImageLayout layout,
                       std::string* error)>
        after_frame;
    VkSemaphore wait_semaphore = VK_NULL_HANDLE, signal_semaphore = VK_NULL_HANDLE;
    VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
    // false: return once the frames are submitted (frames stay in flight across calls; no read
    // back, and the last frames' timings come with a later call). A later call with true
    // waits for everything.
    bool finish = true;
};

struct PassStats {
    std::vector<double> gpu_ms; // one entry per frame that recorded the pass
};

struct FrameResult {
    uint32_t width = 0, height = 0;
    std::vector<float> color; // RGBA, linear HDR
    std::vector<float> cloud; // RGBA: premultiplied cloud radiance, A = 1 - transmittance
    std::vector<float> depth; // metres to the scene surface (host geometry or the ground), +inf where none
    std::vector<float> scene_color; // RGBA: the host scene's colour the last frame drew (with a scene)
    std::map<std::string, PassStats> passes;
    std::vector<double> frame_gpu_ms; // first to last timestamp, per timed frame
};

class CloudSession {
  public:
    explicit CloudSession(HeadlessVulkan& vulkan) : vulkan_(vulkan) {}
    ~CloudSession();
    CloudSession(const CloudSession&) = delete;
    CloudSession& operator=(const CloudSession&) = delete;

    // Creates the context. `frames_in_flight` as in csk_vk_context_create_info; `customise`
    // may change the create info last (a chained csk_vk_weather_map_create_info...).
    // Log messages of level warning or error are collected in log_messages().
    csk_result init(const csk_settings& settings, uint32_t frames_in_flight, std::string* error,
                    const std::function<void(csk_vk_context_create_info&)>& customise = {});

    // Records csk_vk_cmd_prepare (noise and weather generation) into a one-off command
    // buffer, submits it and waits: what an engine does at load time. The wall time from
    // recording to the fence goes to `wall_ms`; the GPU times of its passes are reported
    // with the next render()'s passes.
    csk_result prepare(double* wall_ms, std::string* error);

    // Renders request.frames frames; returns the first failing csk_result, or CSK_SUCCESS.
    // The timings of every frame are read (csk_view_get_frame_timings).
    csk_result render(const FrameRequest& request, FrameResult* result, std::string* error);

    // Waits for the fence of the slot the next rendered frame will use: a host that reuses
    // per-slot objects of its own (a swapchain's acquire semaphore) calls it before render().
    void wait_for_next_slot();
    uint32_t next_slot() const { return uint32_t(next_frame_index_ % frames_in_flight_); }

    // The view's cloud shadow map (csk_vk_cloud_shadow_create_info), from the next view made:
    // call before the first render(). Without a call the view has none.
    void enable_cloud_shadow(const csk_vk_cloud_shadow_create_info& info) {
        cloud_shadow_ = info;
        want_cloud_shadow_ = true;
    }
    // Waits for the device and reads the map back: `info` as csk_vk_view_get_cloud_shadow gives
    // it for `camera`, `texels` every cascade's RGBA as floats (cascade after cascade, rows of
    // resolution texels).
    bool read_cloud_shadow(const std::array<double, 3>& camera, csk_vk_cloud_shadow* info, std::vector<float>* texels,
                           std::string* error);

    csk_context* context() const { return context_; }
    csk_view* view() const { return view_; }
    const std::vector<std::pair<csk_log_id, std::string>>& log_messages() const { return log_; }

  private:
    static void on_log(void* user, csk_log_level level, csk_log_id id, const char* message);
    bool ensure_targets(uint32_t width, uint32_t height, VkFormat color_format, bool drawn_scene, std::string* error);
    void release_targets();
    void collect_timings(uint64_t frame_index, FrameResult* result);
    void collect_scene_timing(uint32_t slot, FrameResult* result);

    HeadlessVulkan& vulkan_;
    csk_vk_cloud_shadow_create_info cloud_shadow_{};
    bool want_cloud_shadow_ = false;
    csk_context* context_ = nullptr;
    csk_view* view_ = nullptr;
    uint32_t frames_in_flight_ = 2;
    HostImage color_, cloud_;
    HostImage scene_depth_;               // with a scene: its depth, in TRANSFER_DST_OPTIMAL between frames
    std::vector<HostBuffer> scene_staging_; // one per frame in flight: colour (RGBA32F) then depth
    // GPU timestamps around a drawn scene (draw_scene), two per frame slot, reported as the
    // pass "scene" beside cloudsky's own.
    VkQueryPool scene_queries_ = VK_NULL_HANDLE;
    std::vector<bool> scene_timed_;       // per slot: its queries hold the last frame's scene
    // Draws request.scene for frame k into slot's staging buffer and records the copies into
    // the colour target and the depth image; fills `depth` / `color` with what it drew.
    bool record_scene_upload(const FrameRequest& request, const std::array<double, 3>& camera, const CameraPose& pose,
                             VkCommandBuffer cmd, uint32_t slot, std::vector<float>* depth, std::vector<float>* color,
                             std::string* error);
    enum class TargetState { Fresh, General, TransferSource };
    TargetState targets_state_ = TargetState::Fresh; // layout and last use of color_ and cloud_
    std::vector<VkCommandBuffer> commands_;
    std::vector<VkFence> fences_;
    uint64_t next_frame_index_ = 0;
    uint64_t uncollected_ = 0; // the first frame whose timings have not been read
    csk_timings prepare_timings_{}; // of the last prepare(), until the next render()
    std::vector<std::pair<csk_log_id, std::string>> log_;
};

// The context create info for `vulkan`'s instance, device and queue family (no log, no
// settings: the caller adds what it needs).
csk_vk_context_create_info context_create_info(const HeadlessVulkan& vulkan);

// A host image as cloudsky sees it, with its state before and after the call.
csk_vk_image describe_image(const HostImage& image, VkImageLayout layout_before, VkPipelineStageFlags stage_before,
                            VkImageLayout layout_after, VkPipelineStageFlags stage_after, VkAccessFlags access_after);

// The camera, matrices, sun and time of frame k of `request` (no view, no images), and the
// camera position and pose it used.
csk_frame describe_frame(const FrameRequest& request, uint32_t k, std::array<double, 3>* camera,
                         CameraPose* pose = nullptr);

// The unit view ray of pixel (x, y) of `request` (with `pose`, or the request's own), as the
// library builds it.
std::array<double, 3> pixel_ray(const FrameRequest& request, uint32_t x, uint32_t y);
std::array<double, 3> pixel_ray(const FrameRequest& request, const CameraPose& pose, uint32_t x, uint32_t y);

// Distance from the camera to the ground along each pixel's view ray (+inf where the ray
// misses it), with the same camera model as the library.
std::vector<float> ground_depth(const FrameRequest& request, const std::array<double, 3>& camera,
                                double planet_radius_m);

} // namespace host
