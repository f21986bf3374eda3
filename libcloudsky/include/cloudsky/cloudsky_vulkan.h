/*
 * cloudsky: the Vulkan parts of the API.
 *
 * The host owns the instance, device, queues and command buffers. cloudsky loads its
 * Vulkan entry points from the host's vkGetInstanceProcAddr / vkGetDeviceProcAddr (it
 * links no loader), records its passes into the host's command buffer, and never
 * submits, waits or presents.
 *
 * Requirements on the host's device: Vulkan 1.1 or later, a queue family with compute,
 * and the formats R8G8B8A8_UNORM (storage, sampled, linear filter), R8G8B8A8_UINT
 * (storage) and R16G16B16A16_SFLOAT (storage). No extension and no optional feature.
 *
 * Queues: submit every command buffer cloudsky recorded into for one context to one queue
 * of the context's family, or order submissions to several queues with semaphores as if
 * they were one queue: frames read what earlier recordings generated.
 */
#ifndef CLOUDSKY_VULKAN_H
#define CLOUDSKY_VULKAN_H

#include "cloudsky.h"
#include <vulkan/vulkan_core.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Device memory through the host (optional). Engines that account for or pool GPU memory
 * (VMA and the like) give cloudsky these callbacks; without them cloudsky calls
 * vkAllocateMemory once per resource (14 for a context and one view, 6 more for the view's
 * temporal images). Either way every allocation is counted in csk_get_memory_usage.
 */
typedef struct csk_vk_memory_request {
    VkDeviceSize size;                /* bytes */
    VkDeviceSize alignment;           /* the returned offset must be a multiple of it */
    /* cloudsky's choice: the first memory type of memory_type_bits with `properties`. Since
     * 0.4.1 the host may allocate from any type in memory_type_bits that has `properties`. */
    uint32_t memory_type_index;
    VkMemoryPropertyFlags properties; /* what cloudsky needs of it: DEVICE_LOCAL, or
                                       * HOST_VISIBLE | HOST_COHERENT (then `mapped` is required) */
    const char* purpose;              /* "base noise", "view frame parameters"...: static string */
    /* 0.4.1 (appended: the host only reads this struct, so 0.4.0 hosts are unaffected), what a
     * pooling allocator such as VMA takes: */
    uint32_t memory_type_bits; /* VkMemoryRequirements::memoryTypeBits of the resource */
    /* Wanted besides `properties`, never required: DEVICE_LOCAL for the host-visible rings
     * (written by the CPU, read once by the GPU: resizable-BAR memory where there is some). */
    VkMemoryPropertyFlags preferred_properties;
    /* 1: an optimal-tiling image (mind bufferImageGranularity next to buffers); 0: a buffer. */
    uint32_t resource_is_image;
    /* 1: a resource of 4 MiB or more (noise volumes, weather maps, full-size history) that
     * gains from a block of its own (VK_KHR_dedicated_allocation's hint); 0: sub-allocate. */
    uint32_t prefers_dedicated;
    /* VK_EXT_memory_priority's priority, 0..1: 1 for images every frame samples, 0.5 for
     * buffers. */
    float priority;
} csk_vk_memory_request;

typedef struct csk_vk_memory_allocation {
    VkDeviceMemory memory; /* the block; cloudsky binds its resource at `offset` */
    VkDeviceSize offset;
    /* For host-visible requests: the mapped address of byte `offset`, valid until free.
     * cloudsky never maps or unmaps memory the host gave it. NULL otherwise. */
    void* mapped;
    void* host_data; /* the host's own handle (a VmaAllocation...), handed back to free */
} csk_vk_memory_allocation;

typedef struct csk_vk_memory_callbacks {
    void* user_data;
    /* Returns VK_SUCCESS and fills `out`, or an error (VK_ERROR_OUT_OF_DEVICE_MEMORY...),
     * which fails the cloudsky call that needed the memory. Called from the thread of that
     * call, possibly from several threads at once: csk_vk_context_create, csk_view_create and
     * csk_view_resize (a view's temporal images, when the settings use a temporal pattern),
     * and csk_vk_cmd_render only for a view whose settings switched to a temporal pattern
     * after its creation or last resize (its temporal images, once). A VK_SUCCESS with a null
     * `memory`, a misaligned offset or no `mapped` pointer for host-visible memory is refused
     * (CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_HOST_MEMORY_CALLBACK) and freed at once. */
    VkResult (*allocate)(void* user_data, const csk_vk_memory_request* request,
                         csk_vk_memory_allocation* out);
    /* Called once per successful allocate, after the GPU no longer uses it (when the view or
     * context is destroyed). */
    void (*free)(void* user_data, const csk_vk_memory_allocation* allocation);
} csk_vk_memory_callbacks;

typedef struct csk_vk_context_create_info {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_CONTEXT_CREATE_INFO or 0 */
    const void* next;        /* NULL, or a csk_vk_weather_map_create_info */
    /* CSK_HEADER_VERSION: see "Versions" in cloudsky.h. */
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
     * 0 = VK_API_VERSION_1_1. From 1.3 on, images may use the synchronization2 layouts
     * READ_ONLY_OPTIMAL and ATTACHMENT_OPTIMAL (the host must have enabled the feature). */
    uint32_t api_version;
    /* Frames the host keeps in flight, 1..8; 0 = 2. Per-frame resources rotate by
     * frame_index % frames_in_flight and are reused without waiting. */
    uint32_t frames_in_flight;
    const VkAllocationCallbacks* vk_allocator; /* optional, passed to every Vulkan call */
    const csk_allocator* allocator;            /* optional, for the library's CPU memory */
    csk_log_fn log;                            /* optional */
    void* log_user_data;
    const csk_settings* settings; /* optional initial settings; NULL = preset defaults */
    /* Optional: device memory through the host; copied, the callbacks must stay valid
     * until csk_context_destroy returns. Both functions or neither. */
    const csk_vk_memory_callbacks* memory_callbacks;
} csk_vk_context_create_info;

/*
 * The weather map's resolution and staging, chained to csk_vk_context_create_info.next
 * (type CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO). Without it: 512 texels, and
 * staging_bytes_per_frame = the whole map (1 MiB). The map takes 2 * 4 * size^2 bytes of
 * device memory (the weather and a transition's target), the ring (frames_in_flight + 1) *
 * staging_bytes_per_frame of host-visible memory, allocated by the first csk_update_weather
 * (since 0.4.1: a host that never updates the weather from the CPU holds none).
 */
typedef struct csk_vk_weather_map_create_info {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO (required) */
    const void* next;        /* NULL */
    /* Texels per side: 256, 512, 1024, 2048 or 4096; 0 = 512. Over the default world period
     * (65.5 km) 4096 gives 16 m texels. */
    uint32_t map_size;
    /* The most bytes one csk_update_weather may stage (4 per texel), 4096..256 MiB;
     * 0 = the whole map, at most 16 MiB (so a full 4096^2 update needs 64 MiB here, or
     * several updates of regions). */
    uint64_t staging_bytes_per_frame;
} csk_vk_weather_map_create_info;

/*
 * Weather maps of their own for the volumetric layers (0.5.1), chained to
 * csk_vk_context_create_info.next (type CSK_STRUCTURE_TYPE_VK_LAYER_WEATHER_CREATE_INFO), beside
 * or instead of a csk_vk_weather_map_create_info (each at most once, in any order). The context
 * keeps map_count maps of the same size: layer N reads map N when N <= map_count, else map 1,
 * and csk_update_weather with a csk_weather_layer addresses one (cloudsky.h, the weather map).
 * Without it: one map that every layer reads. Each map adds 2 * 4 * size^2 bytes of device
 * memory (8 MiB for four maps of 512^2 in all).
 */
typedef struct csk_vk_layer_weather_create_info {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_LAYER_WEATHER_CREATE_INFO (required) */
    const void* next;        /* NULL */
    uint32_t map_count;      /* 1..CSK_MAX_CLOUD_LAYERS; 0 = CSK_MAX_CLOUD_LAYERS (a map per layer) */
} csk_vk_layer_weather_create_info;

/* Creates the context: pipelines, samplers, noise and weather images. Records nothing;
 * the images' contents are generated by csk_vk_cmd_prepare or by the first frame.
 * CSK_SUCCESS (CSK_LOG_ID_CONTEXT_CREATED, info; initial settings with some [look] fields set
 * and no light: a warning, CSK_LOG_ID_SETTINGS_LOOK_PARTIAL); CSK_ERROR_INVALID_ARGUMENT
 * (NULL pointers, wrong type, a `next` chain other than one csk_vk_weather_map_create_info
 * and one csk_vk_layer_weather_create_info,
 * the initial settings' wrong type or `next` chain, a queue family that does not exist
 * (CSK_LOG_ID_NO_SUCH_QUEUE_FAMILY), half of an allocator or of memory_callbacks, a memory
 * callback that broke its contract: CSK_LOG_ID_HOST_MEMORY_CALLBACK);
 * CSK_ERROR_INCOMPATIBLE_VERSION: header_version (see cloudsky.h, "Versions");
 * CSK_ERROR_OUT_OF_RANGE: frames_in_flight above 8, the initial settings (as
 * csk_settings_validate), a csk_vk_weather_map_create_info's map_size or
 * staging_bytes_per_frame or a csk_vk_layer_weather_create_info's map_count outside its values; CSK_ERROR_UNSUPPORTED_DEVICE: api_version or the
 * device below Vulkan 1.1, no compute on the family, a missing format feature or memory type
 * (CSK_LOG_ID_DEVICE_MISSING_FEATURE), an entry point that does not load
 * (CSK_LOG_ID_FUNCTION_NOT_LOADED); CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_ERROR_OUT_OF_DEVICE_MEMORY,
 * CSK_ERROR_VULKAN. Everything is logged through info->log (info NULL: nothing). *out_context
 * is NULL on error. */
CSK_API csk_result csk_vk_context_create(const csk_vk_context_create_info* info,
                                         csk_context** out_context);

/*
 * An image the host shares with cloudsky for one call: what it is, the state it is in
 * now, and the state the host wants it left in. cloudsky records one batched barrier
 * from the host's last use to its own, and one from its use to (layout_after,
 * stage_after, access_after).
 *
 * Outputs are fully overwritten, so their old contents are always discarded: the barrier
 * in transitions from VK_IMAGE_LAYOUT_UNDEFINED whatever layout_before says (which is
 * still checked against `usage`). What matters for correctness is stage_before and
 * access_before: the pipeline stages that last used the image and, if that use wrote it,
 * the write's access flags (a read needs its stage only; give access 0).
 *
 * The pattern for an output image used by every frame (several frames in flight): the
 * state you left it in last frame is the state before this frame. E.g. the host samples
 * cloudsky's output in its fragment shader each frame:
 *     layout_after  = SHADER_READ_ONLY_OPTIMAL, stage_after = FRAGMENT_SHADER,
 *     access_after  = SHADER_READ;
 *     stage_before  = FRAGMENT_SHADER, access_before = 0 (the previous frame's reads).
 * layout_before = UNDEFINED with stage_before = TOP_OF_PIPE is right only when nothing
 * can still be using the image: its first use, or after the host waited (fence) for every
 * earlier use, or one image per frame in flight. Otherwise this frame's writes race the
 * previous frame's reads (a write-after-read hazard).
 *
 * Output images need VK_IMAGE_USAGE_STORAGE_BIT (declare it in `usage`), one mip level and
 * one array layer in `view`, and one of VK_FORMAT_R16G16B16A16_SFLOAT,
 * VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8G8B8A8_UNORM (where the device supports it as
 * a storage image). Layouts: UNDEFINED (before only), GENERAL, SHADER_READ_ONLY_OPTIMAL
 * (needs usage SAMPLED or INPUT_ATTACHMENT), COLOR_ATTACHMENT_OPTIMAL (COLOR_ATTACHMENT),
 * TRANSFER_SRC_OPTIMAL (TRANSFER_SRC), TRANSFER_DST_OPTIMAL (TRANSFER_DST),
 * PRESENT_SRC_KHR, and from Vulkan 1.3 READ_ONLY_OPTIMAL / ATTACHMENT_OPTIMAL. Every
 * access flag must be one that a stage of its stage mask performs, and the stages must
 * exist on the context's queue family (no graphics stages on a compute-only family).
 * The image must belong to queue_family_index (no ownership transfer).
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
    VkPipelineStageFlags stage_before; /* 0 = TOP_OF_PIPE (then access_before must be 0) */
    VkAccessFlags access_before;
    VkImageLayout layout_after; /* not UNDEFINED or PREINITIALIZED */
    VkPipelineStageFlags stage_after; /* 0 = BOTTOM_OF_PIPE (then access_after must be 0) */
    VkAccessFlags access_after;
} csk_vk_image;

/*
 * The host's scene, chained to csk_frame.next (type CSK_STRUCTURE_TYPE_VK_SCENE): its depth
 * image, so that the clouds sit around the geometry. The march stops at the scene surface;
 * geometry inside the cloud layer is veiled by the cloud in front of it; rays whose geometry
 * is nearer than the cloud layer cost next to nothing and leave the host's colour exactly
 * as it was; the sky is drawn only where the depth holds no geometry.
 *
 * With `composite` nonzero, frame->color holds the host's rendered scene on entry and is
 * composited in place: its layout_before must not be UNDEFINED, and stage_before /
 * access_before must cover the host's writes of the scene (e.g. COLOR_ATTACHMENT_OUTPUT /
 * COLOR_ATTACHMENT_WRITE). With `composite` 0 (hosts that composite frame->cloud
 * themselves), frame->color is only written: sky and clouds where the depth holds no
 * geometry, the cloud in front of the geometry over black where it does.
 *
 * The depth image: VK_FORMAT_D16_UNORM, VK_FORMAT_D32_SFLOAT, VK_FORMAT_X8_D24_UNORM_PACK32,
 * VK_FORMAT_D24_UNORM_S8_UINT or VK_FORMAT_D32_SFLOAT_S8_UINT, where the device can sample
 * it; the view's size; usage with VK_IMAGE_USAGE_SAMPLED_BIT; `view` a 2D view of the depth
 * aspect alone. Layouts, before and after: DEPTH_STENCIL_ATTACHMENT_OPTIMAL and
 * DEPTH_STENCIL_READ_ONLY_OPTIMAL (both need usage DEPTH_STENCIL_ATTACHMENT),
 * SHADER_READ_ONLY_OPTIMAL, GENERAL, TRANSFER_DST_OPTIMAL (needs TRANSFER_DST) or
 * TRANSFER_SRC_OPTIMAL (TRANSFER_SRC); never UNDEFINED (cloudsky reads it). cloudsky only
 * reads it (in SHADER_READ_ONLY_OPTIMAL) and leaves it in layout_after.
 *
 * The depth is read as the projection of csk_frame.projection_matrix writes it: standard or
 * reversed Z, finite or infinite far plane. The far plane's value (1, or 0 with reversed Z,
 * read from the projection) means "no geometry"; geometry at any other depth is honoured at
 * its distance, up to 16,000 km (farther counts as none). Its aerial perspective (the haze in
 * front of it, csk_settings.aerial_perspective) is the view's aerial volume, which reaches
 * max_distance_m (clamped to 1..400 km): geometry beyond gets the haze of that distance.
 * Errors: as for the output images
 * (CSK_ERROR_UNSUPPORTED_FORMAT, CSK_ERROR_SIZE_MISMATCH, CSK_ERROR_INVALID_ARGUMENT with the
 * CSK_LOG_ID_* of the problem).
 */
typedef struct csk_vk_scene {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_SCENE (required: it identifies the struct) */
    const void* next;        /* NULL */
    const csk_vk_image* depth; /* required */
    uint32_t composite;        /* nonzero: frame->color holds the scene, composited over in place */
} csk_vk_scene;

/*
 * Records the context's pending initialisation into `command_buffer`: the noise volumes
 * and the default weather map of the current seed, and the weather updates staged since
 * the last recording (csk_update_weather). Call it at load time and after a seed change, submit the command buffer
 * before the frames recorded after it (any queue of the family, in the order of the
 * Queues rule above), and frames record no generation. Lavapipe takes 1-3 s for it, an
 * H100 about 0.5 ms. Records nothing when nothing is pending.
 *
 * Hosts that never call it lose nothing: a frame records the same work itself. Until the
 * GPU has executed a recording of the generation (cloudsky reads a completion marker that
 * each recording writes; it never waits), every later recording (frame or prepare)
 * records it again, so a command buffer that is recorded and then dropped unsubmitted
 * (swapchain recreation, device-lost paths) costs time, never garbage. To skip the
 * repeat in frames recorded before the GPU reached the prepare command buffer, call
 * csk_vk_prepare_submitted once it is submitted.
 *
 * Prepare at the top of a frame's own command buffer, then the frame (or several views'
 * frames): give those frames CSK_FRAME_AFTER_PREPARE (cloudsky.h) and the generation is
 * recorded once, by the prepare. Without the flag it is correct and free of hazards too, but
 * those frames record the generation again (lavapipe: 1-3 s more in that one command buffer;
 * a GPU about 0.5 ms): cloudsky cannot tell that command buffer from one dropped and
 * allocated again with the same handle, whose frames must generate. Once a recording of the
 * generation has run, no frame records it any more.
 *
 * Same command-buffer rules and bound-state rule as csk_vk_cmd_render.
 * CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: context or command_buffer is NULL (logged
 * when context is not).
 */
CSK_API csk_result csk_vk_cmd_prepare(csk_context* context, VkCommandBuffer command_buffer);

/* Tells cloudsky that the command buffer of the last csk_vk_cmd_prepare was submitted, to
 * run before every frame recorded from now on (Queues rule): frames then record no
 * generation even before the GPU has executed it. Does nothing when that prepare recorded
 * nothing, or its content is outdated (the seed changed since). Never call it for a
 * command buffer that was not submitted: later frames would sample uninitialised images.
 * CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: context is NULL. */
CSK_API csk_result csk_vk_prepare_submitted(csk_context* context);

/* The GPU timings of the newest csk_vk_cmd_prepare recording that recorded work, once it has
 * finished ("noise", "weather"; frame_index 0; an older recording's are not kept). Never
 * waits; any thread. CSK_SUCCESS; CSK_NOT_READY: that recording has not finished (or was
 * dropped), none recorded work, or the queue family has no timestamps (not logged);
 * CSK_ERROR_INVALID_ARGUMENT: a NULL pointer (not logged), wrong type or a `next` chain
 * (logged: CSK_LOG_ID_WRONG_STRUCTURE_TYPE, _UNKNOWN_STRUCTURE). */
CSK_API csk_result csk_get_prepare_timings(const csk_context* context, csk_timings* out_timings);

/*
 * Records one frame of `frame->view` into `command_buffer`, which must be in the
 * recording state, outside a render pass, for a queue of the context's family.
 * It records, as needed: the pending initialisation (see csk_vk_cmd_prepare), the staged
 * weather updates (csk_update_weather), the cloud
 * march with sky and composite into frame->color (and frame->cloud), timestamps and the
 * completion marker (a 4-byte transfer write to a buffer of cloudsky's).
 *
 * Never submits, waits or presents. After the call, the bound compute pipeline,
 * descriptor sets and push constants of `command_buffer` are undefined; nothing else of
 * the host's command buffer state is touched.
 *
 * A recorded command buffer may be dropped (reset or freed unsubmitted); the next frame of
 * the view still needs a frame_index greater than the dropped one.
 *
 * CSK_SUCCESS; on error nothing is recorded and the error is logged (a NULL context excepted):
 * CSK_ERROR_INVALID_ARGUMENT: NULL pointers (command_buffer, frame, frame->view, frame->color,
 *   a csk_vk_scene's depth: CSK_LOG_ID_NULL_POINTER), wrong `type`, a `next` chain other than
 *   one csk_vk_scene, a view of another context (CSK_LOG_ID_VIEW_OF_OTHER_CONTEXT), an image
 *   description the host got wrong (null handles, missing usage flags, a layout cloudsky
 *   cannot take or leave or that its usage does not allow: CSK_LOG_ID_IMAGE_BAD_LAYOUT,
 *   _LAYOUT_NEEDS_*; access flags its stages do not perform, stages the queue family lacks,
 *   the same image as colour and cloud: CSK_LOG_ID_SAME_IMAGE_TWICE; frame->color's
 *   layout_before UNDEFINED with a compositing csk_vk_scene), frame->flags with a bit that is
 *   not a CSK_FRAME_* flag (CSK_LOG_ID_UNKNOWN_FLAGS), a memory callback that broke its
 *   contract while the temporal images are made (CSK_LOG_ID_HOST_MEMORY_CALLBACK);
 * CSK_ERROR_OUT_OF_RANGE: NaN or infinite camera, matrices, sun or time
 *   (CSK_LOG_ID_FRAME_NOT_FINITE), a degenerate projection or view matrix, a zero sun vector, a
 *   camera more than half the planet radius below the ground, values beyond single precision
 *   (CSK_LOG_ID_FRAME_DEGENERATE);
 * CSK_ERROR_UNSUPPORTED_FORMAT: an image format listed above as unsupported (for a
 *   csk_vk_scene's depth: not one of its depth formats the device can sample);
 * CSK_ERROR_SIZE_MISMATCH: an image's size (the scene's depth included) differs from the view's;
 * CSK_ERROR_INVALID_STATE: frame_index does not increase (CSK_LOG_ID_FRAME_INDEX_NOT_INCREASING);
 *   or (0.4.1) the frame falls on the per-frame slot (frame_index % frames_in_flight) of an
 *   earlier frame of the view that was recorded into this same command buffer, while neither
 *   it nor any later frame of the view has run (CSK_LOG_ID_FRAME_SLOT_IN_USE): two frames
 *   frames_in_flight apart never share a command buffer (a frame with
 *   CSK_FRAME_RESET_HISTORY, after a drop, may reuse a dropped command buffer's handle);
 *   or (0.4.1) CSK_FRAME_AFTER_PREPARE in a command buffer that is not the one the context's
 *   last csk_vk_cmd_prepare recorded into (CSK_LOG_ID_NOT_AFTER_PREPARE);
 * CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_ERROR_OUT_OF_DEVICE_MEMORY, CSK_ERROR_VULKAN: creating the
 *   frame's pipeline variant (on first use of a format or settings combination) or the view's
 *   temporal images failed; CSK_ERROR_UNSUPPORTED_DEVICE: no memory type for those images.
 *   The temporal images are made with the view and by csk_view_resize when the settings use a
 *   temporal pattern; by a frame only when the settings switched to one later, or when making
 *   them failed there.
 *
 * With a temporal pattern (csk_settings.temporal_pattern) the view keeps a history of its
 * last result: about 24 bytes per output pixel (two RGBA16F and two RGBA8 images at the
 * view's size, two RGBA16F images at a quarter of it), counted in csk_get_memory_usage.
 * Each frame marches a quarter or a sixteenth of the rays (pixels of an interleaved pattern,
 * or the centres of 2x2 / 4x4 blocks) and rebuilds the image from them and the history, so
 * consecutive frames of a view must be consecutive in time; a camera cut
 * takes CSK_FRAME_RESET_HISTORY (cloudsky.h).
 */
CSK_API csk_result csk_vk_cmd_render(csk_context* context, VkCommandBuffer command_buffer,
                                     const csk_frame* frame);

/* ---- cloud shadows (0.4.2) -------------------------------------------------
 * A view can keep a cloud shadow map: the sun's transmittance through the clouds around its
 * camera, for the host's own lighting (terrain, buildings, the aircraft) and cloudsky's
 * ground. Ask for it with a csk_vk_cloud_shadow_create_info chained to
 * csk_view_create_info.next. Every update_interval_frames-th csk_vk_cmd_render of that view
 * then records, before the clouds, the update of cascades_per_frame of the map's cascades
 * (in turn, nearest first); the view's first frame and every frame with
 * CSK_FRAME_RESET_HISTORY record all of them, discarding the map's old content (a host that
 * dropped a recorded frame sets that flag on the next, as for the temporal history: the map's
 * layout is given again). What a frame records depends on the calls alone, never on how far
 * the GPU has got. The frame's planet ground is then lit through the map, and since 0.5.2 its
 * air too: the aerial perspective in front of the ground, the host's scene and the clouds loses
 * the sun's single scattering in proportion to the part of its ray the map shadows (light
 * shafts under the clouds, from a volume of 64 x 64 screen columns (16 x 16 on CPU
 * implementations) x 32 depths made every frame: 1 MB more; the sky behind no surface has none; CLOUDSKY_LIGHT_SHAFTS=off in the
 * environment when a context is created turns them off). Its time (the cascades of updating
 * frames and, since 0.5.2, the shafts of every frame) is the "cloud_shadow" entry of csk_timings
 * (since 0.5.2 with that of the view's layer shadow map, cloudsky's own, in frames that update
 * it: csk_settings' layers).
 *
 * The map is cloudsky's image: VK_FORMAT_R16G16B16A16_SFLOAT, a 2D array of `cascades`
 * layers of resolution x resolution texels, usage SAMPLED | STORAGE | TRANSFER_SRC (a host
 * may copy it out, in GENERAL), exclusive to the
 * context's queue family, in VK_IMAGE_LAYOUT_GENERAL once a frame has been recorded (a host
 * that transitions it for its own use, a copy, returns it to GENERAL before the view's next
 * csk_vk_cmd_render). Cascade c is a square of side extent_m[c] on the ground
 * plane (altitude 0, flat), range_m / 4^(cascades - 1 - c): with the defaults 10, 40 and
 * 160 km, texels of 39, 156 and 625 m. Each texel is the line parallel to the sun through a
 * point of that plane; s is the distance along it from the plane toward the sun (m):
 *   R: the s at which the sun's light enters the cloud along the line (its far end);
 *   G: the mean extinction (1/m) of the cloud along the line below R;
 *   B: the optical depth of the whole cloud along the line, the thin high layer's included
 *      (0.5.1; R and G are the volumetric layers', or on a line through the sheet alone a
 *      1 m step at the sheet);
 *   A: exp(-B), the transmittance below all cloud (at the ground).
 * A point p (camera-relative, m) with m = shadow_from_camera[c] * (p, 1) lies on the line
 * at texture coordinates (m.x, m.y) of cascade c, at s = m.z; its optical depth toward the
 * sun is clamp((R - m.z) G, 0, B), its transmittance the exponential of minus that. Take the
 * first cascade whose [margin, 1 - margin]^2 holds (m.x, m.y); beyond them all it is 1.
 * `cloudsky/cloudsky_shadow.glsl` (installed with this header) does this lookup; sample with
 * linear filtering and clamp-to-edge. Points inside or above the cloud get the linear
 * optical depth of the line's cloud (an approximation); below it they get the exact line.
 * A sun lower than CSK_CLOUD_SHADOW_MIN_SUN_Y (0.57 degrees) casts its shadows as from that
 * elevation; the sun's light there is nearly none.
 */
#define CSK_MAX_CLOUD_SHADOW_CASCADES 4u
#define CSK_CLOUD_SHADOW_MIN_SUN_Y 0.01f

typedef struct csk_vk_cloud_shadow_create_info {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW_CREATE_INFO (required) */
    const void* next;        /* NULL */
    uint32_t resolution;     /* texels per side of each cascade, 16..4096; 0 = 256 */
    uint32_t cascades;       /* 1..CSK_MAX_CLOUD_SHADOW_CASCADES; 0 = 3 */
    float range_m;           /* side of the farthest cascade, 1,000..2,000,000 m; 0 = 160,000 */
    uint32_t cascades_per_frame; /* cascades an updating frame updates, 1..cascades; 0 = 1 */
    uint32_t steps;          /* samples of each texel's line through the cloud layer, 4..1024; 0 = 32 */
    /* Frames between two updating frames, 1..64; 0 = 2: with the defaults each cascade is
     * made anew every 6 frames (0.1 s at 60 fps; the wind moves a cloud about a metre). */
    uint32_t update_interval_frames;
} csk_vk_cloud_shadow_create_info;

/* The view's map as the commands recorded after its last csk_vk_cmd_render will find it. */
typedef struct csk_vk_cloud_shadow {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW or 0 */
    const void* next;        /* NULL */
    VkImage image;
    VkImageView view;        /* VK_IMAGE_VIEW_TYPE_2D_ARRAY of every cascade */
    VkFormat format;         /* VK_FORMAT_R16G16B16A16_SFLOAT */
    VkImageLayout layout;    /* VK_IMAGE_LAYOUT_GENERAL */
    uint32_t cascade_count;  /* as created */
    uint32_t resolution;
    /* 1 once a recorded frame has written every cascade; until then (0) the map must not be
     * sampled: its layout is undefined. Treat the transmittance as 1. */
    uint32_t ready;
    float margin;            /* 1.5 texels, in texture coordinates */
    float extent_m[CSK_MAX_CLOUD_SHADOW_CASCADES];
    /* Per cascade, column-major: a point relative to `camera_position` (the argument of
     * csk_vk_view_get_cloud_shadow), in metres -> (u, v, s, 1). Zero for unused cascades. */
    float shadow_from_camera[CSK_MAX_CLOUD_SHADOW_CASCADES][16];
    uint64_t frame_index;    /* the last recorded frame that updated a cascade */
} csk_vk_cloud_shadow;

/*
 * Describes `view`'s cloud shadow map for a host shader, with matrices relative to
 * `camera_position` (world, m, as csk_frame.camera_position; the subtraction is made in
 * double). The content is that of the view's last recorded csk_vk_cmd_render: commands that
 * the host submits after that frame on the same queue find it, so a scene pass recorded
 * before the next frame's csk_vk_cmd_render (the usual order: scene, then cloudsky over it)
 * lights its scene with the map one frame old; the matrices say where each cascade was made.
 * Between frames the map is read-only: the host's reads need no barrier of their own, since
 * each frame's update waits for all earlier commands (VK_PIPELINE_STAGE_ALL_COMMANDS_BIT) and
 * makes its writes available to all later ones. Threads: as csk_vk_cmd_render (the thread
 * recording the view, not during its calls).
 *
 * CSK_SUCCESS; on error *out_shadow is unchanged and the error is logged (a NULL view
 * excepted): CSK_ERROR_INVALID_ARGUMENT: NULL pointers (CSK_LOG_ID_NULL_POINTER), out_shadow's
 * wrong type or a `next` chain; CSK_ERROR_OUT_OF_RANGE: a camera_position that is not finite
 * (CSK_LOG_ID_FRAME_NOT_FINITE); CSK_ERROR_INVALID_STATE: the view has no cloud shadow map
 * (CSK_LOG_ID_NO_CLOUD_SHADOW).
 */
CSK_API csk_result csk_vk_view_get_cloud_shadow(const csk_view* view, const double camera_position[3],
                                                csk_vk_cloud_shadow* out_shadow);

/*
 * A weather update from the host's GPU: copies the whole of `source` into the weather map
 * at texel (x, y), recorded now into `command_buffer` (a GPU weather system, or a map the
 * host streamed itself). The frames the GPU executes after this command buffer see it: record
 * and submit it before the frames that should. Updates staged by csk_update_weather and not
 * yet recorded are recorded first, so the order of updates is kept. transition_s as in
 * csk_weather_update, timed from the next recorded frame.
 *
 * The source image: VK_FORMAT_R8G8B8A8_UNORM or VK_FORMAT_R8G8B8A8_UINT (channels as in
 * CSK_WEATHER_FORMAT_RGBA8_UNORM), usage with VK_IMAGE_USAGE_TRANSFER_SRC_BIT, 2D, its
 * width and height the region's (x + width and y + height within the map); layout_before
 * not UNDEFINED (cloudsky reads it). cloudsky reads it in TRANSFER_SRC_OPTIMAL and leaves
 * it in layout_after; `view` is not used (may be VK_NULL_HANDLE). Besides the copy it records
 * a completion marker (a 4-byte transfer write to a buffer of cloudsky's), which frees the
 * staging of the updates it carried once the GPU has run it: a dropped command buffer loses
 * them, as for frames. Same command-buffer and bound-state rules as csk_vk_cmd_render.
 *
 * CSK_SUCCESS; on error nothing is recorded or changed, and the error is logged (a NULL
 * context excepted): CSK_ERROR_INVALID_ARGUMENT (NULL pointers, source->image null, a type
 * other than CSK_STRUCTURE_TYPE_VK_WEATHER_IMAGE_UPDATE (0 too), the source's wrong type, a
 * `next` chain other than one csk_weather_layer, usage without TRANSFER_SRC
 * (CSK_LOG_ID_IMAGE_MISSING_USAGE), layout_before UNDEFINED, the layouts, stages or access flags
 * as for the output images); CSK_ERROR_UNSUPPORTED_FORMAT: another format
 * (CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT); CSK_ERROR_SIZE_MISMATCH: an empty region or one that
 * leaves the map (CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP); CSK_ERROR_OUT_OF_RANGE: transition_s
 * NaN, negative or above 1e6 (CSK_LOG_ID_WEATHER_TRANSITION), a chained csk_weather_layer whose
 * layer has no map of its own (CSK_LOG_ID_WEATHER_NO_LAYER_MAP). With a csk_weather_layer the
 * region lands in that layer's map alone, else in every map (as csk_update_weather).
 */
typedef struct csk_vk_weather_image_update {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VK_WEATHER_IMAGE_UPDATE (required) */
    const void* next;        /* NULL, or a csk_weather_layer (0.5.1) */
    const csk_vk_image* source;
    uint32_t x, y;      /* where the source's texel (0, 0) lands in the map */
    double transition_s;
} csk_vk_weather_image_update;

CSK_API csk_result csk_vk_cmd_update_weather(csk_context* context, VkCommandBuffer command_buffer,
                                             const csk_vk_weather_image_update* update);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CLOUDSKY_VULKAN_H */
