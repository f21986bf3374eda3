// Pass 2: the weather map (N^2 RGBA8: R coverage, G reserved, B cloud type), periodic over
// `world_period_m`, and everything that changes it: the default weather generated from the
// seed (shaders/weather.comp), the host's updates staged through a ring of host-visible
// memory and uploaded by the next recording, copies from the host's images, and timed
// transitions between two states of the map.
//
// Each map is a 2D array image of map_count layers, one per cloud layer that has a map of its
// own (csk_vk_layer_weather_create_info; layer N reads array layer weather_map_of_layer).
// Two such images: `weather()` is the state a transition starts from (the weather, when none
// runs), `target()` the state it blends toward; the march samples both while one runs
// (FrameUniforms light.z is the blend). A transition that ends makes its target the weather
// (the two swap roles). Every function here runs under the context's lock.
#pragma once

#include "pass.h"

#include "../core/log.h"
#include "../vk/vk_pipeline.h"

#include <cloudsky/cloudsky_vulkan.h>

namespace csk {

struct WeatherMapConfig {
    uint32_t map_size = 512;
    VkDeviceSize staging_bytes_per_frame = 0; // 0: the whole map, at most 16 MiB
    uint32_t map_count = 1;                   // maps, layers 1..map_count reading their own
};

// Checks csk_vk_weather_map_create_info and csk_vk_layer_weather_create_info (either may be
// NULL: defaults) into `out`.
csk_result weather_map_config(const Logger& log, const csk_vk_weather_map_create_info* info,
                              const csk_vk_layer_weather_create_info* layers, WeatherMapConfig* out);

// The target of an update: kAllMaps, or one map (0-based) from a chained csk_weather_layer,
// which is checked here against the context's `map_count` (`owner` names the update).
constexpr int kAllMaps = -1;
csk_result weather_update_target(const Logger& log, const void* next, const char* owner, const char* owner_type,
                                 uint32_t map_count, int* out_map);

// The checks of csk_update_weather that need no GPU state (region, format, sizes, every
// float texel), for a map of `map_size` and updates of at most `max_bytes` staged bytes;
// on success the bytes it stages. Then the conversion into RGBA8 at `dst` (staged_bytes
// long). Pure functions: fuzz_weather_update drives them.
csk_result check_weather_update(const Logger& log, uint32_t map_size, VkDeviceSize max_bytes,
                                const csk_weather_update& update, VkDeviceSize* staged_bytes);
void convert_weather_texels(const csk_weather_update& update, unsigned char* dst);

class WeatherPass {
  public:
    static constexpr const char* kTimingName = "weather";              // default weather generation
    static constexpr const char* kUpdateTimingName = "weather_update"; // uploads, copies, transitions

    csk_result create(const PassEnvironment& env, const WeatherMapConfig& config);
    void destroy(const PassEnvironment& env);

    // Whether the default weather of the seed is still the map's content (no host update
    // recorded yet): then the initialisation regenerates it.
    bool default_weather() const { return !host_owned_; }
    // Overwrites both maps with the default weather of `seed` and ends any transition,
    // leaving them SHADER_READ_ONLY for compute reads; valid whatever earlier recordings did.
    void record_generation(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing, uint32_t seed);

    // csk_update_weather: checks, converts into the ring (made by the first update: hosts that
    // never update from the CPU hold no staging). Nothing changes on failure.
    // `map`: kAllMaps or the one map (weather_update_target) the region lands in.
    csk_result stage(const PassEnvironment& env, const Logger& log, const csk_weather_update& update, int map);
    // csk_vk_cmd_update_weather: checks the description (before anything is recorded).
    csk_result check_image_update(const vk::Device& d, const Logger& log, const csk_vk_weather_image_update& update) const;

    // A frame at `time_s` is being recorded: ends a transition whose time is up. Returns the
    // blend the march uses before this frame's updates (for record_updates' baking).
    float begin_frame(double time_s);
    // Records the staged updates (and `image`'s copy when not NULL) into `cmd`, each once,
    // in the order they came; `consumer` and `serial` identify the recording, which frees
    // their staging once it has executed. `bake_blend` is the blend the weather shows now.
    void record_updates(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing,
                        const vk::Timeline* consumer, uint32_t serial, float bake_blend,
                        const csk_vk_weather_image_update* image = nullptr, int image_map = kAllMaps);
    // After record_updates in a frame at `time_s`: starts a transition the updates asked
    // for, and returns this frame's blend toward the target (0: the weather alone).
    float end_frame(double time_s);
    // Whether updates wait to be recorded.
    bool has_unrecorded() const;
    // The blend the march showed in the last frame (0: none runs, or it has not started).
    float shown_blend() const { return running_ && !start_pending_ ? blend_ : 0.0f; }

    // A view's timeline is going away (the host waited for its frames): whatever it carried
    // has executed.
    void forget_consumer(const vk::Timeline* consumer);

    uint32_t current_index() const { return current_; }
    VkImageView weather_view() const { return maps_[current_].view; }
    VkImageView target_view() const { return maps_[1 - current_].view; }
    // A 2D view of the weather's first map (SHADER_READ_ONLY between recordings): what the
    // passes bind as the stand-in of an absent sampled 2D image (the scene's depth).
    VkImageView stand_in_view() const { return first_map_views_[current_]; }
    vk::Timeline& upload_timeline() { return upload_timeline_; }
    uint32_t map_size() const { return map_size_; }
    uint32_t map_count() const { return map_count_; }
    // Updates recorded so far (what the maps hold changed with each).
    uint64_t updates_recorded() const { return updates_recorded_; }
    float drift() const { return drift_; }
    void set_drift(float fraction) { drift_ = fraction; }
    VkDeviceSize gpu_bytes() const { return maps_[0].bytes() + maps_[1].bytes() + staging_.bytes(); }
    void state(csk_weather_state* out);

  private:
    // One update in the ring: its texels converted to RGBA8 at `offset`.
    struct Staged {
        VkDeviceSize offset = 0, bytes = 0;
        uint32_t x = 0, y = 0, width = 0, height = 0;
        int map = kAllMaps;
        double transition_s = 0.0;
        bool recorded = false;
        const vk::Timeline* consumer = nullptr;
        uint32_t serial = 0;
    };
    static constexpr uint32_t kMaxStaged = 256;

    void reclaim();
    bool allocate(VkDeviceSize bytes, VkDeviceSize* offset) const;
    // One region written into the map(s) (`map`: one array layer, or kAllMaps), from the
    // ring or from a host image.
    void record_region(const PassEnvironment& env, VkCommandBuffer cmd, uint32_t x, uint32_t y, uint32_t width,
                       uint32_t height, int map, double transition_s, float bake_blend, VkDeviceSize staging_offset,
                       VkImage source);

    // A barrier that moves `map` into `layout` after every earlier step of the recording.
    void to_layout(const PassEnvironment& env, VkCommandBuffer cmd, int map, VkImageLayout layout);

    uint32_t map_size_ = 512;
    uint32_t map_count_ = 1; // array layers of each image: the layers' maps
    VkImageLayout layouts_[2] = {VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    vk::Image maps_[2];
    VkImageView first_map_views_[2] = {}; // 2D views of array layer 0
    vk::StorageImageKernel generation_[2]; // the default weather into map 0 / map 1
    vk::StorageImageKernel blend_kernel_;  // both maps <- their blend
    vk::Buffer staging_;
    VkDeviceSize staging_per_frame_ = 0;
    vk::Timeline upload_timeline_; // completion markers of csk_vk_cmd_update_weather recordings

    Staged staged_[kMaxStaged];
    uint32_t staged_first_ = 0, staged_count_ = 0; // FIFO of the ring's live entries
    VkDeviceSize head_ = 0;                        // where the next allocation may start

    uint32_t current_ = 0;   // which map is the weather
    bool running_ = false;   // a transition runs (or waits for its first frame)
    bool start_pending_ = false; // its start is the next frame's time
    double pending_duration_ = 0.0;
    double start_s_ = 0.0, end_s_ = 0.0;
    float blend_ = 1.0f; // as of the last frame (1: no transition)
    bool host_owned_ = false;
    float drift_ = 0.0f;
    uint64_t updates_staged_ = 0, updates_recorded_ = 0;
};

} // namespace csk
