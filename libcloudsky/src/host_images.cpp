#include "host_images.h"

#include "core/raw_enum.h"
#include "struct_chain.h"

namespace csk {
namespace {

constexpr VkPipelineStageFlags kShaderStages =
    VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_TESSELLATION_CONTROL_SHADER_BIT |
    VK_PIPELINE_STAGE_TESSELLATION_EVALUATION_SHADER_BIT | VK_PIPELINE_STAGE_GEOMETRY_SHADER_BIT |
    VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
constexpr VkPipelineStageFlags kGraphicsStages =
    VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT |
    VK_PIPELINE_STAGE_TESSELLATION_CONTROL_SHADER_BIT | VK_PIPELINE_STAGE_TESSELLATION_EVALUATION_SHADER_BIT |
    VK_PIPELINE_STAGE_GEOMETRY_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
    VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT |
    VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;

// The stages at which each (Vulkan 1.0) access type can happen. Access bits of extensions
// are not checked.
struct AccessStages {
    VkAccessFlags access;
    VkPipelineStageFlags stages;
    const char* name;
};
const AccessStages kAccessStages[] = {
    {VK_ACCESS_INDIRECT_COMMAND_READ_BIT, VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, "INDIRECT_COMMAND_READ"},
    {VK_ACCESS_INDEX_READ_BIT, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, "INDEX_READ"},
    {VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, "VERTEX_ATTRIBUTE_READ"},
    {VK_ACCESS_UNIFORM_READ_BIT, kShaderStages, "UNIFORM_READ"},
    {VK_ACCESS_INPUT_ATTACHMENT_READ_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, "INPUT_ATTACHMENT_READ"},
    {VK_ACCESS_SHADER_READ_BIT, kShaderStages, "SHADER_READ"},
    {VK_ACCESS_SHADER_WRITE_BIT, kShaderStages, "SHADER_WRITE"},
    {VK_ACCESS_COLOR_ATTACHMENT_READ_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, "COLOR_ATTACHMENT_READ"},
    {VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, "COLOR_ATTACHMENT_WRITE"},
    {VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT,
     VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
     "DEPTH_STENCIL_ATTACHMENT_READ"},
    {VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
     VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
     "DEPTH_STENCIL_ATTACHMENT_WRITE"},
    {VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, "TRANSFER_READ"},
    {VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, "TRANSFER_WRITE"},
    {VK_ACCESS_HOST_READ_BIT, VK_PIPELINE_STAGE_HOST_BIT, "HOST_READ"},
    {VK_ACCESS_HOST_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT, "HOST_WRITE"},
};

VkPipelineStageFlags expand_stages(VkPipelineStageFlags stages) {
    if (stages & VK_PIPELINE_STAGE_ALL_COMMANDS_BIT) return ~VkPipelineStageFlags(0);
    if (stages & VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT) stages |= kGraphicsStages;
    return stages;
}

// The usage a layout needs, and the message ID of its absence.
struct LayoutNeed {
    VkImageUsageFlags usage; // any of these; 0: none
    csk_log_id id;
    const char* usage_names;
};

bool layout_need(uint32_t layout, LayoutNeed* need) {
    switch (layout) {
    case VK_IMAGE_LAYOUT_UNDEFINED:
    case VK_IMAGE_LAYOUT_GENERAL:
    case VK_IMAGE_LAYOUT_PRESENT_SRC_KHR: *need = {0, CSK_LOG_ID_NONE, ""}; return true;
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL:
        *need = {VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT, CSK_LOG_ID_LAYOUT_NEEDS_SAMPLED_USAGE,
                 "VK_IMAGE_USAGE_SAMPLED_BIT or VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT"};
        return true;
    case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL:
    case VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL:
        *need = {VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, CSK_LOG_ID_LAYOUT_NEEDS_COLOR_ATTACHMENT_USAGE,
                 "VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT"};
        return true;
    case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL:
        *need = {VK_IMAGE_USAGE_TRANSFER_SRC_BIT, CSK_LOG_ID_LAYOUT_NEEDS_TRANSFER_SRC_USAGE,
                 "VK_IMAGE_USAGE_TRANSFER_SRC_BIT"};
        return true;
    case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL:
        *need = {VK_IMAGE_USAGE_TRANSFER_DST_BIT, CSK_LOG_ID_LAYOUT_NEEDS_TRANSFER_DST_USAGE,
                 "VK_IMAGE_USAGE_TRANSFER_DST_BIT"};
        return true;
    default: return false;
    }
}

csk_result check_layout(const vk::Device& d, const Logger& log, const csk_vk_image& image, const char* name,
                        const char* field, uint32_t layout) {
    LayoutNeed need;
    if (!layout_need(layout, &need))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                        "%s->%s (%u) is not a layout cloudsky can take or leave a colour image in", name, field,
                        layout);
    if ((layout == VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL || layout == VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL) &&
        VK_API_VERSION_MINOR(d.api_version) < 3 && VK_API_VERSION_MAJOR(d.api_version) == 1)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_LAYOUT_NEEDS_SYNCHRONIZATION2,
                        "%s->%s is VK_IMAGE_LAYOUT_%s_OPTIMAL, which needs Vulkan 1.3 (synchronization2); the "
                        "context was created with api_version %u.%u",
                        name, field, layout == VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL ? "READ_ONLY" : "ATTACHMENT",
                        VK_API_VERSION_MAJOR(d.api_version), VK_API_VERSION_MINOR(d.api_version));
    if (need.usage && !(image.usage & need.usage))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, need.id, "%s->%s (%u) needs %s in %s->usage (0x%x)", name, field,
                        layout, need.usage_names, name, unsigned(image.usage));
    return CSK_SUCCESS;
}

csk_result check_stage_access(const vk::Device& d, const Logger& log, const char* name, const char* which,
                              VkPipelineStageFlags stages, VkAccessFlags access) {
    if (!(d.queue_flags & VK_QUEUE_GRAPHICS_BIT) &&
        (stages & (kGraphicsStages | VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT)))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_STAGE_NOT_ON_QUEUE,
                        "%s->stage_%s (0x%x) names graphics stages, but the context's queue family has no graphics",
                        name, which, unsigned(stages));
    const VkPipelineStageFlags supported = expand_stages(stages);
    for (const AccessStages& a : kAccessStages) {
        if ((access & a.access) && !(supported & a.stages))
            return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_ACCESS_NOT_IN_STAGE,
                            "%s->access_%s has VK_ACCESS_%s_BIT, which no stage in stage_%s (0x%x) performs", name,
                            which, a.name, which, unsigned(stages));
    }
    if (access && !stages)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_ACCESS_NOT_IN_STAGE,
                        "%s->access_%s (0x%x) is not 0, but stage_%s is 0", name, which, unsigned(access), which);
    return CSK_SUCCESS;
}

// A colour image's states before and after the call: layouts its usage allows (never left
// UNDEFINED), access flags its stages perform, stages of the queue family.
csk_result check_states(const vk::Device& d, const Logger& log, const csk_vk_image& image, const char* name) {
    csk_result r = check_layout(d, log, image, name, "layout_before", raw_enum(image.layout_before));
    if (r != CSK_SUCCESS) return r;
    if (raw_enum(image.layout_after) == VK_IMAGE_LAYOUT_UNDEFINED)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                        "%s->layout_after is VK_IMAGE_LAYOUT_UNDEFINED: an image cannot be left in it", name);
    r = check_layout(d, log, image, name, "layout_after", raw_enum(image.layout_after));
    if (r == CSK_SUCCESS) r = check_stage_access(d, log, name, "before", image.stage_before, image.access_before);
    if (r == CSK_SUCCESS) r = check_stage_access(d, log, name, "after", image.stage_after, image.access_after);
    return r;
}

// The layouts a depth image may come in and leave in, and the usage each needs.
bool depth_layout_need(uint32_t layout, LayoutNeed* need) {
    switch (layout) {
    case VK_IMAGE_LAYOUT_GENERAL:
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL: *need = {0, CSK_LOG_ID_NONE, ""}; return true;
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL:
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL:
        *need = {VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, CSK_LOG_ID_IMAGE_MISSING_USAGE,
                 "VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT"};
        return true;
    case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL:
    case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL: return layout_need(layout, need);
    default: return false;
    }
}

VkImageMemoryBarrier depth_barrier(const csk_vk_image& depth, VkAccessFlags src_access, VkAccessFlags dst_access,
                                   VkImageLayout old_layout, VkImageLayout new_layout) {
    VkImageMemoryBarrier b = image_barrier(depth.image, src_access, dst_access, old_layout, new_layout);
    b.subresourceRange.aspectMask =
        VK_IMAGE_ASPECT_DEPTH_BIT | (depth_format_has_stencil(depth.format) ? VkImageAspectFlags(VK_IMAGE_ASPECT_STENCIL_BIT) : 0u);
    return b;
}

// What every shared image must be, whatever its role: a csk_vk_image (no chain) with both
// handles, of the view's size.
csk_result check_description(const Logger& log, const csk_vk_image& image, const HostImageCheck& expected) {
    const char* name = expected.name;
    if (!has_type(image, CSK_STRUCTURE_TYPE_VK_IMAGE))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "%s->type is %u, expected CSK_STRUCTURE_TYPE_VK_IMAGE or 0", name, raw_enum(image.type));
    csk_result r = check_chain(log, image.next, name, "csk_vk_image");
    if (r != CSK_SUCCESS) return r;
    if (!image.image || !image.view)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "%s has a null image or view", name);
    if (image.width != expected.width || image.height != expected.height)
        return log.fail(CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_IMAGE_SIZE_MISMATCH, "%s is %ux%u but the view is %ux%u",
                        name, image.width, image.height, expected.width, expected.height);
    return CSK_SUCCESS;
}

} // namespace

csk_result check_depth_image(const vk::Device& d, const Logger& log, const csk_vk_image& image,
                             const HostImageCheck& expected, const CloudPass& clouds) {
    const char* name = expected.name;
    csk_result r = check_description(log, image, expected);
    if (r != CSK_SUCCESS) return r;
    if (!clouds.supports_depth(raw_enum(image.format)))
        return log.fail(CSK_ERROR_UNSUPPORTED_FORMAT, CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT,
                        "%s has VkFormat %u; supported: D16_UNORM, D32_SFLOAT, X8_D24_UNORM_PACK32, "
                        "D24_UNORM_S8_UINT, D32_SFLOAT_S8_UINT (each where the device can sample it)",
                        name, raw_enum(image.format));
    if (!(image.usage & VK_IMAGE_USAGE_SAMPLED_BIT))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_MISSING_USAGE,
                        "%s->usage lacks VK_IMAGE_USAGE_SAMPLED_BIT (cloudsky samples the depth)", name);
    const struct {
        const char* field;
        uint32_t layout;
    } layouts[2] = {{"layout_before", raw_enum(image.layout_before)}, {"layout_after", raw_enum(image.layout_after)}};
    for (const auto& l : layouts) {
        LayoutNeed need;
        if (l.layout == VK_IMAGE_LAYOUT_UNDEFINED)
            return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                            "%s->%s is VK_IMAGE_LAYOUT_UNDEFINED: the depth must hold the host's scene", name,
                            l.field);
        if (!depth_layout_need(l.layout, &need))
            return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                            "%s->%s (%u) is not a layout cloudsky can take or leave a depth image in "
                            "(GENERAL, DEPTH_STENCIL_ATTACHMENT_OPTIMAL, DEPTH_STENCIL_READ_ONLY_OPTIMAL, "
                            "SHADER_READ_ONLY_OPTIMAL, TRANSFER_SRC_OPTIMAL, TRANSFER_DST_OPTIMAL)",
                            name, l.field, l.layout);
        if (need.usage && !(image.usage & need.usage))
            return log.fail(CSK_ERROR_INVALID_ARGUMENT, need.id, "%s->%s (%u) needs %s in %s->usage (0x%x)", name,
                            l.field, l.layout, need.usage_names, name, unsigned(image.usage));
    }
    r = check_stage_access(d, log, name, "before", image.stage_before, image.access_before);
    if (r == CSK_SUCCESS) r = check_stage_access(d, log, name, "after", image.stage_after, image.access_after);
    return r;
}

VkImageMemoryBarrier barrier_into_depth_read(const csk_vk_image& depth) {
    // SHADER_READ_ONLY_OPTIMAL needs only the SAMPLED usage the check required;
    // DEPTH_STENCIL_READ_ONLY_OPTIMAL would need DEPTH_STENCIL_ATTACHMENT too.
    return depth_barrier(depth, depth.access_before, VK_ACCESS_SHADER_READ_BIT, depth.layout_before,
                         VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
}

VkImageMemoryBarrier barrier_out_of_depth_read(const csk_vk_image& depth) {
    // Reads need no availability: the host's later accesses only wait for them (stage_after).
    return depth_barrier(depth, 0, depth.access_after, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, depth.layout_after);
}

csk_result check_output_image(const vk::Device& d, const Logger& log, const csk_vk_image& image,
                              const HostImageCheck& expected, const CloudPass& clouds, OutputFormat* format) {
    const char* name = expected.name;
    csk_result r = check_description(log, image, expected);
    if (r != CSK_SUCCESS) return r;
    if (!output_format_from_vk(raw_enum(image.format), format) || !clouds.supports(*format))
        return log.fail(CSK_ERROR_UNSUPPORTED_FORMAT, CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT,
                        "%s has VkFormat %u; supported: R16G16B16A16_SFLOAT, R32G32B32A32_SFLOAT, R8G8B8A8_UNORM "
                        "(each where the device supports it as a storage image)",
                        name, raw_enum(image.format));
    if (!(image.usage & VK_IMAGE_USAGE_STORAGE_BIT))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_MISSING_USAGE,
                        "%s->usage lacks VK_IMAGE_USAGE_STORAGE_BIT", name);
    return check_states(d, log, image, name);
}

csk_result check_transfer_source(const vk::Device& d, const Logger& log, const csk_vk_image& image, const char* name) {
    if (!has_type(image, CSK_STRUCTURE_TYPE_VK_IMAGE))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "%s->type is %u, expected CSK_STRUCTURE_TYPE_VK_IMAGE or 0", name, raw_enum(image.type));
    csk_result r = check_chain(log, image.next, name, "csk_vk_image");
    if (r != CSK_SUCCESS) return r;
    if (!image.image) return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "%s has a null image", name);
    if (!(image.usage & VK_IMAGE_USAGE_TRANSFER_SRC_BIT))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_MISSING_USAGE,
                        "%s->usage lacks VK_IMAGE_USAGE_TRANSFER_SRC_BIT (cloudsky copies from it)", name);
    if (raw_enum(image.layout_before) == VK_IMAGE_LAYOUT_UNDEFINED)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                        "%s->layout_before is VK_IMAGE_LAYOUT_UNDEFINED: cloudsky reads its contents", name);
    return check_states(d, log, image, name);
}

VkImageMemoryBarrier barrier_into_compute_write(const csk_vk_image& image, bool keep_contents) {
    // Without contents to keep every pixel is overwritten: the old contents are discarded
    // (old layout UNDEFINED), but the barrier still waits for the host's last use
    // (stage_before, access_before).
    if (keep_contents)
        return image_barrier(image.image, image.access_before, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT,
                             image.layout_before, VK_IMAGE_LAYOUT_GENERAL);
    return image_barrier(image.image, image.access_before, VK_ACCESS_SHADER_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_IMAGE_LAYOUT_GENERAL);
}

VkImageMemoryBarrier barrier_out_of_compute_write(const csk_vk_image& image) {
    return image_barrier(image.image, VK_ACCESS_SHADER_WRITE_BIT, image.access_after, VK_IMAGE_LAYOUT_GENERAL,
                         image.layout_after);
}

} // namespace csk
