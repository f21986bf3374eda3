#include "cloud_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

namespace host {
namespace {

// An IEEE half float's value (the cloud shadow map's texels).
float half_to_float(uint16_t h) {
    const uint32_t sign = (h >> 15) & 1u, exponent = (h >> 10) & 0x1Fu, mantissa = h & 0x3FFu;
    float value;
    if (exponent == 0) value = std::ldexp(float(mantissa), -24);
    else if (exponent == 31) value = mantissa ? NAN : INFINITY;
    else value = std::ldexp(float(mantissa | 0x400u), int(exponent) - 25);
    return sign ? -value : value;
}

// IEEE half from float, rounded to nearest (the scene's colours: finite, modest).
uint16_t half_from_float(float f) {
    uint32_t x;
    std::memcpy(&x, &f, 4);
    const uint32_t sign = (x >> 16) & 0x8000u;
    const int exponent = int((x >> 23) & 0xFF) - 127 + 15;
    uint32_t mantissa = x & 0x7FFFFFu;
    if (exponent <= 0) return uint16_t(sign); // below half's normal range: 0
    if (exponent >= 31) return uint16_t(sign | 0x7C00u);
    mantissa += 0x1000u; // round
    if (mantissa & 0x800000u) return uint16_t(sign | (uint32_t(exponent + 1) << 10));
    return uint16_t(sign | (uint32_t(exponent) << 10) | (mantissa >> 13));
}

} // namespace

void CloudSession::on_log(void* user, csk_log_level level, csk_log_id id, const char* message) {
    auto* self = static_cast<CloudSession*>(user);
    if (level == CSK_LOG_LEVEL_ERROR || level == CSK_LOG_LEVEL_WARNING) self->log_.emplace_back(id, message);
}

CloudSession::~CloudSession() {
    if (vulkan_.device()) vkDeviceWaitIdle(vulkan_.device());
    csk_view_destroy(view_);
    csk_context_destroy(context_);
    release_targets();
    for (HostBuffer& b : scene_staging_) vulkan_.destroy_buffer(b);
    if (scene_queries_) vkDestroyQueryPool(vulkan_.device(), scene_queries_, nullptr);
    for (VkFence f : fences_) vkDestroyFence(vulkan_.device(), f, nullptr);
    if (!commands_.empty())
        vkFreeCommandBuffers(vulkan_.device(), vulkan_.command_pool(), uint32_t(commands_.size()), commands_.data());
}

csk_result CloudSession::init(const csk_settings& settings, uint32_t frames_in_flight, std::string* error,
                              const std::function<void(csk_vk_context_create_info&)>& customise) {
    csk_vk_context_create_info info = context_create_info(vulkan_);
    info.frames_in_flight = frames_in_flight;
    info.log = &CloudSession::on_log;
    info.log_user_data = this;
    info.settings = &settings;
    if (customise) customise(info);
    csk_result r = csk_vk_context_create(&info, &context_);
    if (r != CSK_SUCCESS) {
        *error = std::string("csk_vk_context_create: ") + csk_result_to_string(r) +
                 (log_.empty() ? "" : ": " + log_.back().second);
        return r;
    }
    frames_in_flight_ = frames_in_flight ? frames_in_flight : 2;

    commands_.resize(frames_in_flight_);
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = vulkan_.command_pool();
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = frames_in_flight_;
    if (vkAllocateCommandBuffers(vulkan_.device(), &alloc, commands_.data()) != VK_SUCCESS) {
        *error = "vkAllocateCommandBuffers failed";
        return CSK_ERROR_VULKAN;
    }
    fences_.resize(frames_in_flight_);
    for (auto& f : fences_) {
        VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        fence.flags = VK_FENCE_CREATE_SIGNALED_BIT;
        vkCreateFence(vulkan_.device(), &fence, nullptr, &f);
    }
    return CSK_SUCCESS;
}

void CloudSession::release_targets() {
    if (color_.image) vulkan_.destroy_image(color_);
    if (cloud_.image) vulkan_.destroy_image(cloud_);
    if (scene_depth_.image) vulkan_.destroy_image(scene_depth_);
    targets_state_ = TargetState::Fresh;
}

bool CloudSession::ensure_targets(uint32_t width, uint32_t height, VkFormat color_format, bool drawn_scene,
                                  std::string* error) {
    // Sampled too: the window's tone map reads the colour (window/tone_map.h).
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                    VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                    (drawn_scene ? VkImageUsageFlags(VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT) : 0u);
    if (color_.image && color_.width == width && color_.height == height && color_.format == color_format &&
        color_.usage == usage) {
        if (!drawn_scene || (scene_depth_.image && scene_depth_.width == width && scene_depth_.height == height &&
                             (scene_depth_.usage & VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT)))
            return true;
    }
    vkDeviceWaitIdle(vulkan_.device());
    release_targets();
    if (!vulkan_.create_image(width, height, color_format, usage, &color_, error)) return false;
    if (drawn_scene &&
        !vulkan_.create_image(width, height, VK_FORMAT_D32_SFLOAT,
                              VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                  VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                              &scene_depth_, error))
        return false;
    if (!vulkan_.create_image(width, height, VK_FORMAT_R32G32B32A32_SFLOAT, usage, &cloud_, error)) return false;
    // The view (and its temporal history) outlives a change of target format; a new size is
    // a resize.
    csk_result r = CSK_SUCCESS;
    if (!view_) {
        csk_view_create_info info{};
        info.width = width;
        info.height = height;
        csk_vk_cloud_shadow_create_info shadow = cloud_shadow_;
        shadow.type = CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW_CREATE_INFO;
        shadow.next = nullptr;
        if (want_cloud_shadow_) info.next = &shadow;
        r = csk_view_create(context_, &info, &view_);
    } else {
        r = csk_view_resize(view_, width, height);
    }
    if (r != CSK_SUCCESS) {
        *error = std::string("csk_view_create/resize: ") + csk_result_to_string(r);
        return false;
    }
    return true;
}

csk_result CloudSession::prepare(double* wall_ms, std::string* error) {
    const auto start = std::chrono::steady_clock::now();
    csk_result r = CSK_SUCCESS;
    if (!vulkan_.run_commands([&](VkCommandBuffer cmd) { r = csk_vk_cmd_prepare(context_, cmd); }, error))
        return CSK_ERROR_VULKAN;
    if (r != CSK_SUCCESS) {
        *error = std::string("csk_vk_cmd_prepare: ") + csk_result_to_string(r);
        return r;
    }
    if (wall_ms) *wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    csk_timings timings{};
    if (csk_get_prepare_timings(context_, &timings) == CSK_SUCCESS) prepare_timings_ = timings;
    return CSK_SUCCESS;
}

void CloudSession::collect_scene_timing(uint32_t slot, FrameResult* result) {
    if (!scene_queries_ || slot >= scene_timed_.size() || !scene_timed_[slot]) return;
    scene_timed_[slot] = false;
    uint64_t ticks[2] = {0, 0};
    if (vkGetQueryPoolResults(vulkan_.device(), scene_queries_, slot * 2, 2, sizeof ticks, ticks, sizeof(uint64_t),
                              VK_QUERY_RESULT_64_BIT) != VK_SUCCESS)
        return;
    const double ms = double(ticks[1] - ticks[0]) * double(vulkan_.properties().limits.timestampPeriod) * 1e-6;
    result->passes["scene"].gpu_ms.push_back(ms);
}

void CloudSession::collect_timings(uint64_t frame_index, FrameResult* result) {
    csk_timings timings{};
    if (csk_view_get_frame_timings(view_, frame_index, &timings) != CSK_SUCCESS) return;
    for (uint32_t p = 0; p < timings.pass_count; ++p)
        result->passes[timings.passes[p].name].gpu_ms.push_back(timings.passes[p].gpu_ms);
    result->frame_gpu_ms.push_back(timings.total_gpu_ms);
}

bool CloudSession::record_scene_upload(const FrameRequest& request, const std::array<double, 3>& camera,
                                       const CameraPose& pose,
                                       VkCommandBuffer cmd, uint32_t slot, std::vector<float>* distances,
                                       std::vector<float>* colors, std::string* error) {
    const uint32_t w = request.width, h = request.height;
    const size_t pixels = size_t(w) * h;
    const VkFormat depth_format = request.scene_depth_format;
    const VkFormat color_format = request.color_format;
    if (color_format != VK_FORMAT_R32G32B32A32_SFLOAT && color_format != VK_FORMAT_R16G16B16A16_SFLOAT &&
        color_format != VK_FORMAT_R8G8B8A8_UNORM) {
        *error = "a scene needs an RGBA32F, RGBA16F or RGBA8 colour target in this host";
        return false;
    }
    const size_t texel_bytes = color_format == VK_FORMAT_R32G32B32A32_SFLOAT ? 16 : color_format == VK_FORMAT_R16G16B16A16_SFLOAT ? 8 : 4;
    if (!scene_depth_.image || scene_depth_.width != w || scene_depth_.height != h ||
        scene_depth_.format != depth_format) {
        vkDeviceWaitIdle(vulkan_.device());
        if (scene_depth_.image) vulkan_.destroy_image(scene_depth_);
        if (!vulkan_.create_image(w, h, depth_format, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                  &scene_depth_, error))
            return false;
    }
    const VkDeviceSize color_bytes = VkDeviceSize(pixels) * 16, depth_bytes = VkDeviceSize(pixels) * 4;
    scene_staging_.resize(frames_in_flight_);
    HostBuffer& staging = scene_staging_[slot];
    if (staging.size < color_bytes + depth_bytes) {
        vulkan_.destroy_buffer(staging);
        if (!vulkan_.create_host_buffer(color_bytes + depth_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, &staging, error))
            return false;
    }

    // Draw the scene: per pixel ray, the surface's colour and its depth as the projection
    // writes it (view-space z is the distance along the ray times its cosine to the axis).
    const auto forward = direction_from_angles(pose.yaw_deg, pose.pitch_deg);
    const auto p = projection_matrix(pose, double(w) / double(h), request.reversed_z);
    const float far_depth = request.reversed_z ? 0.0f : 1.0f;
    auto* color_out = static_cast<uint8_t*>(staging.mapped);
    auto* depth_out = static_cast<uint8_t*>(staging.mapped) + color_bytes;
    distances->assign(pixels, std::numeric_limits<float>::infinity());
    colors->assign(pixels * 4, 0.0f);
    for (uint32_t y = 0; y < h; ++y) {
        for (uint32_t x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const auto dir = pixel_ray(request, pose, x, y);
            double t = 0.0;
            std::array<float, 4> c{0.0f, 0.0f, 0.0f, 1.0f};
            float depth = far_depth;
            if (request.scene(camera, dir, &t, &c)) {
                const double z = -t * (dir[0] * forward[0] + dir[1] * forward[1] + dir[2] * forward[2]);
                depth = float((double(p[10]) * z + double(p[14])) / (double(p[11]) * z + double(p[15])));
                depth = std::min(std::max(depth, 0.0f), 1.0f);
                (*distances)[i] = float(t);
            }
            for (int k = 0; k < 4; ++k) {
                (*colors)[i * 4 + size_t(k)] = c[size_t(k)];
                uint8_t* out = color_out + i * texel_bytes;
                if (texel_bytes == 16) {
                    std::memcpy(out + k * 4, &c[size_t(k)], 4);
                } else if (texel_bytes == 8) {
                    const uint16_t h = half_from_float(c[size_t(k)]);
                    std::memcpy(out + k * 2, &h, 2);
                } else {
                    out[k] = uint8_t(std::lround(std::min(std::max(c[size_t(k)], 0.0f), 1.0f) * 255.0f));
                }
            }
            if (depth_format == VK_FORMAT_D16_UNORM) {
                const uint16_t v = uint16_t(std::lround(double(depth) * 65535.0));
                std::memcpy(depth_out + i * 2, &v, 2);
            } else if (depth_format == VK_FORMAT_X8_D24_UNORM_PACK32 || depth_format == VK_FORMAT_D24_UNORM_S8_UINT) {
                const uint32_t v = uint32_t(std::lround(double(depth) * 16777215.0));
                std::memcpy(depth_out + i * 4, &v, 4);
            } else {
                std::memcpy(depth_out + i * 4, &depth, 4);
            }
        }
    }

    // Colour target and depth image into TRANSFER_DST (both are overwritten whole), copy.
    VkImageMemoryBarrier to_transfer[2] = {{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER},
                                           {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER}};
    to_transfer[0].srcAccessMask = targets_state_ == TargetState::General ? VkAccessFlags(VK_ACCESS_SHADER_WRITE_BIT) : 0u;
    to_transfer[0].dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_transfer[0].oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    to_transfer[0].newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    to_transfer[0].srcQueueFamilyIndex = to_transfer[0].dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    to_transfer[0].image = color_.image;
    to_transfer[0].subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    to_transfer[1] = to_transfer[0];
    to_transfer[1].srcAccessMask = 0; // cloudsky only read it (and ordered that before TRANSFER)
    to_transfer[1].image = scene_depth_.image;
    to_transfer[1].subresourceRange.aspectMask =
        VK_IMAGE_ASPECT_DEPTH_BIT | (depth_format == VK_FORMAT_D24_UNORM_S8_UINT || depth_format == VK_FORMAT_D32_SFLOAT_S8_UINT
                                         ? VkImageAspectFlags(VK_IMAGE_ASPECT_STENCIL_BIT)
                                         : 0u);
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 2, to_transfer);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {w, h, 1};
    vkCmdCopyBufferToImage(cmd, staging.buffer, color_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    region.bufferOffset = color_bytes;
    region.imageSubresource.aspectMask = VK_IMAGE_ASPECT_DEPTH_BIT;
    vkCmdCopyBufferToImage(cmd, staging.buffer, scene_depth_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    return true;
}

void CloudSession::wait_for_next_slot() {
    if (!fences_.empty()) vkWaitForFences(vulkan_.device(), 1, &fences_[next_slot()], VK_TRUE, UINT64_MAX);
}

csk_result CloudSession::render(const FrameRequest& request, FrameResult* result, std::string* error) {
    if (!ensure_targets(request.width, request.height, request.color_format, bool(request.draw_scene), error))
        return CSK_ERROR_VULKAN;
    *result = FrameResult{};
    result->width = request.width;
    result->height = request.height;

    // A prepare's generation is timed once, with the first render after it.
    for (uint32_t p = 0; p < prepare_timings_.pass_count; ++p)
        result->passes[prepare_timings_.passes[p].name].gpu_ms.push_back(prepare_timings_.passes[p].gpu_ms);
    prepare_timings_ = csk_timings{};

    std::array<double, 3> last_camera = request.camera;
    CameraPose last_pose = request.pose;
    for (uint32_t k = 0; k < request.frames; ++k) {
        const uint32_t slot = uint32_t(next_frame_index_ % frames_in_flight_);
        vkWaitForFences(vulkan_.device(), 1, &fences_[slot], VK_TRUE, UINT64_MAX);
        // The frame this slot carried last has finished: read its timings (every frame is read).
        // (Frames of an earlier call that returned without finishing are read here too.)
        if (next_frame_index_ >= uncollected_ + frames_in_flight_) {
            collect_timings(next_frame_index_ - frames_in_flight_, result);
            uncollected_ = next_frame_index_ - frames_in_flight_ + 1;
        }
        collect_scene_timing(slot, result);
        const bool last = k + 1 == request.frames && request.finish; // leaves the images ready to read
        csk_frame frame = describe_frame(request, k, &last_camera, &last_pose);
        frame.view = view_;
        frame.frame_index = next_frame_index_;
        if (k == 0 && request.reset_history) frame.flags |= CSK_FRAME_RESET_HISTORY;

        // Between frames the images stay in GENERAL; the last frame leaves them ready to copy.
        VkImageLayout layout_before = VK_IMAGE_LAYOUT_UNDEFINED;
        VkPipelineStageFlags stage_before = VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT;
        if (targets_state_ == TargetState::General) {
            layout_before = VK_IMAGE_LAYOUT_GENERAL;
            stage_before = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
        } else if (targets_state_ == TargetState::TransferSource) {
            layout_before = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
            stage_before = VK_PIPELINE_STAGE_TRANSFER_BIT;
        }
        auto describe = [&](const HostImage& img) {
            return last ? describe_image(img, layout_before, stage_before, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                         VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT)
                        : describe_image(img, layout_before, stage_before, VK_IMAGE_LAYOUT_GENERAL,
                                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0);
        };
        csk_vk_image color = describe(color_);
        const csk_vk_image cloud = describe(cloud_);
        frame.color = &color;
        frame.cloud = request.cloud_output ? &cloud : nullptr;

        VkCommandBuffer cmd = commands_[slot];
        vkResetCommandBuffer(cmd, 0);
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        vkBeginCommandBuffer(cmd, &begin);
        // A scene: drawn (uploaded) into the colour target and the depth image first, in this
        // command buffer, as an engine's raster pass would be.
        csk_vk_image depth{};
        csk_vk_scene scene{};
        if (request.scene) {
            if (!record_scene_upload(request, last_camera, last_pose, cmd, slot, &result->depth, &result->scene_color,
                                     error)) {
                vkEndCommandBuffer(cmd);
                return CSK_ERROR_VULKAN;
            }
            color.layout_before = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
            color.stage_before = VK_PIPELINE_STAGE_TRANSFER_BIT;
            color.access_before = VK_ACCESS_TRANSFER_WRITE_BIT;
            depth = describe_image(scene_depth_, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                                   VK_ACCESS_TRANSFER_WRITE_BIT);
            depth.access_before = VK_ACCESS_TRANSFER_WRITE_BIT;
            scene.type = CSK_STRUCTURE_TYPE_VK_SCENE;
            scene.depth = &depth;
            scene.composite = request.composite_over_scene ? 1u : 0u;
            frame.next = &scene;
        } else if (request.draw_scene) {
            if (!scene_queries_) {
                VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
                info.queryType = VK_QUERY_TYPE_TIMESTAMP;
                info.queryCount = 2 * frames_in_flight_;
                if (vkCreateQueryPool(vulkan_.device(), &info, nullptr, &scene_queries_) != VK_SUCCESS)
                    scene_queries_ = VK_NULL_HANDLE;
                scene_timed_.assign(frames_in_flight_, false);
            }
            if (scene_queries_) {
                vkCmdResetQueryPool(cmd, scene_queries_, slot * 2, 2);
                vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, scene_queries_, slot * 2);
            }
            if (!request.draw_scene(cmd, color_, scene_depth_, last_camera, last_pose, error)) {
                vkEndCommandBuffer(cmd);
                return CSK_ERROR_VULKAN;
            }
            if (scene_queries_) {
                vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, scene_queries_, slot * 2 + 1);
                scene_timed_[slot] = true;
            }
            color.layout_before = VK_IMAGE_LAYOUT_GENERAL;
            color.stage_before = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
            color.access_before = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
            // The last frame leaves the depth ready to be read back (the EXR's Z).
            depth = describe_image(scene_depth_, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                   VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                                   last ? VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                   last ? VK_PIPELINE_STAGE_TRANSFER_BIT : VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT,
                                   last ? VkAccessFlags(VK_ACCESS_TRANSFER_READ_BIT) : 0u);
            depth.access_before = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
            scene.type = CSK_STRUCTURE_TYPE_VK_SCENE;
            scene.depth = &depth;
            scene.composite = request.composite_over_scene ? 1u : 0u;
            frame.next = &scene;
        }
        if (request.before_frame && !request.before_frame(k, cmd, error)) {
            vkEndCommandBuffer(cmd);
            return CSK_ERROR_INVALID_STATE;
        }
        csk_result r = csk_vk_cmd_render(context_, cmd, &frame);
        if (r == CSK_SUCCESS && request.after_frame &&
            !request.after_frame(k, cmd, color_,
                                 last ? VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL : VK_IMAGE_LAYOUT_GENERAL, error)) {
            vkEndCommandBuffer(cmd);
            return CSK_ERROR_VULKAN;
        }
        vkEndCommandBuffer(cmd);
        if (r != CSK_SUCCESS) {
            *error = std::string("csk_vk_cmd_render: ") + csk_result_to_string(r) +
                     (log_.empty() ? "" : ": " + log_.back().second);
            return r;
        }
        vkResetFences(vulkan_.device(), 1, &fences_[slot]);
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd;
        if (request.wait_semaphore) {
            submit.waitSemaphoreCount = 1;
            submit.pWaitSemaphores = &request.wait_semaphore;
            submit.pWaitDstStageMask = &request.wait_stage;
        }
        if (request.signal_semaphore) {
            submit.signalSemaphoreCount = 1;
            submit.pSignalSemaphores = &request.signal_semaphore;
        }
        if (vkQueueSubmit(vulkan_.queue(), 1, &submit, fences_[slot]) != VK_SUCCESS) {
            *error = "vkQueueSubmit failed";
            return CSK_ERROR_VULKAN;
        }
        ++next_frame_index_;
        targets_state_ = last && request.finish ? TargetState::TransferSource : TargetState::General;
    }
    if (!request.finish) return CSK_SUCCESS;
    vkQueueWaitIdle(vulkan_.queue());
    const uint64_t unread = std::max<uint64_t>(uncollected_, next_frame_index_ - std::min<uint64_t>(next_frame_index_, frames_in_flight_));
    for (uint64_t f = unread; f < next_frame_index_; ++f) collect_timings(f, result);
    uncollected_ = next_frame_index_;
    for (uint32_t s = 0; s < frames_in_flight_; ++s) collect_scene_timing(s, result);

    if (request.read_back) {
        if (!request.cloud_output) {
            *error = "read_back needs cloud_output";
            return CSK_ERROR_INVALID_ARGUMENT;
        }
        if (!vulkan_.read_rgba32f(cloud_, &result->cloud, error)) return CSK_ERROR_VULKAN;
        if (request.color_format == VK_FORMAT_R32G32B32A32_SFLOAT &&
            !vulkan_.read_rgba32f(color_, &result->color, error))
            return CSK_ERROR_VULKAN;
        csk_settings settings{};
        csk_get_settings(context_, &settings);
        FrameRequest last_request = request;
        last_request.pose = last_pose;
        std::vector<float> ground = ground_depth(last_request, last_camera, settings.planet_radius_m);
        if (request.draw_scene) {
            std::vector<uint8_t> bytes;
            if (!vulkan_.read_bytes(scene_depth_, 4, &bytes, error)) return CSK_ERROR_VULKAN;
            std::vector<float> depth(bytes.size() / 4);
            std::memcpy(depth.data(), bytes.data(), bytes.size());
            // View-space z from the depth (standard or reversed Z, as drawn), then the distance
            // along the pixel ray.
            const auto p = projection_matrix(last_pose, double(request.width) / double(request.height),
                                             request.reversed_z);
            const float far_depth = request.reversed_z ? 0.0f : 1.0f;
            const auto forward = direction_from_angles(last_pose.yaw_deg, last_pose.pitch_deg);
            result->depth.assign(depth.size(), std::numeric_limits<float>::infinity());
            for (uint32_t y = 0; y < request.height; ++y)
                for (uint32_t x = 0; x < request.width; ++x) {
                    const size_t i = size_t(y) * request.width + x;
                    if (depth[i] == far_depth || !std::isfinite(depth[i])) continue;
                    const double z = -double(p[14]) / (double(depth[i]) + double(p[10])); // view-space, < 0
                    const auto dir = pixel_ray(request, last_pose, x, y);
                    const double cosine = dir[0] * forward[0] + dir[1] * forward[1] + dir[2] * forward[2];
                    result->depth[i] = float(-z / cosine);
                }
        }
        // The scene's distance where it has geometry (what is drawn there, also below the
        // ground: cloudsky draws its ground only where the depth holds none), else the ground's.
        if (result->depth.size() == ground.size()) {
            for (size_t i = 0; i < ground.size(); ++i)
                if (!std::isfinite(result->depth[i])) result->depth[i] = ground[i];
        } else {
            result->depth = std::move(ground);
        }
    }
    return CSK_SUCCESS;
}

bool CloudSession::read_cloud_shadow(const std::array<double, 3>& camera, csk_vk_cloud_shadow* info,
                                     std::vector<float>* texels, std::string* error) {
    csk_vk_cloud_shadow shadow{};
    csk_result r = view_ ? csk_vk_view_get_cloud_shadow(view_, camera.data(), &shadow) : CSK_ERROR_INVALID_STATE;
    if (r != CSK_SUCCESS) {
        *error = std::string("csk_vk_view_get_cloud_shadow: ") + csk_result_to_string(r);
        return false;
    }
    *info = shadow;
    if (!shadow.ready) {
        *error = "the cloud shadow map has not been recorded yet";
        return false;
    }
    vkDeviceWaitIdle(vulkan_.device());
    const uint32_t n = shadow.resolution, layers = shadow.cascade_count;
    const VkDeviceSize bytes = VkDeviceSize(n) * n * layers * 8; // RGBA16F
    HostBuffer staging;
    if (!vulkan_.create_host_buffer(bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, &staging, error)) return false;
    const bool ok = vulkan_.run_commands(
        [&](VkCommandBuffer cmd) {
            // Into TRANSFER_SRC_OPTIMAL for the copy, and back to GENERAL, as cloudsky's next
            // frame expects it (csk_vk_cloud_shadow).
            VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
            b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
            b.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
            b.oldLayout = VK_IMAGE_LAYOUT_GENERAL;
            b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
            b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            b.image = shadow.image;
            b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, layers};
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                                 nullptr, 0, nullptr, 1, &b);
            VkBufferImageCopy copy{};
            copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, layers};
            copy.imageExtent = {n, n, 1};
            vkCmdCopyImageToBuffer(cmd, shadow.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.buffer, 1, &copy);
            b.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
            b.dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT;
            b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
            b.newLayout = VK_IMAGE_LAYOUT_GENERAL;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                                 nullptr, 0, nullptr, 1, &b);
        },
        error);
    if (ok) {
        const auto* halves = static_cast<const uint16_t*>(staging.mapped);
        texels->resize(size_t(n) * n * layers * 4);
        for (size_t i = 0; i < texels->size(); ++i) (*texels)[i] = half_to_float(halves[i]);
    }
    vulkan_.destroy_buffer(staging);
    return ok;
}

csk_vk_context_create_info context_create_info(const HeadlessVulkan& vulkan) {
    csk_vk_context_create_info info{};
    info.type = CSK_STRUCTURE_TYPE_VK_CONTEXT_CREATE_INFO;
    info.header_version = CSK_HEADER_VERSION;
    info.instance = vulkan.instance();
    info.physical_device = vulkan.physical_device();
    info.device = vulkan.device();
    info.queue_family_index = vulkan.queue_family();
    info.get_instance_proc_addr = vkGetInstanceProcAddr;
    info.api_version = vulkan.api_version();
    return info;
}

csk_vk_image describe_image(const HostImage& image, VkImageLayout layout_before, VkPipelineStageFlags stage_before,
                            VkImageLayout layout_after, VkPipelineStageFlags stage_after, VkAccessFlags access_after) {
    csk_vk_image d{};
    d.type = CSK_STRUCTURE_TYPE_VK_IMAGE;
    d.image = image.image;
    d.view = image.view;
    d.format = image.format;
    d.usage = image.usage;
    d.width = image.width;
    d.height = image.height;
    d.layout_before = layout_before;
    d.stage_before = stage_before;
    d.access_before = 0; // the previous use only read, or was ordered by cloudsky's barrier out
    d.layout_after = layout_after;
    d.stage_after = stage_after;
    d.access_after = access_after;
    return d;
}

csk_frame describe_frame(const FrameRequest& request, uint32_t k, std::array<double, 3>* camera,
                         CameraPose* pose_out) {
    const double t = double(k) / request.fps;
    CameraPose pose = request.pose;
    if (request.path) {
        request.path(t, camera, &pose);
    } else {
        for (int i = 0; i < 3; ++i) (*camera)[size_t(i)] = request.camera[size_t(i)] + request.velocity[size_t(i)] * t;
    }
    if (pose_out) *pose_out = pose;
    const auto view = view_matrix(pose);
    const auto projection = projection_matrix(pose, double(request.width) / double(request.height), request.reversed_z);
    const auto sun = direction_from_angles(request.sun_azimuth_deg, request.sun_elevation_deg);
    csk_frame frame{};
    frame.type = CSK_STRUCTURE_TYPE_FRAME;
    for (int i = 0; i < 3; ++i) frame.camera_position[i] = (*camera)[size_t(i)];
    for (int i = 0; i < 16; ++i) frame.view_matrix[i] = view[size_t(i)];
    for (int i = 0; i < 16; ++i) frame.projection_matrix[i] = projection[size_t(i)];
    for (int i = 0; i < 3; ++i) frame.sun_direction[i] = float(sun[size_t(i)]);
    frame.time_s = request.time_s + t;
    return frame;
}

std::array<double, 3> pixel_ray(const FrameRequest& request, uint32_t x, uint32_t y) {
    return pixel_ray(request, request.pose, x, y);
}

std::array<double, 3> pixel_ray(const FrameRequest& request, const CameraPose& pose, uint32_t x, uint32_t y) {
    // Exactly as the library builds them: the inverse projection, then the inverse view
    // rotation.
    double right[3], up[3], f[3];
    camera_basis(pose, right, up, f);
    const double tan_half = std::tan(0.5 * pose.fov_y_deg * 3.14159265358979323846 / 180.0);
    const double aspect = double(request.width) / double(request.height);
    const double nx = ((x + 0.5) / request.width * 2.0 - 1.0) * tan_half * aspect;
    const double ny = -((y + 0.5) / request.height * 2.0 - 1.0) * tan_half;
    std::array<double, 3> d;
    for (int i = 0; i < 3; ++i) d[size_t(i)] = f[size_t(i)] + nx * right[i] + ny * up[i];
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (double& c : d) c /= len;
    return d;
}

std::vector<float> ground_depth(const FrameRequest& request, const std::array<double, 3>& camera,
                                double planet_radius_m) {
    const double altitude = camera[1];
    const double rh = planet_radius_m + altitude;
    std::vector<float> depth(size_t(request.width) * request.height, std::numeric_limits<float>::infinity());
    if (altitude <= 0.0) return depth;
    for (uint32_t y = 0; y < request.height; ++y) {
        for (uint32_t x = 0; x < request.width; ++x) {
            const double dy = pixel_ray(request, x, y)[1];
            // Ray from altitude h meets the sphere of radius R: t^2 + 2 rh dy t + (rh^2 - R^2) = 0,
            // with rh^2 - R^2 = h (2R + h); take the nearer root without cancellation.
            const double c = altitude * (2.0 * planet_radius_m + altitude);
            const double disc = rh * rh * dy * dy - c;
            if (dy >= 0.0 || disc < 0.0) continue;
            const double q = -rh * dy + std::sqrt(disc); // the far root, > 0
            depth[size_t(y) * request.width + x] = float(c / q);
        }
    }
    return depth;
}

} // namespace host
