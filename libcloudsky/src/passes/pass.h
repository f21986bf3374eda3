// What every pass is given, and the shape every pass has.
//
// A pass is one class in this folder that owns everything of one step of the frame: its
// pipelines, images, descriptor sets, per-view state, recording and timing name. It knows
// the device, the Vulkan plumbing (vk/) and the shader interface, never the Context: the
// context holds the passes and render.cpp calls them in order with the barriers between
// them. The shape, by convention rather than a virtual interface:
//
//   csk_result create(const PassEnvironment&);              shared resources
//   void destroy(const PassEnvironment&);                     the GPU no longer uses them
//   csk_result create_view(const PassEnvironment&, ViewState*) / destroy_view(...)
//   void record(...);                                         into the host's command buffer
//   static constexpr const char* kTimingName;                 its entry in csk_timings
#pragma once

#include "../core/host_memory.h"
#include "../vk/timeline.h"
#include "../vk/vk_device.h"
#include "csk_shader_interface.h"

namespace csk {

constexpr uint32_t kMaxFramesInFlight = 8;

struct PassEnvironment {
    const vk::Device& device;
    VkPipelineCache pipeline_cache;
    HostMemory& host;
    uint32_t frames_in_flight;
    // The frame parameters live in a uniform buffer on GPUs and in a storage buffer on CPU
    // implementations (see csk_shader_interface.h for why).
    bool frame_params_in_storage_buffer;

    VkDescriptorType frame_params_type() const {
        return frame_params_in_storage_buffer ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER_DYNAMIC
                                              : VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER_DYNAMIC;
    }
};

// A pass's descriptor set layout of `bindings` and its pipeline layout (one set, and
// `push_constant_bytes` of compute push constants: none by default).
csk_result create_pass_layouts(const PassEnvironment& env, const VkDescriptorSetLayoutBinding* bindings,
                               uint32_t binding_count, const char* what, VkDescriptorSetLayout* set_layout,
                               VkPipelineLayout* layout, uint32_t push_constant_bytes = 0);

// A view's descriptor sets of a pass: one per frame in flight, of `layout` (the frame
// parameters, then `samplers` combined image samplers and `storage_images` storage images),
// from a pool of their own.
csk_result create_frame_sets(const PassEnvironment& env, VkDescriptorSetLayout layout, uint32_t samplers,
                             uint32_t storage_images, const char* what, VkDescriptorPool* pool,
                             VkDescriptorSet* sets);

// A barrier of one whole colour image (one mip level, one layer).
inline VkImageMemoryBarrier image_barrier(VkImage image, VkAccessFlags src_access, VkAccessFlags dst_access,
                                          VkImageLayout old_layout, VkImageLayout new_layout) {
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.oldLayout = old_layout;
    b.newLayout = new_layout;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    return b;
}

// An image a compute pass rewrites whole, into GENERAL: its old contents are discarded
// (UNDEFINED), and the layout transition, which writes too, waits for earlier compute writes
// of it, also those earlier in the same command buffer (a prepare then a frame, two frames).
inline VkImageMemoryBarrier barrier_to_rewrite(VkImage image) {
    return image_barrier(image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_IMAGE_LAYOUT_GENERAL);
}

} // namespace csk
