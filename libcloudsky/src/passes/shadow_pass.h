// The cloud shadow pass: a view's cloud shadow map (shaders/cloud_shadow.comp), the sun's
// transmittance through the clouds on lines parallel to the sun through the ground plane, in
// cascades around the camera (csk_vk_cloud_shadow in cloudsky_vulkan.h). Recorded by the
// view's frames before the clouds, a few cascades a frame; read by the cloud and temporal
// passes for the ground's sunlight, and by the host.
//
// The same pass makes each view's layer shadow map (0.5.2, cloudsky's own, not the host's):
// with several layers, every volumetric layer's optical depth toward the sun on lines through
// a plane normal to the sun, one layer a channel, which the cloud pass reads for the shadow of
// the decks above a point instead of marching them (clouds.comp, mapped_other_layers).
//
// Shared: the pipeline per flags, the samplers, and a 1x1 stand-in bound in the cloud and
// temporal passes of views without a map. Per view: the map, its descriptor sets and where
// each cascade was made (the CPU side of the lookup matrices).
#pragma once

#include "pass.h"

#include "../api/settings.h"
#include "../vk/vk_pipeline.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <glm/glm.hpp>

namespace csk {

struct ShadowConfig {
    uint32_t resolution = 256;
    uint32_t cascades = 3;
    double range_m = 160000.0;
    uint32_t cascades_per_frame = 1;
    uint32_t steps = 32;
    uint32_t update_interval = 2; // frames between updating frames
    // A layer shadow map (CSK_FLAG_LAYER_DEPTHS): cascades on planes normal to the sun, `steps`
    // samples over each layer's stretch of a line.
    bool layer_depths = false;
};

// Every view's layer shadow map: 256 texels a side, cascades of 10, 40 and 160 km (texels of
// 39, 156 and 625 m, finer than the march's light steps of 200 m), 16 samples a layer's
// stretch, one cascade every second frame (each made anew every 6 frames), 1.5 MB.
ShadowConfig layer_shadow_config();

// The effective configuration of a create info (its zeros replaced by the defaults), or
// false with the field that is out of range in `problem`.
bool shadow_config_from(const csk_vk_cloud_shadow_create_info& info, ShadowConfig* out, Problem* problem);

// Side of cascade c (m): range_m / 4^(cascades - 1 - c).
double cascade_extent(const ShadowConfig& config, uint32_t c);
// The direction of the shadow lines for a sun toward `sun` (unit): the sun, raised to the
// elevation of CSK_CLOUD_SHADOW_MIN_SUN_Y where it is lower.
glm::dvec3 shadow_sun(glm::dvec3 sun);

// Where one cascade was last made: the world x, z of its centre on the ground plane (snapped
// to its texels, so that a moving camera does not make the shadows crawl) and its sun line.
// A layer shadow map's cascade is a square on the plane through `origin` (world) normal to its
// sun, with axes axis_u and axis_v; its centre is snapped to its texels along both.
struct ShadowCascade {
    bool written = false;
    glm::dvec2 centre{0.0};
    glm::dvec3 sun{0.0, 1.0, 0.0};
    double extent = 0.0;
    glm::dvec3 origin{0.0}, axis_u{1.0, 0.0, 0.0}, axis_v{0.0, 0.0, 1.0}; // layer shadow maps
};
ShadowCascade place_cascade(const ShadowConfig& config, uint32_t c, glm::dvec3 camera, glm::dvec3 sun);
// A layer shadow map's cascade: on the plane normal to `sun` (unit, unchanged) through `camera`.
ShadowCascade place_layer_cascade(const ShadowConfig& config, uint32_t c, glm::dvec3 camera, glm::dvec3 sun);
// A point relative to `camera` (world, m) -> (u, v, s, 1) of the cascade, in double.
glm::dmat4 shadow_from_camera(const ShadowCascade& cascade, glm::dvec3 camera);

// What a layer shadow map's cascades are made of besides the camera, the sun and the wind
// (which it follows in turn): the settings the clouds' density depends on, and the weather's
// updates. A frame on another content makes the map whole again.
struct LayerShadowContent {
    float values[20] = {};
    uint32_t seed = 0, base_noise_tiles = 0, detail_noise_tiles = 0, exact_filter = 0;
    uint64_t weather_updates = 0;
    bool operator==(const LayerShadowContent& o) const;
};
LayerShadowContent layer_shadow_content(const csk_settings& settings, uint32_t flags, uint64_t weather_updates);

struct ShadowViewState {
    bool enabled = false;
    ShadowConfig config;
    vk::Image map; // rgba16f, config.cascades layers, GENERAL once a frame has been recorded
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet sets[kMaxFramesInFlight] = {};
    ShadowCascade cascades[CSK_MAX_SHADOW_CASCADES];
    uint32_t next_cascade = 0; // the next one a frame updates in turn
    uint32_t frames_to_update = 0; // frames before the next updating one
    bool recorded = false;  // a frame updating every cascade has been recorded
    uint64_t frame_index = 0;
    // A layer shadow map: what its cascades were made of, and whether the last frame of the
    // view used it; a frame on another content, or after frames without it, makes it whole.
    LayerShadowContent content;
    bool used_last_frame = false;
    // A cloud shadow map's light-shaft volume (rgba16f 3D, shaft_columns^2 x CSK_AERIAL_SIZE,
    // GENERAL), made every frame, with descriptor sets of its own.
    vk::Image shafts;
    uint32_t shaft_columns = CSK_SHAFT_COLUMNS;
    bool shafts_made = false; // a recorded frame has made it (and given it its layout)
    VkDescriptorPool shaft_pool = VK_NULL_HANDLE;
    VkDescriptorSet shaft_sets[kMaxFramesInFlight] = {};
    VkDeviceSize gpu_bytes() const { return map.bytes() + shafts.bytes(); }
};

class ShadowPass {
  public:
    static constexpr const char* kTimingName = "cloud_shadow";

    csk_result create(const PassEnvironment& env);
    void destroy(const PassEnvironment& env);
    csk_result create_view(const PassEnvironment& env, const ShadowConfig& config, ShadowViewState* out) const;
    void destroy_view(const PassEnvironment& env, ShadowViewState& view) const;

    // The pipeline of `flags` (CSK_FLAG_CLOUDS, CSK_FLAG_EXACT_FILTER, CSK_FLAG_LAYER_DEPTHS),
    // created on first use, and the light-shaft pass's. Not thread-safe: the context calls them
    // under its lock.
    csk_result pipeline(const PassEnvironment& env, uint32_t flags, VkPipeline* out);
    csk_result shafts_pipeline(const PassEnvironment& env, VkPipeline* out);

    // The stand-in's layout; part of the context's initialisation.
    void record_initialisation(const PassEnvironment& env, VkCommandBuffer cmd) const;

    // Whether this frame updates the view's map (every update_interval-th frame, and always
    // when `all` or before its first whole update); counts the frame.
    static bool due(ShadowViewState& view, bool all);
    // Records this frame's cascades of the view's map: all of them, discarding the old content,
    // when `all` (CSK_FRAME_RESET_HISTORY) or on the view's first frame; else the next
    // cascades_per_frame in turn. `uniforms` at `offset` are the
    // frame's parameters (camera-relative to `camera`, world m); fills their shadow fields for
    // the frame's own lookups.
    struct Fields {
        VkImageView base_noise, detail_noise, weather, weather_target; // SHADER_READ_ONLY_OPTIMAL
    };
    // Timed by the caller: a frame's updates of both maps are its one "cloud_shadow" entry.
    void record(const PassEnvironment& env, VkCommandBuffer cmd, ShadowViewState& view,
                uint32_t slot, VkBuffer uniforms, VkDeviceSize offset,
                VkPipeline pipeline, const Fields& fields, glm::dvec3 camera, glm::dvec3 sun, bool all,
                uint64_t frame_index, gpu::FrameUniforms* frame_uniforms) const;

    // Records this frame's light-shaft volume of a view's cloud shadow map (which a frame has
    // written whole), after its cascades; `uniforms` at `offset` hold the frame's lookup.
    void record_shafts(const PassEnvironment& env, VkCommandBuffer cmd, ShadowViewState& view, uint32_t slot,
                       VkBuffer uniforms, VkDeviceSize offset, VkPipeline pipeline, const Fields& fields) const;
    // The descriptor the cloud and temporal passes bind at CSK_BINDING_SKY_SHAFTS: the view's
    // light-shaft volume, or a stand-in (never read: frame parameters say "no shafts").
    VkDescriptorImageInfo shafts_descriptor(const ShadowViewState& view) const {
        return {lookup_sampler_, view.shafts_made ? view.shafts.view : shaft_stand_in_.view, VK_IMAGE_LAYOUT_GENERAL};
    }
    // The descriptor the cloud and temporal passes bind at CSK_BINDING_CLOUD_SHADOW (and the
    // cloud pass at CSK_BINDING_LAYER_SHADOW, for a layer shadow map): the view's map once a
    // frame wrote it whole, else the stand-in (and frame parameters say "none").
    VkDescriptorImageInfo lookup_descriptor(const ShadowViewState& view) const {
        return {lookup_sampler_, view.recorded ? view.map.view : stand_in_.view, VK_IMAGE_LAYOUT_GENERAL};
    }
    // The shadow fields of frame parameters for the view's map as its cascades stand (for a
    // layer shadow map, the layer_shadow fields).
    static void fill_lookup(const ShadowViewState& view, glm::dvec3 camera, gpu::FrameUniforms* frame_uniforms);
    // The layer_shadow fields of frame parameters for no layer shadow map (the march samples the
    // other layers).
    static void clear_layer_lookup(gpu::FrameUniforms* frame_uniforms);

    VkDeviceSize gpu_bytes() const { return stand_in_.bytes() + shaft_stand_in_.bytes(); }

  private:
    VkSampler field_sampler_ = VK_NULL_HANDLE;  // trilinear, repeat: noise and weather
    VkSampler lookup_sampler_ = VK_NULL_HANDLE; // linear, clamp to edge: the map
    vk::Image stand_in_;                         // 1x1, one layer
    vk::Image shaft_stand_in_;                   // 1x1x1, storage and sampled: bound where no volume is
    VkShaderModule shafts_module_ = VK_NULL_HANDLE;
    vk::FlagPipelines shafts_pipelines_; // one: no flags
    // Points `set` at the frame parameters, the fields, the map written (storage), the map read
    // and the light-shaft volume written (storage).
    void write_set(const PassEnvironment& env, VkDescriptorSet set, VkBuffer uniforms, const Fields& fields,
                   VkImageView map_target, VkImageView map_read, VkImageView shaft_target) const;
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkShaderModule module_ = VK_NULL_HANDLE;
    vk::FlagPipelines pipelines_;
};

} // namespace csk
