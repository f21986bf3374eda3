#include "weather_pass.h"

#include "../api/settings.h"
#include "../core/raw_enum.h"
#include "../host_images.h"
#include "../struct_chain.h"

#include "cloudsky_spirv/csk_spv_weather.h"
#include "cloudsky_spirv/csk_spv_weather_blend.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace csk {
namespace {

constexpr VkDeviceSize kDefaultStagingCap = 16ull << 20;
constexpr VkDeviceSize kMinStaging = 4096, kMaxStaging = 256ull << 20;
constexpr double kMaxTransition = 1e6; // s

// A barrier of a map image over all its array layers (every layer's map).
VkImageMemoryBarrier every_map(VkImageMemoryBarrier b) {
    b.subresourceRange.layerCount = VK_REMAINING_ARRAY_LAYERS;
    return b;
}

uint8_t unorm8(float v) {
    return uint8_t(std::floor(v * 255.0f + 0.5f)); // rounded like csk_unorm8_bits
}

csk_result check_transition(const Logger& log, double seconds, const char* name) {
    if (!(seconds >= 0.0 && seconds <= kMaxTransition))
        return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_WEATHER_TRANSITION,
                        "%s->transition_s is %g; valid range is 0..1e6 s (0: at once)", name, seconds);
    return CSK_SUCCESS;
}

csk_result check_region(const Logger& log, uint32_t map_size, uint32_t x, uint32_t y, uint32_t width, uint32_t height,
                        const char* name) {
    if (width == 0 || height == 0 || x >= map_size || y >= map_size || width > map_size - x ||
        height > map_size - y)
        return log.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP,
                        "%s region x %u, y %u, %u x %u texels is empty or leaves the %u x %u weather map", name, x, y,
                        width, height, map_size, map_size);
    return CSK_SUCCESS;
}

} // namespace

csk_result weather_map_config(const Logger& log, const csk_vk_weather_map_create_info* info,
                              const csk_vk_layer_weather_create_info* layers, WeatherMapConfig* out) {
    WeatherMapConfig c;
    // (Their `next` links were checked as one chain by the caller.)
    if (layers) {
        c.map_count = layers->map_count ? layers->map_count : CSK_MAX_CLOUD_LAYERS;
        if (c.map_count > CSK_MAX_CLOUD_LAYERS)
            return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_OUT_OF_RANGE,
                            "csk_vk_layer_weather_create_info.map_count is %u; valid: 1..%u (0 = %u, a map per layer)",
                            layers->map_count, CSK_MAX_CLOUD_LAYERS, CSK_MAX_CLOUD_LAYERS);
    }
    if (info) {
        if (info->map_size) c.map_size = info->map_size;
        const uint32_t n = c.map_size;
        if (n < 256 || n > 4096 || (n & (n - 1)) != 0)
            return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_OUT_OF_RANGE,
                            "csk_vk_weather_map_create_info.map_size is %u; valid: 256, 512, 1024, 2048, 4096 (0 = 512)",
                            info->map_size);
        c.staging_bytes_per_frame = info->staging_bytes_per_frame;
        if (c.staging_bytes_per_frame && (c.staging_bytes_per_frame < kMinStaging || c.staging_bytes_per_frame > kMaxStaging))
            return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_OUT_OF_RANGE,
                            "csk_vk_weather_map_create_info.staging_bytes_per_frame is %llu; valid: 4096..268435456 "
                            "(0 = the whole map, at most 16 MiB)",
                            static_cast<unsigned long long>(c.staging_bytes_per_frame));
    }
    if (!c.staging_bytes_per_frame)
        c.staging_bytes_per_frame = std::min<VkDeviceSize>(VkDeviceSize(c.map_size) * c.map_size * 4, kDefaultStagingCap);
    *out = c;
    return CSK_SUCCESS;
}

csk_result weather_update_target(const Logger& log, const void* next, const char* owner, const char* owner_type,
                                 uint32_t map_count, int* out_map) {
    *out_map = kAllMaps;
    const void* found = nullptr;
    csk_result r = check_chain_with(log, next, owner, owner_type, CSK_STRUCTURE_TYPE_WEATHER_LAYER, "csk_weather_layer",
                                    &found);
    if (r != CSK_SUCCESS || !found) return r;
    const uint32_t layer = static_cast<const csk_weather_layer*>(found)->layer;
    if (layer < 1 || layer > CSK_MAX_CLOUD_LAYERS)
        return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_WEATHER_NO_LAYER_MAP,
                        "%s->next (csk_weather_layer) names layer %u; layers are 1..%u", owner, layer,
                        CSK_MAX_CLOUD_LAYERS);
    if (layer > map_count)
        return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_WEATHER_NO_LAYER_MAP,
                        "%s->next (csk_weather_layer) names layer %u, which reads the first layer's map: the context "
                        "has %u weather map%s (chain csk_vk_layer_weather_create_info with map_count >= %u at context "
                        "creation, or update without csk_weather_layer)",
                        owner, layer, map_count, map_count == 1 ? "" : "s", layer);
    *out_map = int(weather_map_of_layer(layer, map_count));
    return CSK_SUCCESS;
}

csk_result WeatherPass::create(const PassEnvironment& env, const WeatherMapConfig& config) {
    const vk::Device& d = env.device;
    map_size_ = config.map_size;
    staging_per_frame_ = config.staging_bytes_per_frame;
    map_count_ = config.map_count;
    // Written through UINT views (generation, blending: see NoisePass::create), by copies
    // (uploads, a transition's start), sampled as UNORM.
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                    VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    const char* names[2] = {"weather map", "weather transition target"};
    csk_result r = CSK_SUCCESS;
    for (int i = 0; i < 2 && r == CSK_SUCCESS; ++i)
        r = vk::create_image(d, VK_IMAGE_TYPE_2D, VK_FORMAT_R8G8B8A8_UNORM, {map_size_, map_size_, 1}, usage, names[i],
                             &maps_[i], VK_FORMAT_R8G8B8A8_UINT, map_count_);
    for (int i = 0; i < 2 && r == CSK_SUCCESS; ++i) {
        VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        view.image = maps_[i].image;
        view.viewType = VK_IMAGE_VIEW_TYPE_2D;
        view.format = VK_FORMAT_R8G8B8A8_UNORM;
        view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        const VkResult vr = d.fn.vkCreateImageView(d.device, &view, d.allocator, &first_map_views_[i]);
        if (vr != VK_SUCCESS) r = vk::vulkan_failure(d, vr, "vkCreateImageView", names[i]);
    }
    for (int i = 0; i < 2 && r == CSK_SUCCESS; ++i)
        r = vk::create_storage_image_kernel(d, env.pipeline_cache, {csk_spv_weather, sizeof csk_spv_weather},
                                            sizeof(gpu::GenPushConstants), maps_[i].storage_view,
                                            "weather generation", &generation_[i]);
    const VkImageView both[2] = {maps_[0].storage_view, maps_[1].storage_view};
    if (r == CSK_SUCCESS)
        r = vk::create_storage_image_kernel(d, env.pipeline_cache, {csk_spv_weather_blend, sizeof csk_spv_weather_blend},
                                            sizeof(gpu::GenPushConstants), both, 2, "weather transition blend",
                                            &blend_kernel_);
    if (r == CSK_SUCCESS) r = upload_timeline_.create(d, env.host, 1, false, "weather upload completion marker");
    return r;
}

void WeatherPass::destroy(const PassEnvironment& env) {
    upload_timeline_.destroy(env.device, env.host);
    vk::destroy_buffer(env.device, staging_);
    vk::destroy_storage_image_kernel(env.device, blend_kernel_);
    for (int i = 0; i < 2; ++i) {
        vk::destroy_storage_image_kernel(env.device, generation_[i]);
        if (first_map_views_[i]) env.device.fn.vkDestroyImageView(env.device.device, first_map_views_[i], env.device.allocator);
        first_map_views_[i] = VK_NULL_HANDLE;
        vk::destroy_image(env.device, maps_[i]);
    }
}

void WeatherPass::record_generation(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing,
                                    uint32_t seed) {
    const vk::Functions& fn = env.device.fn;
    // Earlier frames may still sample the maps (earlier in submission order): wait for them.
    VkImageMemoryBarrier b[2];
    for (int i = 0; i < 2; ++i)
        b[i] = every_map(barrier_to_rewrite(maps_[i].image));
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 2, b);
    timing.begin_pass(kTimingName);
    const gpu::GenPushConstants push{glm::uvec4(map_size_, map_size_, 1, seed)};
    const uint32_t groups[3] = {map_size_ / CSK_IMAGE_GROUP, map_size_ / CSK_IMAGE_GROUP, map_count_};
    // Both maps (every layer's), so that the one a transition will target is valid to bind from the start.
    for (int i = 0; i < 2; ++i) vk::dispatch_storage_image_kernel(env.device, cmd, generation_[i], &push, groups);
    timing.end_pass();
    for (int i = 0; i < 2; ++i)
        b[i] = every_map(image_barrier(maps_[i].image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                                       VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL));
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 2, b);
    current_ = 0;
    running_ = start_pending_ = false;
    blend_ = 1.0f;
}

// An entry's staging is free once the recording that carried it has executed; a null
// consumer is a view destroyed since, whose frames the host waited for.
void WeatherPass::reclaim() {
    while (staged_count_ > 0) {
        const Staged& s = staged_[staged_first_];
        if (!s.recorded || (s.consumer && !s.consumer->has_completed(s.serial))) break;
        staged_first_ = (staged_first_ + 1) % kMaxStaged;
        --staged_count_;
    }
    if (staged_count_ == 0) head_ = 0;
}

void WeatherPass::forget_consumer(const vk::Timeline* consumer) {
    for (uint32_t i = 0; i < staged_count_; ++i) {
        Staged& s = staged_[(staged_first_ + i) % kMaxStaged];
        if (s.recorded && s.consumer == consumer) s.consumer = nullptr;
    }
    reclaim();
}

// A FIFO ring: the live bytes run from the oldest entry's offset to head_ (wrapping once).
bool WeatherPass::allocate(VkDeviceSize bytes, VkDeviceSize* offset) const {
    const VkDeviceSize capacity = staging_.bytes();
    if (staged_count_ == kMaxStaged) return false;
    if (staged_count_ == 0) {
        *offset = 0;
        return bytes <= capacity;
    }
    const VkDeviceSize tail = staged_[staged_first_].offset;
    if (head_ > tail) { // live: [tail, head)
        if (capacity - head_ >= bytes) {
            *offset = head_;
            return true;
        }
        if (tail >= bytes) {
            *offset = 0;
            return true;
        }
        return false;
    }
    // Wrapped, live: [tail, capacity) and [0, head); head == tail: full.
    if (head_ < tail && tail - head_ >= bytes) {
        *offset = head_;
        return true;
    }
    return false;
}

csk_result check_weather_update(const Logger& log, uint32_t map_size, VkDeviceSize max_bytes,
                                const csk_weather_update& u, VkDeviceSize* staged_bytes) {
    const char* name = "update";
    csk_result r = check_region(log, map_size, u.x, u.y, u.width, u.height, name);
    if (r != CSK_SUCCESS) return r;
    r = check_transition(log, u.transition_s, name);
    if (r != CSK_SUCCESS) return r;
    const uint32_t format = raw_enum(u.format);
    if (format != CSK_WEATHER_FORMAT_RGBA8_UNORM && format != CSK_WEATHER_FORMAT_RGBA32_FLOAT)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_ENUM_VALUE,
                        "update->format is %u; valid: CSK_WEATHER_FORMAT_RGBA8_UNORM (1), "
                        "CSK_WEATHER_FORMAT_RGBA32_FLOAT (2)",
                        format);
    const size_t texel_size = format == CSK_WEATHER_FORMAT_RGBA8_UNORM ? 4 : 16;
    if (!u.texels)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "update->texels is NULL");
    const size_t row_bytes = size_t(u.width) * texel_size;
    const size_t pitch = u.row_pitch_bytes ? u.row_pitch_bytes : row_bytes;
    if (pitch < row_bytes)
        return log.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_DATA_TOO_SMALL,
                        "update->row_pitch_bytes is %zu, less than a row of %u texels (%zu bytes)", u.row_pitch_bytes,
                        u.width, row_bytes);
    // Overflow-safe: height <= 4096, pitch checked against data_bytes by division.
    if (u.data_bytes < row_bytes || (u.height > 1 && (u.data_bytes - row_bytes) / pitch < size_t(u.height - 1)))
        return log.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_DATA_TOO_SMALL,
                        "update->data_bytes is %zu; %u rows of %u texels with a pitch of %zu bytes need %zu",
                        u.data_bytes, u.height, u.width, pitch, (size_t(u.height) - 1) * pitch + row_bytes);
    const VkDeviceSize bytes = VkDeviceSize(u.width) * u.height * 4;
    if (bytes > max_bytes)
        return log.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_WEATHER_UPDATE_TOO_LARGE,
                        "the update holds %llu bytes (%u x %u texels); one update may hold at most %llu "
                        "(csk_vk_weather_map_create_info.staging_bytes_per_frame): split it into regions",
                        static_cast<unsigned long long>(bytes), u.width, u.height,
                        static_cast<unsigned long long>(max_bytes));
    // Float texels are checked in full before anything is written: a refused update leaves
    // the ring and the map as they were.
    const auto* src = static_cast<const unsigned char*>(u.texels);
    if (format == CSK_WEATHER_FORMAT_RGBA32_FLOAT) {
        for (uint32_t j = 0; j < u.height; ++j) {
            const unsigned char* row = src + size_t(j) * pitch;
            for (uint32_t i = 0; i < u.width; ++i) {
                float v[4];
                std::memcpy(v, row + size_t(i) * 16, sizeof v);
                for (int c = 0; c < 3; ++c)
                    if (!(v[c] >= 0.0f && v[c] <= 1.0f))
                        return log.fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_WEATHER_TEXEL_OUT_OF_RANGE,
                                        "update texel (%u, %u) of the region has %s = %g; R, G and B must be finite "
                                        "and 0..1",
                                        i, j, c == 0 ? "R (coverage)" : c == 1 ? "G (reserved)" : "B (type)",
                                        double(v[c]));
            }
        }
    }
    *staged_bytes = bytes;
    return CSK_SUCCESS;
}

void convert_weather_texels(const csk_weather_update& u, unsigned char* dst) {
    const size_t texel_size = raw_enum(u.format) == CSK_WEATHER_FORMAT_RGBA8_UNORM ? 4 : 16;
    const size_t row_bytes = size_t(u.width) * texel_size;
    const size_t pitch = u.row_pitch_bytes ? u.row_pitch_bytes : row_bytes;
    const auto* src = static_cast<const unsigned char*>(u.texels);
    for (uint32_t j = 0; j < u.height; ++j) {
        const unsigned char* row = src + size_t(j) * pitch;
        unsigned char* out = dst + size_t(j) * u.width * 4;
        if (raw_enum(u.format) == CSK_WEATHER_FORMAT_RGBA8_UNORM) {
            std::memcpy(out, row, row_bytes);
        } else {
            for (uint32_t i = 0; i < u.width; ++i) {
                float v[4];
                std::memcpy(v, row + size_t(i) * 16, sizeof v);
                for (int c = 0; c < 3; ++c) out[4 * i + c] = unorm8(v[c]);
                out[4 * i + 3] = 255;
            }
        }
    }
}

csk_result WeatherPass::stage(const PassEnvironment& env, const Logger& log, const csk_weather_update& u, int map) {
    VkDeviceSize bytes = 0;
    csk_result r = check_weather_update(log, map_size_, staging_per_frame_, u, &bytes);
    if (r != CSK_SUCCESS) return r;
    // The ring, on the first update: room for every frame in flight plus the one being prepared.
    if (!staging_.buffer) {
        r = vk::create_mapped_buffer(env.device, staging_per_frame_ * (env.frames_in_flight + 1),
                                     VK_BUFFER_USAGE_TRANSFER_SRC_BIT, "weather staging ring", &staging_);
        if (r != CSK_SUCCESS) return r;
    }
    reclaim();
    VkDeviceSize offset = 0;
    if (!allocate(bytes, &offset)) {
        log.log(CSK_LOG_LEVEL_WARNING, CSK_LOG_ID_WEATHER_STAGING_FULL,
                "weather staging ring full (%llu bytes wanted): record and submit a frame, then retry",
                static_cast<unsigned long long>(bytes));
        return CSK_NOT_READY;
    }
    convert_weather_texels(u, static_cast<unsigned char*>(staging_.mapped()) + offset);
    Staged& s = staged_[(staged_first_ + staged_count_) % kMaxStaged];
    s = Staged{};
    s.offset = offset;
    s.bytes = bytes;
    s.x = u.x;
    s.y = u.y;
    s.width = u.width;
    s.height = u.height;
    s.map = map;
    s.transition_s = u.transition_s;
    ++staged_count_;
    head_ = offset + bytes;
    ++updates_staged_;
    return CSK_SUCCESS;
}

csk_result WeatherPass::check_image_update(const vk::Device& d, const Logger& log,
                                           const csk_vk_weather_image_update& u) const {
    if (!u.source) return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "update->source is NULL");
    const csk_vk_image& image = *u.source;
    csk_result r = check_transfer_source(d, log, image, "update->source");
    if (r != CSK_SUCCESS) return r;
    if (raw_enum(image.format) != VK_FORMAT_R8G8B8A8_UNORM && raw_enum(image.format) != VK_FORMAT_R8G8B8A8_UINT)
        return log.fail(CSK_ERROR_UNSUPPORTED_FORMAT, CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT,
                        "update->source has VkFormat %u; a weather image is R8G8B8A8_UNORM or R8G8B8A8_UINT",
                        raw_enum(image.format));
    r = check_region(log, map_size_, u.x, u.y, image.width, image.height, "update->source");
    if (r != CSK_SUCCESS) return r;
    return check_transition(log, u.transition_s, "update");
}

float WeatherPass::begin_frame(double time_s) {
    if (running_ && !start_pending_ && time_s >= end_s_) { // the target is the weather now
        current_ = 1 - current_;
        running_ = false;
    }
    if (!running_ || start_pending_) return 0.0f;
    return float(std::clamp((time_s - start_s_) / (end_s_ - start_s_), 0.0, 1.0));
}

float WeatherPass::end_frame(double time_s) {
    if (running_ && start_pending_) {
        start_pending_ = false;
        start_s_ = time_s;
        end_s_ = time_s + pending_duration_;
    }
    blend_ = running_ ? float(std::clamp((time_s - start_s_) / (end_s_ - start_s_), 0.0, 1.0)) : 1.0f;
    return running_ ? blend_ : 0.0f;
}

void WeatherPass::to_layout(const PassEnvironment& env, VkCommandBuffer cmd, int map, VkImageLayout layout) {
    // Every step waits for the one before it (copies and the blend kernel alike).
    const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    const VkAccessFlags all = VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT |
                              VK_ACCESS_SHADER_WRITE_BIT;
    const VkImageMemoryBarrier b = every_map(image_barrier(
        maps_[map].image, VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT, all, layouts_[map], layout));
    env.device.fn.vkCmdPipelineBarrier(cmd, stages, stages, 0, 0, nullptr, 0, nullptr, 1, &b);
    layouts_[map] = layout;
}

void WeatherPass::record_region(const PassEnvironment& env, VkCommandBuffer cmd, uint32_t x, uint32_t y,
                                uint32_t width, uint32_t height, int map, double transition_s, float bake_blend,
                                VkDeviceSize staging_offset, VkImage source) {
    const vk::Functions& fn = env.device.fn;
    const int weather = int(current_), target = 1 - int(current_);
    // Which maps this region is written into: the target alone (a transition toward it), or
    // the weather and, while a transition runs, its target too.
    bool into_weather = true, into_target = running_;
    if (transition_s > 0.0) {
        if (!running_) {
            // The target starts as the weather.
            to_layout(env, cmd, weather, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
            to_layout(env, cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
            VkImageCopy whole{};
            whole.srcSubresource = whole.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, map_count_};
            whole.extent = {map_size_, map_size_, 1};
            fn.vkCmdCopyImage(cmd, maps_[weather].image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, maps_[target].image,
                              VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &whole);
        } else if (!start_pending_ && bake_blend > 0.0f) {
            // A new transition from the blend of this moment: both maps become that blend.
            to_layout(env, cmd, 0, VK_IMAGE_LAYOUT_GENERAL);
            to_layout(env, cmd, 1, VK_IMAGE_LAYOUT_GENERAL);
            gpu::GenPushConstants push{glm::uvec4(map_size_, map_size_, current_, 0u)};
            std::memcpy(&push.size_seed.w, &bake_blend, sizeof bake_blend);
            const uint32_t groups[3] = {map_size_ / CSK_IMAGE_GROUP, map_size_ / CSK_IMAGE_GROUP, map_count_};
            vk::dispatch_storage_image_kernel(env.device, cmd, blend_kernel_, &push, groups);
        }
        running_ = true;
        start_pending_ = true; // timed from the next frame
        pending_duration_ = transition_s;
        into_weather = false;
        into_target = true;
    }
    // The array layers written: the one addressed, or every layer's map (the same texels).
    const uint32_t first_layer = map == kAllMaps ? 0u : uint32_t(map);
    const uint32_t layer_count = map == kAllMaps ? map_count_ : 1u;
    for (int image : {weather, target}) {
        if (!(image == weather ? into_weather : into_target)) continue;
        to_layout(env, cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
        VkImageCopy copies[CSK_MAX_CLOUD_LAYERS]{};
        VkBufferImageCopy uploads[CSK_MAX_CLOUD_LAYERS]{};
        for (uint32_t i = 0; i < layer_count; ++i) {
            copies[i].srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            copies[i].dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, first_layer + i, 1};
            copies[i].dstOffset = {int32_t(x), int32_t(y), 0};
            copies[i].extent = {width, height, 1};
            uploads[i].bufferOffset = staging_offset; // each layer from the same staged texels
            uploads[i].imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, first_layer + i, 1};
            uploads[i].imageOffset = {int32_t(x), int32_t(y), 0};
            uploads[i].imageExtent = {width, height, 1};
        }
        if (source)
            fn.vkCmdCopyImage(cmd, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, maps_[image].image,
                              VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, layer_count, copies);
        else
            fn.vkCmdCopyBufferToImage(cmd, staging_.buffer, maps_[image].image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                      layer_count, uploads);
    }
    host_owned_ = true;
}

bool WeatherPass::has_unrecorded() const {
    for (uint32_t i = 0; i < staged_count_; ++i)
        if (!staged_[(staged_first_ + i) % kMaxStaged].recorded) return true;
    return false;
}

void WeatherPass::record_updates(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing,
                                 const vk::Timeline* consumer, uint32_t serial, float bake_blend,
                                 const csk_vk_weather_image_update* image, int image_map) {
    if (!has_unrecorded() && !image) return;
    const vk::Functions& fn = env.device.fn;
    // The maps are SHADER_READ_ONLY between recordings (to_layout's first barrier waits for
    // earlier frames' reads); the host's image goes to TRANSFER_SRC after its last use.
    const VkPipelineStageFlags ours = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    if (image) {
        const csk_vk_image& src = *image->source;
        const VkImageMemoryBarrier in = image_barrier(src.image, src.access_before, VK_ACCESS_TRANSFER_READ_BIT,
                                                      src.layout_before, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
        fn.vkCmdPipelineBarrier(cmd, src.stage_before ? src.stage_before : VkPipelineStageFlags(VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT),
                                ours, 0, 0, nullptr, 0, nullptr, 1, &in);
    }
    layouts_[0] = layouts_[1] = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    timing.begin_pass(kUpdateTimingName);
    for (uint32_t i = 0; i < staged_count_; ++i) {
        Staged& s = staged_[(staged_first_ + i) % kMaxStaged];
        if (s.recorded) continue;
        record_region(env, cmd, s.x, s.y, s.width, s.height, s.map, s.transition_s, bake_blend, s.offset,
                      VK_NULL_HANDLE);
        s.recorded = true;
        s.consumer = consumer;
        s.serial = serial;
        ++updates_recorded_;
    }
    if (image) {
        record_region(env, cmd, image->x, image->y, image->source->width, image->source->height, image_map,
                      image->transition_s, bake_blend, 0, image->source->image);
        ++updates_recorded_;
    }
    for (int map = 0; map < 2; ++map) to_layout(env, cmd, map, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    timing.end_pass();
    if (image) {
        const csk_vk_image& src = *image->source;
        const VkImageMemoryBarrier out = image_barrier(src.image, 0, src.access_after,
                                                       VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, src.layout_after);
        fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                                src.stage_after ? src.stage_after : VkPipelineStageFlags(VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT),
                                0, 0, nullptr, 0, nullptr, 1, &out);
    }
}

void WeatherPass::state(csk_weather_state* out) {
    reclaim();
    out->map_size = map_size_;
    out->transition_running = running_ ? 1u : 0u;
    out->blend = running_ && start_pending_ ? 0.0f : blend_;
    out->transition_start_s = start_s_;
    out->transition_end_s = end_s_;
    out->drift = drift_;
    out->staging_bytes = staging_.bytes();
    out->staging_bytes_per_frame = staging_per_frame_;
    VkDeviceSize in_use = 0;
    for (uint32_t i = 0; i < staged_count_; ++i) in_use += staged_[(staged_first_ + i) % kMaxStaged].bytes;
    out->staging_bytes_in_use = in_use;
    out->updates_staged = updates_staged_;
    out->updates_recorded = updates_recorded_;
    out->host_owned = host_owned_ ? 1u : 0u;
}

} // namespace csk
