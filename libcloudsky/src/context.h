// The context (shared state) and the view (per camera), as the passes see them.
#pragma once

#include "core/host_memory.h"
#include "core/log.h"
#include "csk_shader_interface.h"
#include "vk/vk_device.h"

#include <cloudsky/cloudsky_vulkan.h>

namespace csk {

constexpr uint32_t kMaxFramesInFlight = 8;
constexpr uint32_t kMaxViewSize = 16384;

// Output formats the cloud pass can write: one SPIR-V variant each.
enum class ColorFormat : uint32_t { Rgba16f = 0, Rgba32f = 1, Rgba8 = 2, Count = 3 };
enum class CloudFormat : uint32_t { Rgba16f = 0, Rgba32f = 1, Count = 2 };
constexpr uint32_t kCloudFlagCombinations = 512; // every subset of the CSK_FLAG_* bits

// Per-frame timestamps of one view, written around each recorded pass.
struct TimestampSlot {
    uint64_t frame_index = 0;
    bool recorded = false;
    uint32_t pass_count = 0;
    const char* pass_names[CSK_MAX_PASSES] = {};
};

struct View;

struct Context {
    HostMemory host;
    Logger logger;
    vk::Device device;
    uint32_t queue_family_index = 0;
    uint32_t frames_in_flight = 2;
    // The frame parameters live in a uniform buffer on GPUs and in a storage buffer on CPU
    // implementations (see csk_shader_interface.h for why).
    bool frame_params_in_storage_buffer = false;
    VkDescriptorType frame_params_descriptor_type() const {
        return frame_params_in_storage_buffer ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER_DYNAMIC
                                              : VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER_DYNAMIC;
    }

    csk_settings settings{}; // effective values

    // Shared GPU state.
    VkSampler sampler = VK_NULL_HANDLE; // trilinear, repeat: noise and weather
    vk::Image base_noise, detail_noise, weather;
    vk::Image unused_cloud_target; // bound when the host wants no cloud image
    bool generated = false;        // noise and weather hold the current seed's content
    uint32_t generated_seed = 0;
    bool unused_target_ready = false; // its layout is GENERAL

    // Generation passes: one storage image each, a push constant with size and seed.
    VkDescriptorSetLayout gen_set_layout = VK_NULL_HANDLE;
    VkPipelineLayout gen_pipeline_layout = VK_NULL_HANDLE;
    VkDescriptorPool gen_pool = VK_NULL_HANDLE;
    VkDescriptorSet gen_sets[3] = {}; // base, detail, weather
    VkPipeline gen_pipelines[3] = {};

    // Cloud pass: variants by output format, pipelines by specialization flags (lazily).
    VkDescriptorSetLayout cloud_set_layout = VK_NULL_HANDLE;
    VkPipelineLayout cloud_pipeline_layout = VK_NULL_HANDLE;
    VkShaderModule cloud_modules[uint32_t(ColorFormat::Count)][uint32_t(CloudFormat::Count)] = {};
    VkPipeline* cloud_pipelines = nullptr; // [color][cloud][flags], host-allocated
    VkPipelineCache pipeline_cache = VK_NULL_HANDLE;
    bool color_format_supported[uint32_t(ColorFormat::Count)] = {};
    bool cloud_format_supported[uint32_t(CloudFormat::Count)] = {};

    View* views = nullptr; // intrusive list of live views

    VkDeviceSize noise_bytes() const { return base_noise.bytes + detail_noise.bytes; }
};

struct View {
    Context* context = nullptr;
    View* next_view = nullptr;
    uint32_t width = 0, height = 0;

    vk::Buffer uniforms; // frames_in_flight slots of uniform_stride bytes
    VkDeviceSize uniform_stride = 0;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet sets[kMaxFramesInFlight] = {};

    VkQueryPool queries = VK_NULL_HANDLE; // 2 * CSK_MAX_PASSES per slot
    TimestampSlot timestamps[kMaxFramesInFlight];

    bool has_rendered = false;
    uint64_t last_frame_index = 0;

    VkDeviceSize gpu_bytes() const { return uniforms.bytes; }
};

// Records begin/end timestamps of passes into a view's slot.
class PassTimer {
  public:
    PassTimer(const Context& context, View& view, VkCommandBuffer cmd, uint32_t slot);
    void begin(const char* name);
    void end();

  private:
    const Context& context_;
    View& view_;
    VkCommandBuffer cmd_;
    uint32_t slot_;
    bool enabled_;
};

csk_result create_context(const csk_vk_context_create_info& info, Context** out);
void destroy_context(Context* context);
csk_result create_view(Context& context, const csk_view_create_info& info, View** out);
void destroy_view(View* view);

csk_result record_frame(Context& context, VkCommandBuffer cmd, const csk_frame& frame);
csk_result read_timings(const View& view, csk_timings* out);

// The passes (passes/*.cpp).
void record_generation(Context& context, VkCommandBuffer cmd, PassTimer& timer);
csk_result get_cloud_pipeline(Context& context, ColorFormat color, CloudFormat cloud, uint32_t flags,
                              VkPipeline* out);

} // namespace csk
