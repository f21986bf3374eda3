// The context (what every view shares) and the view (one camera): who owns what, and the
// rules that make recording from several threads safe.
//
// Threads: everything in Context below `mutex` is guarded by it, held briefly by every
// call that reads or changes shared state (settings, the initialisation, pipeline
// creation, the list of views). A view's own state is touched only by the one thread
// recording that view (the host's rule: calls on one view do not overlap), except its
// timeline, which has its own lock for csk_view_get_timings from other threads. So two
// views record in parallel, meeting only for the short locked part of each frame.
#pragma once

#include "core/host_memory.h"
#include "core/log.h"
#include "passes/atmosphere_pass.h"
#include "passes/cloud_pass.h"
#include "frame_setup.h"
#include "passes/noise_pass.h"
#include "passes/shadow_pass.h"
#include "passes/temporal_pass.h"
#include "passes/weather_pass.h"
#include "vk/timeline.h"
#include "vk/vk_device.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <mutex>

namespace csk {

constexpr uint32_t kMaxViewSize = 16384;

struct View;

// The content every frame reads but none writes (noise volumes, the default weather map
// until the host updates it, the cloud pass's stand-in image) exists on the GPU only once a recording of its generation has
// been executed there. Until the completion marker of such a recording proves it (or the
// host declares its csk_vk_cmd_prepare submitted), every recording records it again:
// generation discards old contents, so a dropped command buffer costs time, never garbage.
struct Initialisation {
    uint32_t seed = 0;      // whose content the recordings below generate
    bool confirmed = false; // the content of `seed` exists on the GPU
    vk::Timeline prepare_timeline; // csk_vk_cmd_prepare's recordings
    uint32_t prepare_first_serial = 0; // first prepare recording of `seed`'s content; 0: none
    // The command buffer of the last csk_vk_cmd_prepare call, and whether that call recorded
    // the generation of `seed`: frames with CSK_FRAME_AFTER_PREPARE in it skip theirs.
    VkCommandBuffer last_prepare_cmd = VK_NULL_HANDLE;
    bool last_prepare_generated = false;
};

struct Context {
    HostMemory host;
    Logger logger;
    vk::Device device;
    uint32_t queue_family_index = 0;
    uint32_t frames_in_flight = 2;
    bool frame_params_in_storage_buffer = false;
    // The march issues each sample's texture reads together (CSK_FLAG_BATCHED_FETCH): GPUs
    // hide the read latency that bounds the long, incoherent rays of a temporal pattern's
    // march; coherent full-resolution warps and CPU implementations would only do more reads
    // (H200 at 1440p: 1/16 march 3% faster, every pixel 13% slower). Auto: batched on GPUs for
    // the temporal patterns. CLOUDSKY_FETCH_BATCHING=on|off forces either (docs/architecture.md).
    enum class FetchBatching { Auto, On, Off };
    FetchBatching fetch_batching = FetchBatching::Auto;
    bool batching_device = false; // Auto batches on this device (not VK_PHYSICAL_DEVICE_TYPE_CPU)
    // Pixels per axis that one cloud-pass invocation shades when there are no clouds (1, 2 or
    // 4; CSK_FLAG_SKY_TILE_*), to spread an invocation's fixed cost over more sky pixels. 2:
    // the empty sky at 2560x1440 on an H100 (2026-12-21, median of 40 frames) took 0.0436 ms
    // with 1, 0.0292 ms with 2 and 0.0338 ms with 4; on lavapipe all three take the same time
    // (640x360, 14 ms). CLOUDSKY_SKY_TILE=1|2|4 in the environment picks one when a context
    // is created (bench/gpu_run.sh's `sky` step).
    uint32_t sky_tile = 2;
    // Light-march samples whose reads a batched march issues together (CSK_FLAG_BATCHED_FETCH):
    // 4, or 8 (CSK_FLAG_LIGHT_BATCH_8: `high`'s 6 samples in one read latency instead of two,
    // for twice the registers). 4 until 8 is measured faster on a GPU (bench/gpu_run.sh);
    // CLOUDSKY_LIGHT_BATCH=4|8 picks one when a context is created.
    uint32_t light_batch = 4;
    // The temporal pass can stage each workgroup's samples and clip boxes in shared memory
    // (CSK_FLAG_STAGED_SAMPLES). Off on every device: a workgroup's barrier costs more than
    // the reads it saves, on lavapipe (640x360: 93-121 ms staged against 63-67 ms per pixel)
    // and on an H100 (2560x1440, `high`, median of 20 frames, 2026-12-21: the temporal pass
    // 0.273 ms staged against 0.249 ms; with whole rays 0.263 against 0.187).
    // CLOUDSKY_TEMPORAL_STAGING=on forces it.
    bool staged_temporal = false;
    // The sparse march cuts rays into csk_settings.march_segments parts: on GPUs, where the
    // longest rays set the dispatch's time; CPU implementations run invocations one after
    // another and would only do more work (lavapipe, 1920x1080: 4 parts cost the march and
    // the temporal pass's composite). CLOUDSKY_MARCH_PARTS=on|off forces either.
    bool march_parts = false;
    // The layer shadow map (0.5.2): with several layers the real-time presets (long and short
    // steps) read the decks above a point from the view's map instead of marching them
    // (ShadowPass), on GPUs. CPU implementations march them: the map's 65,536 lines a cascade
    // cost lavapipe more than the reads they save (320x180 `high`, three decks, 4 scenarios:
    // the cloud pass 27-59 ms marched, 22-56 ms with the map, which takes 65-89 ms more on its
    // updating frames).
    // CLOUDSKY_LAYER_SHADOW_MAP=on|off forces either.
    bool layer_shadow_map = false;
    // A view's cloud shadow map shadows the air as well as the ground (0.5.2): the aerial
    // perspective loses the sun's single scattering where the map shadows the ray (light
    // shafts). CLOUDSKY_LIGHT_SHAFTS=off leaves the air unshadowed (0.5.1's haze).
    bool light_shafts = true;
    // The column incidence (0.5.4's lighting; on trial in 0.5.3, issue 28; csk_sun_octaves_column):
    // the cloud pass's octaves beyond the first see the optical depth straight up to the top of
    // the cloud type's profile too (from the lit sample's own density: csk_profile_column, no
    // texture read), as the reference does (there the column is marched).
    // CLOUDSKY_COLUMN_INCIDENCE=off draws 0.5.3's octaves.
    bool column_incidence = true;
    VkPipelineCache pipeline_cache = VK_NULL_HANDLE; // internally synchronized by Vulkan
    PassEnvironment env() { return {device, pipeline_cache, host, frames_in_flight, frame_params_in_storage_buffer}; }

    std::mutex mutex;
    csk_settings settings{}; // effective values
    NoisePass noise;
    WeatherPass weather;
    AtmospherePass atmosphere;
    CloudPass clouds;
    TemporalPass temporal;
    ShadowPass shadow;
    Initialisation init;
    View* views = nullptr; // intrusive list of live views
};

struct View {
    Context* context = nullptr;
    View* next_view = nullptr; // guarded by the context's mutex
    uint32_t width = 0, height = 0;
    AtmosphereViewState atmosphere;
    CloudViewState clouds;
    TemporalViewState temporal;
    TemporalHistory temporal_history; // the last temporal frame's camera (CPU)
    ShadowViewState shadow;           // its cloud shadow map, when asked for (enabled)
    ShadowViewState layer_shadow;     // its layer shadow map (always made; drawn with several layers)
    vk::Timeline timeline;
    uint32_t init_first_serial = 0; // guarded by the context's mutex: see Initialisation
    bool has_rendered = false;
    uint64_t last_frame_index = 0;
    // The command buffer each per-frame slot was last recorded into: a second frame of the
    // view in the same slot and command buffer would overwrite the first's descriptor sets
    // and parameters before either runs (render.cpp refuses it).
    VkCommandBuffer slot_command_buffers[8] = {};
};

csk_result create_context(const csk_vk_context_create_info& info, const WeatherMapConfig& weather, Context** out);
void destroy_context(Context* context);
// `frames_kept`: frames whose timings the view keeps (csk_view_timings_create_info);
// `shadow`: its cloud shadow map's configuration (csk_vk_cloud_shadow_create_info), or none.
csk_result create_view(Context& context, const csk_view_create_info& info, uint32_t frames_kept,
                       const ShadowConfig* shadow, View** out);
void destroy_view(View* view);
// The view's temporal images, made with the view and on a resize (never while recording) when
// the settings use a temporal pattern; a frame makes them only if a pattern was set later.
csk_result create_temporal_images(Context& context, View& view);
csk_result resize_view(View& view, uint32_t width, uint32_t height);

// Under the context's lock: whether a recording must include the initialisation, after
// checking the completion markers for proof that an earlier one was executed.
bool initialisation_pending(Context& context);
// Records the initialisation (every pass's shared content, for `seed`) into `cmd`. The
// passes' objects do not change after creation, so this needs no lock.
void record_initialisation(Context& context, VkCommandBuffer cmd, vk::Recording& timing, uint32_t seed);

csk_result record_frame(Context& context, VkCommandBuffer cmd, const csk_frame& frame);
csk_result record_prepare(Context& context, VkCommandBuffer cmd);
// `map`: the map the region lands in (weather_update_target: kAllMaps or one).
csk_result record_weather_image_update(Context& context, VkCommandBuffer cmd, const csk_vk_weather_image_update& update,
                                       int map);

} // namespace csk
