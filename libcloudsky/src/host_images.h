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

// The barrier from the host's state into GENERAL for compute writes (contents discarded),
// and from there into the state the host asked for.
VkImageMemoryBarrier barrier_into_compute_write(const csk_vk_image& image);
VkImageMemoryBarrier barrier_out_of_compute_write(const csk_vk_image& image);

} // namespace csk
