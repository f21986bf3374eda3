// One frame: argument checks, then the recording of every pass the frame needs, with one
// batched barrier into the host's images and one out of them.
#include "context.h"

#include "core/raw_enum.h"
#include "frame_setup.h"

#include <cstring>

namespace csk {
namespace {

bool color_format_index(uint32_t format, ColorFormat* out) {
    switch (format) {
    case VK_FORMAT_R16G16B16A16_SFLOAT: *out = ColorFormat::Rgba16f; return true;
    case VK_FORMAT_R32G32B32A32_SFLOAT: *out = ColorFormat::Rgba32f; return true;
    case VK_FORMAT_R8G8B8A8_UNORM: *out = ColorFormat::Rgba8; return true;
    default: return false;
    }
}

bool cloud_format_index(uint32_t format, CloudFormat* out) {
    switch (format) {
    case VK_FORMAT_R16G16B16A16_SFLOAT: *out = CloudFormat::Rgba16f; return true;
    case VK_FORMAT_R32G32B32A32_SFLOAT: *out = CloudFormat::Rgba32f; return true;
    default: return false;
    }
}

bool is_known_layout(uint32_t layout) {
    switch (layout) {
    case VK_IMAGE_LAYOUT_UNDEFINED:
    case VK_IMAGE_LAYOUT_GENERAL:
    case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL:
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL:
    case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL:
    case VK_IMAGE_LAYOUT_PRESENT_SRC_KHR:
    case VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL:
        return true;
    default:
        return false;
    }
}

// Checks one host image description; `name` is "frame.color" or "frame.cloud".
csk_result check_image(const Context& c, const View& v, const csk_vk_image* image, const char* name,
                       bool is_color, uint32_t* format_index) {
    const Logger& log = c.logger;
    if (!has_type(*image, CSK_STRUCTURE_TYPE_VK_IMAGE))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "%s->type is %u, expected CSK_STRUCTURE_TYPE_VK_IMAGE or 0", name, raw_enum(image->type));
    if (image->next)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE, "%s->next must be NULL", name);
    if (!image->image || !image->view)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "%s has a null image or view", name);
    if (image->width != v.width || image->height != v.height)
        return log.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_IMAGE_SIZE_MISMATCH,
                        "%s is %ux%u but the view is %ux%u", name, image->width, image->height, v.width, v.height);
    bool supported;
    if (is_color) {
        ColorFormat f = ColorFormat::Rgba16f;
        supported = color_format_index(raw_enum(image->format), &f) && c.color_format_supported[uint32_t(f)];
        *format_index = uint32_t(f);
    } else {
        CloudFormat f = CloudFormat::Rgba16f;
        supported = cloud_format_index(raw_enum(image->format), &f) && c.cloud_format_supported[uint32_t(f)];
        *format_index = uint32_t(f);
    }
    if (!supported)
        return log.fail(CSK_ERROR_UNSUPPORTED_FORMAT, CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT,
                        is_color ? "%s has VkFormat %u; supported: R16G16B16A16_SFLOAT, R32G32B32A32_SFLOAT, "
                                   "R8G8B8A8_UNORM (with storage support on this device)"
                                 : "%s has VkFormat %u; supported: R16G16B16A16_SFLOAT, R32G32B32A32_SFLOAT",
                        name, raw_enum(image->format));
    if (!(image->usage & VK_IMAGE_USAGE_STORAGE_BIT))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_MISSING_USAGE,
                        "%s->usage lacks VK_IMAGE_USAGE_STORAGE_BIT", name);
    if (!is_known_layout(raw_enum(image->layout_before)))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                        "%s->layout_before (%u) is not a layout cloudsky can take", name, raw_enum(image->layout_before));
    if (!is_known_layout(raw_enum(image->layout_after)) || raw_enum(image->layout_after) == VK_IMAGE_LAYOUT_UNDEFINED)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                        "%s->layout_after (%u) is not a layout cloudsky can leave", name, raw_enum(image->layout_after));
    return CSK_SUCCESS;
}

VkImageMemoryBarrier barrier_into(const csk_vk_image& image) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = image.access_before;
    b.dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    // The pass overwrites every pixel: the previous contents can be discarded.
    b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    b.newLayout = VK_IMAGE_LAYOUT_GENERAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image.image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    return b;
}

VkImageMemoryBarrier barrier_out_of(const csk_vk_image& image) {
    VkImageMemoryBarrier b = barrier_into(image);
    b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    b.dstAccessMask = image.access_after;
    b.oldLayout = VK_IMAGE_LAYOUT_GENERAL;
    b.newLayout = image.layout_after;
    return b;
}

} // namespace

PassTimer::PassTimer(const Context& context, View& view, VkCommandBuffer cmd, uint32_t slot)
    : context_(context), view_(view), cmd_(cmd), slot_(slot), enabled_(view.queries != VK_NULL_HANDLE) {
    TimestampSlot& ts = view_.timestamps[slot_];
    ts.pass_count = 0;
    if (enabled_)
        context_.device.fn.vkCmdResetQueryPool(cmd_, view_.queries, slot_ * 2 * CSK_MAX_PASSES, 2 * CSK_MAX_PASSES);
}

void PassTimer::begin(const char* name) {
    TimestampSlot& ts = view_.timestamps[slot_];
    if (!enabled_ || ts.pass_count >= CSK_MAX_PASSES) return;
    ts.pass_names[ts.pass_count] = name;
    context_.device.fn.vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, view_.queries,
                                           slot_ * 2 * CSK_MAX_PASSES + 2 * ts.pass_count);
}

void PassTimer::end() {
    TimestampSlot& ts = view_.timestamps[slot_];
    if (!enabled_ || ts.pass_count >= CSK_MAX_PASSES) return;
    context_.device.fn.vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, view_.queries,
                                           slot_ * 2 * CSK_MAX_PASSES + 2 * ts.pass_count + 1);
    ts.pass_count += 1;
}

csk_result record_frame(Context& c, VkCommandBuffer cmd, const csk_frame& frame) {
    const Logger& log = c.logger;
    if (!has_type(frame, CSK_STRUCTURE_TYPE_FRAME))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "frame->type is %u, expected CSK_STRUCTURE_TYPE_FRAME or 0", raw_enum(frame.type));
    if (frame.next)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE, "frame->next must be NULL");
    if (!frame.view) return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "frame->view is NULL");
    View& v = *reinterpret_cast<View*>(frame.view);
    if (v.context != &c)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_VIEW_OF_OTHER_CONTEXT,
                        "frame->view was created from another context");
    if (!frame.color) return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "frame->color is NULL");
    if (v.has_rendered && frame.frame_index <= v.last_frame_index)
        return log.fail(CSK_ERROR_INVALID_STATE, CSK_LOG_ID_FRAME_INDEX_NOT_INCREASING,
                        "frame->frame_index %llu does not follow %llu: it must increase for each view",
                        static_cast<unsigned long long>(frame.frame_index),
                        static_cast<unsigned long long>(v.last_frame_index));
    uint32_t color_format = 0, cloud_format = 0;
    csk_result r = check_image(c, v, frame.color, "frame->color", true, &color_format);
    if (r != CSK_SUCCESS) return r;
    if (frame.cloud) {
        r = check_image(c, v, frame.cloud, "frame->cloud", false, &cloud_format);
        if (r != CSK_SUCCESS) return r;
        if (frame.cloud->image == frame.color->image)
            return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                            "frame->cloud and frame->color must be different images");
    }

    FrameSetup setup;
    Problem problem;
    r = setup_frame(frame, c.settings, v.width, v.height, &setup, &problem);
    if (r != CSK_SUCCESS) return log.fail(r, problem.id, "%s", problem.message);
    if (frame.cloud) {
        setup.flags |= CSK_FLAG_CLOUD_OUTPUT;
        if (c.settings.debug_output == CSK_DEBUG_OUTPUT_FETCH_COUNTS) setup.flags |= CSK_FLAG_FETCH_COUNTS;
    }

    VkPipeline pipeline = VK_NULL_HANDLE;
    r = get_cloud_pipeline(c, ColorFormat(color_format), CloudFormat(cloud_format), setup.flags, &pipeline);
    if (r != CSK_SUCCESS) return r;

    // Every check passed: record.
    const vk::Functions& fn = c.device.fn;
    const uint32_t slot = uint32_t(frame.frame_index % c.frames_in_flight);
    PassTimer timer(c, v, cmd, slot);
    if (!c.generated || c.generated_seed != c.settings.seed) record_generation(c, cmd, timer);

    // The slot's uniforms and descriptors: the host has waited for the frame that used
    // this slot last (frame_index - frames_in_flight), so they are free to overwrite.
    std::memcpy(static_cast<char*>(v.uniforms.mapped) + slot * v.uniform_stride, &setup.uniforms,
                sizeof setup.uniforms);
    VkDescriptorBufferInfo uniforms{v.uniforms.buffer, 0, sizeof(gpu::FrameUniforms)};
    VkDescriptorImageInfo sampled[3] = {
        {c.sampler, c.base_noise.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {c.sampler, c.detail_noise.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {c.sampler, c.weather.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
    };
    VkDescriptorImageInfo color_info{VK_NULL_HANDLE, frame.color->view, VK_IMAGE_LAYOUT_GENERAL};
    VkDescriptorImageInfo cloud_info{VK_NULL_HANDLE, frame.cloud ? frame.cloud->view : c.unused_cloud_target.view,
                                     VK_IMAGE_LAYOUT_GENERAL};
    VkWriteDescriptorSet writes[6];
    for (uint32_t i = 0; i < 6; ++i) {
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = v.sets[slot];
        writes[i].dstBinding = i;
        writes[i].descriptorCount = 1;
    }
    writes[0].descriptorType = c.frame_params_descriptor_type();
    writes[0].pBufferInfo = &uniforms;
    for (uint32_t i = 0; i < 3; ++i) {
        writes[1 + i].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        writes[1 + i].pImageInfo = &sampled[i];
    }
    writes[4].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    writes[4].pImageInfo = &color_info;
    writes[5].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    writes[5].pImageInfo = &cloud_info;
    fn.vkUpdateDescriptorSets(c.device.device, 6, writes, 0, nullptr);

    // One barrier in: the host's images (and, once, the unused cloud target) to GENERAL.
    VkImageMemoryBarrier in[2];
    uint32_t in_count = 0;
    VkPipelineStageFlags src_stages = 0;
    in[in_count++] = barrier_into(*frame.color);
    src_stages |= frame.color->stage_before;
    if (frame.cloud) {
        in[in_count++] = barrier_into(*frame.cloud);
        src_stages |= frame.cloud->stage_before;
    } else if (!c.unused_target_ready) {
        VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
        b.dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        b.newLayout = VK_IMAGE_LAYOUT_GENERAL;
        b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.image = c.unused_cloud_target.image;
        b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        in[in_count++] = b;
        c.unused_target_ready = true;
    }
    if (!src_stages) src_stages = VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT;
    fn.vkCmdPipelineBarrier(cmd, src_stages, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0, nullptr,
                            in_count, in);

    timer.begin("clouds");
    const uint32_t dynamic_offset = uint32_t(slot * v.uniform_stride);
    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, c.cloud_pipeline_layout, 0, 1, &v.sets[slot],
                               1, &dynamic_offset);
    fn.vkCmdDispatch(cmd, (v.width + CSK_IMAGE_GROUP - 1) / CSK_IMAGE_GROUP,
                     (v.height + CSK_IMAGE_GROUP - 1) / CSK_IMAGE_GROUP, 1);
    timer.end();

    // One barrier out: the host's images to the state it asked for.
    VkImageMemoryBarrier out[2];
    uint32_t out_count = 0;
    VkPipelineStageFlags dst_stages = frame.color->stage_after;
    out[out_count++] = barrier_out_of(*frame.color);
    if (frame.cloud) {
        out[out_count++] = barrier_out_of(*frame.cloud);
        dst_stages |= frame.cloud->stage_after;
    }
    if (!dst_stages) dst_stages = VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT;
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, dst_stages, 0, 0, nullptr, 0, nullptr,
                            out_count, out);

    TimestampSlot& ts = v.timestamps[slot];
    ts.frame_index = frame.frame_index;
    ts.recorded = v.queries != VK_NULL_HANDLE;
    v.has_rendered = true;
    v.last_frame_index = frame.frame_index;
    return CSK_SUCCESS;
}

csk_result read_timings(const View& v, csk_timings* out) {
    const Context& c = *v.context;
    if (!v.queries) return CSK_NOT_READY;
    // Newest recorded slot first.
    bool tried[kMaxFramesInFlight] = {};
    for (uint32_t attempt = 0; attempt < c.frames_in_flight; ++attempt) {
        int best = -1;
        for (uint32_t s = 0; s < c.frames_in_flight; ++s) {
            if (!v.timestamps[s].recorded || tried[s]) continue;
            if (best < 0 || v.timestamps[s].frame_index > v.timestamps[best].frame_index) best = int(s);
        }
        if (best < 0) break;
        tried[best] = true;
        const TimestampSlot& ts = v.timestamps[best];
        if (ts.pass_count == 0) continue;
        uint64_t values[2 * CSK_MAX_PASSES][2] = {}; // (timestamp, availability) pairs
        VkResult r = c.device.fn.vkGetQueryPoolResults(
            c.device.device, v.queries, uint32_t(best) * 2 * CSK_MAX_PASSES, 2 * ts.pass_count, sizeof values,
            values, 2 * sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
        if (r != VK_SUCCESS && r != VK_NOT_READY) continue;
        bool available = true;
        for (uint32_t q = 0; q < 2 * ts.pass_count; ++q) available = available && values[q][1] != 0;
        if (!available) continue;

        const uint64_t mask = c.device.timestamp_valid_bits >= 64 ? ~0ull
                                                                  : ((1ull << c.device.timestamp_valid_bits) - 1);
        const double ms_per_tick = double(c.device.properties.limits.timestampPeriod) * 1e-6;
        out->frame_index = ts.frame_index;
        out->pass_count = ts.pass_count;
        for (uint32_t p = 0; p < ts.pass_count; ++p) {
            out->passes[p].name = ts.pass_names[p];
            out->passes[p].gpu_ms = double((values[2 * p + 1][0] - values[2 * p][0]) & mask) * ms_per_tick;
        }
        for (uint32_t p = ts.pass_count; p < CSK_MAX_PASSES; ++p) out->passes[p] = csk_pass_timing{nullptr, 0.0};
        out->total_gpu_ms = double((values[2 * ts.pass_count - 1][0] - values[0][0]) & mask) * ms_per_tick;
        return CSK_SUCCESS;
    }
    return CSK_NOT_READY;
}

} // namespace csk
