// The contract for images the host shares with a call: what it declared (format, usage,
// size, the state before and after) is checked against what the frame needs and against
// the rules Vulkan's validation layer would apply to our barriers, so that a host mistake
// is refused with a message here rather than reported inside cloudsky's commands.
#pragma once

#include "passes/cloud_pass.h"

#include <cloudsky/cloudsky_vulkan.h>

namespace csk {

struct HostImageCheck {
    const char* name;        // "frame->color", for messages
    uint32_t width, height;  // the view's size
};

// Checks an output image (written by a compute pass, every pixel overwritten).
csk_result check_output_image(const vk::Device& d, const Logger& log, const csk_vk_image& image,
                              const HostImageCheck& expected, const CloudPass& clouds, OutputFormat* format);

// Checks the depth image of a scene (csk_vk_scene: read, never written).
csk_result check_depth_image(const vk::Device& d, const Logger& log, const csk_vk_image& image,
                             const HostImageCheck& expected, const CloudPass& clouds);

// Checks an image that cloudsky copies from (a csk_vk_weather_image_update's source): the
// description, TRANSFER_SRC usage, layouts (before: not UNDEFINED), stages and access
// flags. The format and size are the caller's to check.
csk_result check_transfer_source(const vk::Device& d, const Logger& log, const csk_vk_image& image, const char* name);

// The barrier from the host's state into GENERAL for compute writes (contents discarded,
// or with `keep_contents` read and written: the host's scene in frame->color), and from
// there into the state the host asked for.
VkImageMemoryBarrier barrier_into_compute_write(const csk_vk_image& image, bool keep_contents = false);
VkImageMemoryBarrier barrier_out_of_compute_write(const csk_vk_image& image);

// The depth image's barriers into SHADER_READ_ONLY_OPTIMAL for compute reads, and
// back into the host's layout_after.
VkImageMemoryBarrier barrier_into_depth_read(const csk_vk_image& depth);
VkImageMemoryBarrier barrier_out_of_depth_read(const csk_vk_image& depth);

} // namespace csk
