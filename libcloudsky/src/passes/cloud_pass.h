// Pass 2: the cloud march with the sky and the composite, one compute dispatch over the
// view (shaders/clouds.comp): per pixel, march the view ray through the cloud shell, light
// each sample with a short march toward the sun, and write sky + clouds into the host's
// colour image (and, optionally, the cloud layer alone into its cloud image).
//
// Shared: one shader module per (colour format, cloud format), pipelines per specialization
// flags created on first use, the noise sampler, and a 1x1 image bound in place of a cloud
// image the host did not ask for. Per view: the frame-parameter slots and descriptor sets.
#pragma once

#include "pass.h"

#include "../vk/vk_pipeline.h"

namespace csk {

// Formats the pass can write, one SPIR-V variant each (storage images need the format in
// the shader). The same three for the colour and the cloud image.
enum class OutputFormat : uint32_t { Rgba16f = 0, Rgba32f = 1, Rgba8 = 2, Count = 3 };
constexpr uint32_t kOutputFormatCount = uint32_t(OutputFormat::Count);

// The sky tile as the pipeline's flags say it (clouds.comp's main): pixels per axis that an
// invocation shades, and the flag for a tile of 1, 2 or 4 (1: none).
constexpr uint32_t sky_tile_of(uint32_t flags) {
    return (flags & CSK_FLAG_SKY_TILE_4) ? 4 : (flags & CSK_FLAG_SKY_TILE_2) ? 2 : 1;
}
constexpr uint32_t sky_tile_flag(uint32_t tile) {
    return tile == 4 ? CSK_FLAG_SKY_TILE_4 : tile == 2 ? CSK_FLAG_SKY_TILE_2 : 0u;
}

// The flag bits of the sparse march's parts per ray (1..4), in both passes' pipelines.
constexpr uint32_t march_parts_flag(uint32_t parts) {
    return ((parts - 1) << CSK_FLAG_MARCH_PARTS_SHIFT) & CSK_FLAG_MARCH_PARTS_MASK;
}

// False for a VkFormat (given as its raw value) the pass has no variant for.
bool output_format_from_vk(uint32_t format, OutputFormat* out);

// The depth formats a scene's depth image may have (csk_vk_scene), and whether one has a
// stencil aspect too (its barriers must name both).
constexpr uint32_t kDepthFormatCount = 5;
extern const VkFormat kDepthFormats[kDepthFormatCount];
bool depth_format_has_stencil(VkFormat format);

// The embedded SPIR-V of a pass that writes the host's images, [colour format][cloud format]
// in OutputFormat order, for frame parameters in a uniform buffer (`ubo`, GPUs) or a storage
// buffer (`ssbo`, CPUs): csk_spv_<pass>_<colour>_<cloud>_<block> (shaders/CMakeLists.txt).
#define CSK_OUTPUT_VARIANT(pass, color, cloud, block)                                                                 \
    vk::ShaderCode { csk_spv_##pass##_##color##_##cloud##_##block, sizeof csk_spv_##pass##_##color##_##cloud##_##block }
#define CSK_OUTPUT_VARIANTS(pass, block)                                                                               \
    {{CSK_OUTPUT_VARIANT(pass, rgba16f, rgba16f, block), CSK_OUTPUT_VARIANT(pass, rgba16f, rgba32f, block),          \
       CSK_OUTPUT_VARIANT(pass, rgba16f, rgba8, block)},                                                               \
      {CSK_OUTPUT_VARIANT(pass, rgba32f, rgba16f, block), CSK_OUTPUT_VARIANT(pass, rgba32f, rgba32f, block),          \
       CSK_OUTPUT_VARIANT(pass, rgba32f, rgba8, block)},                                                               \
      {CSK_OUTPUT_VARIANT(pass, rgba8, rgba16f, block), CSK_OUTPUT_VARIANT(pass, rgba8, rgba32f, block),              \
       CSK_OUTPUT_VARIANT(pass, rgba8, rgba8, block)}}

using OutputVariants = vk::ShaderCode[kOutputFormatCount][kOutputFormatCount];
using OutputModules = VkShaderModule[kOutputFormatCount][kOutputFormatCount];

// A module per (colour format, cloud format), from the uniform- or storage-buffer variants
// as the device needs (PassEnvironment::frame_params_in_storage_buffer).
csk_result create_output_modules(const PassEnvironment& env, const OutputVariants& with_uniform_buffer,
                                 const OutputVariants& with_storage_buffer, const char* what, OutputModules& out);
void destroy_output_modules(const PassEnvironment& env, OutputModules& modules);

struct CloudViewState {
    vk::Buffer uniforms; // frames_in_flight slots of uniform_stride bytes
    VkDeviceSize uniform_stride = 0;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet sets[kMaxFramesInFlight] = {};
    VkDeviceSize gpu_bytes() const { return uniforms.bytes(); }
};

// The sky's tables as the cloud and temporal passes bind them (AtmospherePass), and the
// view's cloud shadow map for the ground's sunlight (ShadowPass::lookup_descriptor).
struct SkyTableDescriptors {
    VkDescriptorImageInfo transmittance, sky_view, aerial, cloud_shadow; // GENERAL
    VkDescriptorImageInfo aerial_sun, shafts;                            // GENERAL
};

// What one dispatch reads and writes. `cloud` VK_NULL_HANDLE: no cloud image wanted;
// `scene_depth` VK_NULL_HANDLE: no scene (a stand-in is bound).
struct CloudPassImages {
    VkImageView base_noise, detail_noise, weather; // SHADER_READ_ONLY_OPTIMAL
    VkImageView color, cloud;                      // GENERAL
    VkImageView scene_depth;                       // SHADER_READ_ONLY_OPTIMAL
    VkImageView weather_target;                    // a running transition's target (SHADER_READ_ONLY)
    SkyTableDescriptors sky;
    VkImageView stand_in; // a sampled 2D image (SHADER_READ_ONLY) bound in place of an absent scene depth
    VkDescriptorImageInfo layer_shadow; // the view's layer shadow map (GENERAL; ShadowPass::lookup_descriptor)
};

class CloudPass {
  public:
    static constexpr const char* kTimingName = "clouds";

    csk_result create(const PassEnvironment& env);
    void destroy(const PassEnvironment& env);
    csk_result create_view(const PassEnvironment& env, CloudViewState* out) const;
    void destroy_view(const PassEnvironment& env, CloudViewState& view) const;

    // Whether the device can write `format` as a storage image.
    bool supports(OutputFormat format) const { return format_supported_[uint32_t(format)]; }
    // Whether `format` (raw VkFormat) is one of kDepthFormats that the device can sample.
    bool supports_depth(uint32_t format) const;

    // The pipeline of (color, cloud, flags), created on first use. Not thread-safe: the
    // context calls it under its lock.
    csk_result pipeline(const PassEnvironment& env, OutputFormat color, OutputFormat cloud, uint32_t flags,
                        VkPipeline* out);

    // One-time layout of the pass's own image; part of the context's initialisation.
    void record_initialisation(const PassEnvironment& env, VkCommandBuffer cmd) const;

    // Writes `uniforms` into the view's slot, points the slot's descriptor set at `images`
    // and dispatches width x height x parts invocations (clouds.comp: one a pixel, one a march
    // texel and part of its ray, or with a sky tile one per n x n pixels: CSK_FLAG_SKY_TILE_*).
    // The images must already be in their layouts.
    void record(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing, CloudViewState& view,
                uint32_t slot, const gpu::FrameUniforms& uniforms, VkPipeline pipeline,
                const CloudPassImages& images, uint32_t width, uint32_t height, uint32_t parts = 1) const;

    VkDeviceSize gpu_bytes() const { return unused_cloud_target_.bytes(); }

    // The descriptor of the scene's depth: the host's view, or without a scene a stand-in
    // (the weather map: any sampled image will do, the shader does not read it then).
    VkDescriptorImageInfo scene_depth_descriptor(VkImageView scene_depth, VkImageView stand_in) const {
        return scene_depth ? VkDescriptorImageInfo{depth_sampler_, scene_depth, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}
                           : VkDescriptorImageInfo{depth_sampler_, stand_in, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    }

  private:

    VkSampler sampler_ = VK_NULL_HANDLE; // trilinear, repeat: noise and weather
    VkSampler depth_sampler_ = VK_NULL_HANDLE; // nearest, clamp: the scene's depth (texelFetch)
    bool depth_supported_[kDepthFormatCount] = {};
    vk::Image unused_cloud_target_;      // bound when the host wants no cloud image
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    OutputModules modules_ = {};
    vk::FlagPipelines pipelines_[kOutputFormatCount][kOutputFormatCount]; // by flags, on first use
    bool format_supported_[kOutputFormatCount] = {};
};

} // namespace csk
