/*
 * cloudsky: the Vulkan parts of the API.
 *
 * The host owns the instance, device, queues and command buffers. cloudsky loads its
 * Vulkan entry points from the host's vkGetInstanceProcAddr / vkGetDeviceProcAddr (it
 * links no loader), records its passes into the host's command buffer, and never
 * submits, waits or presents.
 *
 * Requirements on the host's device: Vulkan 1.1 or later, a queue family with compute,
 * and the formats R8G8B8A8_UNORM (storage, sampled, linear filter) and
 * R16G16B16A16_SFLOAT (storage). No extension and no optional feature is needed.
 */
#ifndef CLOUDSKY_VULKAN_H
#define CLOUDSKY_VULKAN_H

#include "cloudsky.h"
#include <vulkan/vulkan_core.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct csk_vk_context_create_info {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_CONTEXT_CREATE_INFO or 0 */
    const void* next;        /* NULL */
    /* CSK_HEADER_VERSION. A major version other than the library's is refused. */
    uint32_t header_version;
    VkInstance instance;
    VkPhysicalDevice physical_device;
    VkDevice device;
    /* The family of the queue(s) the host submits cloudsky's command buffers to. It must
     * support compute. All of a context's recordings must go to queues of this family. */
    uint32_t queue_family_index;
    PFN_vkGetInstanceProcAddr get_instance_proc_addr; /* required */
    PFN_vkGetDeviceProcAddr get_device_proc_addr;     /* NULL: loaded through the above */
    /* The API version the host created the instance with (VK_API_VERSION_1_1 or later);
     * 0 = VK_API_VERSION_1_1. */
    uint32_t api_version;
    /* Frames the host keeps in flight, 1..8; 0 = 2. Per-frame resources rotate by
     * frame_index % frames_in_flight and are reused without waiting. */
    uint32_t frames_in_flight;
    const VkAllocationCallbacks* vk_allocator; /* optional, passed to every Vulkan call */
    const csk_allocator* allocator;            /* optional, for the library's CPU memory */
    csk_log_fn log;                            /* optional */
    void* log_user_data;
    const csk_settings* settings; /* optional initial settings; NULL = preset defaults */
} csk_vk_context_create_info;

/* Creates the context: pipelines, samplers, noise and weather images (their contents
 * are generated on the GPU by the first csk_vk_cmd_render). Records nothing. */
CSK_API csk_result csk_vk_context_create(const csk_vk_context_create_info* info,
                                         csk_context** out_context);

/*
 * An image the host shares with cloudsky for one call: what it is, the state it is in
 * now, and the state the host wants it left in. cloudsky records one batched barrier
 * from (layout_before, stage_before, access_before) to its own use, and one from its use
 * to (layout_after, stage_after, access_after). layout_before may be
 * VK_IMAGE_LAYOUT_UNDEFINED when the contents may be discarded (outputs are fully
 * overwritten). The image must belong to queue_family_index (no ownership transfer).
 *
 * Output images need VK_IMAGE_USAGE_STORAGE_BIT (declare it in `usage`), one mip level
 * and one array layer in `view`, and one of these formats:
 *   VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8G8B8A8_UNORM.
 */
typedef struct csk_vk_image {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_IMAGE or 0 */
    const void* next;        /* NULL */
    VkImage image;
    VkImageView view; /* a 2D view of the image's first (or only) mip level and layer */
    VkFormat format;
    VkImageUsageFlags usage; /* the usage the image was created with */
    uint32_t width, height;
    VkImageLayout layout_before;
    VkPipelineStageFlags stage_before;
    VkAccessFlags access_before;
    VkImageLayout layout_after; /* not UNDEFINED or PREINITIALIZED */
    VkPipelineStageFlags stage_after;
    VkAccessFlags access_after;
} csk_vk_image;

/*
 * Records one frame of `frame->view` into `command_buffer`, which must be in the
 * recording state, outside a render pass, on a queue of the context's family.
 * It records, as needed: noise and weather generation (first frame and after a seed
 * change), the cloud march with sky and composite into frame->color, and timestamps.
 *
 * Never submits, waits or presents. After the call, the bound compute pipeline,
 * descriptor sets and push constants of `command_buffer` are undefined; nothing else
 * of the host's command buffer state is touched.
 *
 * Command buffers recorded for one context must be submitted in the order they were
 * recorded (the first one carries the noise generation the others read).
 * On any error, nothing is recorded.
 */
CSK_API csk_result csk_vk_cmd_render(csk_context* context, VkCommandBuffer command_buffer,
                                     const csk_frame* frame);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CLOUDSKY_VULKAN_H */
