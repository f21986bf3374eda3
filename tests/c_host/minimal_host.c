/*
 * minimal_host.c: the smallest complete C99 host of cloudsky, written from the public
 * headers alone. It owns everything Vulkan (instance, device, queue, image, command
 * buffers, fences) and keeps 3 frames in flight; cloudsky only records into its command
 * buffers. At load time it records cloudsky's initialisation (csk_vk_cmd_prepare); then 6
 * frames are rendered into one 64x36 RGBA16F image, which is copied to a host-visible
 * buffer after every cloudsky call, and every frame's GPU time is read once its fence has
 * signalled; the last frames are then checked.
 *
 * Exit status 0: every cloudsky call succeeded, the image is finite and not all zero, and
 * the validation layer (with synchronization validation, when installed) said nothing.
 *
 * The lines an engine writes because of cloudsky are between "cloudsky: begin" and
 * "cloudsky: end" comments (count_cloudsky_lines.sh counts them); the rest is the
 * ordinary Vulkan an engine already has.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <vulkan/vulkan.h>
/* cloudsky: begin */
#include <cloudsky/cloudsky_vulkan.h>
/* cloudsky: end */

#define WIDTH 64
#define HEIGHT 36
#define FRAMES_IN_FLIGHT 3
#define FRAME_COUNT 6
#define PIXEL_BYTES 8 /* RGBA16F */
#define SLICE_BYTES ((VkDeviceSize)WIDTH * HEIGHT * PIXEL_BYTES)

static unsigned validation_messages = 0;
static int failed = 0;

#define VK_CHECK(call)                                                                        \
    do {                                                                                      \
        VkResult r_ = (call);                                                                 \
        if (r_ != VK_SUCCESS) {                                                               \
            fprintf(stderr, "FAIL: %s returned VkResult %d (line %d)\n", #call, (int)r_,      \
                    __LINE__);                                                                \
            failed = 1;                                                                       \
            goto cleanup;                                                                     \
        }                                                                                     \
    } while (0)

/* cloudsky: begin */
#define CSK_CHECK(call)                                                                       \
    do {                                                                                      \
        csk_result r_ = (call);                                                               \
        if (r_ != CSK_SUCCESS) {                                                              \
            fprintf(stderr, "FAIL: %s returned %s\n", #call, csk_result_to_string(r_));      \
            failed = 1;                                                                       \
            goto cleanup;                                                                     \
        }                                                                                     \
    } while (0)

/* cloudsky's own log: errors arrive here too, with a stable ID. */
static void on_cloudsky_log(void* user, csk_log_level level, csk_log_id id, const char* msg) {
    (void)user;
    fprintf(stderr, "[cloudsky level %d id %d] %s\n", (int)level, (int)id, msg);
}
/* cloudsky: end */

/* Every warning or error of the validation layer (or the loader) is a failure. */
static VKAPI_ATTR VkBool32 VKAPI_CALL on_validation(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                    VkDebugUtilsMessageTypeFlagsEXT types,
                                                    const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                    void* user) {
    (void)types;
    (void)user;
    if (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) {
        ++validation_messages;
        fprintf(stderr, "[validation] %s\n", data->pMessage);
    }
    return VK_FALSE;
}

static int has_layer(const char* name) {
    VkLayerProperties layers[64];
    uint32_t n = 64, i;
    vkEnumerateInstanceLayerProperties(&n, layers); /* VK_INCOMPLETE is fine: we only look */
    for (i = 0; i < n; ++i)
        if (strcmp(layers[i].layerName, name) == 0) return 1;
    return 0;
}

static int has_extension(const char* layer, const char* name) {
    VkExtensionProperties exts[256];
    uint32_t n = 256, i;
    vkEnumerateInstanceExtensionProperties(layer, &n, exts);
    for (i = 0; i < n; ++i)
        if (strcmp(exts[i].extensionName, name) == 0) return 1;
    return 0;
}

static uint32_t find_memory_type(VkPhysicalDevice gpu, uint32_t allowed, VkMemoryPropertyFlags want) {
    VkPhysicalDeviceMemoryProperties props;
    uint32_t i;
    vkGetPhysicalDeviceMemoryProperties(gpu, &props);
    for (i = 0; i < props.memoryTypeCount; ++i)
        if ((allowed & (1u << i)) && (props.memoryTypes[i].propertyFlags & want) == want) return i;
    return UINT32_MAX;
}

/* IEEE half to float (the image is RGBA16F). */
static float half_to_float(uint16_t h) {
    const int exponent = (h >> 10) & 31, mantissa = h & 1023;
    const float sign = (h & 0x8000) ? -1.0f : 1.0f;
    if (exponent == 0) return sign * ldexpf((float)mantissa, -24);
    if (exponent == 31) return mantissa ? NAN : sign * INFINITY;
    return sign * ldexpf((float)(mantissa + 1024), exponent - 25);
}

int main(void) {
    const char* validation_layer = "VK_LAYER_KHRONOS_validation";
    const char* extensions[2];
    uint32_t extension_count = 0, queue_family = UINT32_MAX, i;
    int use_validation = has_layer(validation_layer);
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger = NULL;
    VkPhysicalDevice gpu = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    VkImage image = VK_NULL_HANDLE;
    VkImageView image_view = VK_NULL_HANDLE;
    VkDeviceMemory image_memory = VK_NULL_HANDLE, buffer_memory = VK_NULL_HANDLE;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkCommandPool pool = VK_NULL_HANDLE;
    VkCommandBuffer cmds[FRAMES_IN_FLIGHT] = {VK_NULL_HANDLE};
    VkFence fences[FRAMES_IN_FLIGHT] = {VK_NULL_HANDLE};
    /* The image's state as the previously recorded command left it; it starts undefined. */
    VkImageLayout image_layout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkPipelineStageFlags image_stage = VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT;
    VkAccessFlags image_access = 0;
    /* cloudsky: begin */
    csk_context* ctx = NULL;
    csk_view* view = NULL;
    /* cloudsky: end */

    /* ---- instance, with validation and synchronization validation when installed ---- */
    {
        VkValidationFeatureEnableEXT sync = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
        VkValidationFeaturesEXT features = {.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
        VkDebugUtilsMessengerCreateInfoEXT messenger_info = {.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
        VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO};
        VkInstanceCreateInfo info = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
        PFN_vkCreateDebugUtilsMessengerEXT create_messenger;

        messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                         VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
        messenger_info.pfnUserCallback = on_validation;
        app.pApplicationName = "cloudsky minimal C host";
        app.apiVersion = VK_API_VERSION_1_1; /* cloudsky needs 1.1 */
        info.pApplicationInfo = &app;
        if (use_validation && has_extension(NULL, VK_EXT_DEBUG_UTILS_EXTENSION_NAME)) {
            extensions[extension_count++] = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
            info.enabledLayerCount = 1;
            info.ppEnabledLayerNames = &validation_layer;
            info.pNext = &messenger_info; /* also catches vkCreate/DestroyInstance messages */
            if (has_extension(validation_layer, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME)) {
                extensions[extension_count++] = VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME;
                features.enabledValidationFeatureCount = 1;
                features.pEnabledValidationFeatures = &sync;
                messenger_info.pNext = &features;
            }
        } else {
            use_validation = 0;
        }
        info.enabledExtensionCount = extension_count;
        info.ppEnabledExtensionNames = extensions;
        VK_CHECK(vkCreateInstance(&info, NULL, &instance));
        printf("validation layer: %s, synchronization validation: %s\n", use_validation ? "on" : "not installed",
               extension_count == 2 ? "on" : "off");
        if (use_validation) {
            create_messenger = (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT");
            destroy_messenger = (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT");
            messenger_info.pNext = NULL;
            VK_CHECK(create_messenger(instance, &messenger_info, NULL, &messenger));
        }
    }

    /* ---- the first Vulkan 1.1 device with a compute queue, one queue of that family ---- */
    {
        VkPhysicalDevice gpus[16];
        uint32_t gpu_count = 16, g;
        float priority = 1.0f;
        VkDeviceQueueCreateInfo queue_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        VkDeviceCreateInfo info = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
        vkEnumeratePhysicalDevices(instance, &gpu_count, gpus);
        for (g = 0; g < gpu_count && gpu == VK_NULL_HANDLE; ++g) {
            VkPhysicalDeviceProperties props;
            VkQueueFamilyProperties families[16];
            uint32_t family_count = 16, f;
            vkGetPhysicalDeviceProperties(gpus[g], &props);
            if (props.apiVersion < VK_API_VERSION_1_1) continue;
            vkGetPhysicalDeviceQueueFamilyProperties(gpus[g], &family_count, families);
            for (f = 0; f < family_count; ++f)
                if (families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) {
                    gpu = gpus[g];
                    queue_family = f;
                    printf("device: %s, queue family %u\n", props.deviceName, f);
                    break;
                }
        }
        if (gpu == VK_NULL_HANDLE) {
            fprintf(stderr, "FAIL: no Vulkan 1.1 device with a compute queue\n");
            failed = 1;
            goto cleanup;
        }
        queue_info.queueFamilyIndex = queue_family;
        queue_info.queueCount = 1;
        queue_info.pQueuePriorities = &priority;
        info.queueCreateInfoCount = 1;
        info.pQueueCreateInfos = &queue_info;
        VK_CHECK(vkCreateDevice(gpu, &info, NULL, &device));
        vkGetDeviceQueue(device, queue_family, 0, &queue);
    }

    /* ---- the output image, and a host-visible buffer with one slice per frame in flight ---- */
    {
        VkImageCreateInfo image_info = {.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
        VkImageViewCreateInfo view_info = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        VkBufferCreateInfo buffer_info = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
        VkMemoryAllocateInfo alloc = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        VkMemoryRequirements req;

        image_info.imageType = VK_IMAGE_TYPE_2D;
        image_info.format = VK_FORMAT_R16G16B16A16_SFLOAT;
        image_info.extent.width = WIDTH;
        image_info.extent.height = HEIGHT;
        image_info.extent.depth = 1;
        image_info.mipLevels = 1;
        image_info.arrayLayers = 1;
        image_info.samples = VK_SAMPLE_COUNT_1_BIT;
        image_info.tiling = VK_IMAGE_TILING_OPTIMAL;
        image_info.usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        image_info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        VK_CHECK(vkCreateImage(device, &image_info, NULL, &image));
        vkGetImageMemoryRequirements(device, image, &req);
        alloc.allocationSize = req.size;
        alloc.memoryTypeIndex = find_memory_type(gpu, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        if (alloc.memoryTypeIndex == UINT32_MAX) alloc.memoryTypeIndex = find_memory_type(gpu, req.memoryTypeBits, 0);
        VK_CHECK(vkAllocateMemory(device, &alloc, NULL, &image_memory));
        VK_CHECK(vkBindImageMemory(device, image, image_memory, 0));

        view_info.image = image;
        view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
        view_info.format = image_info.format;
        view_info.subresourceRange.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
        view_info.subresourceRange.levelCount = 1;
        view_info.subresourceRange.layerCount = 1;
        VK_CHECK(vkCreateImageView(device, &view_info, NULL, &image_view));

        /* A slice per slot: frame i's copy must not overwrite what frame i-1 is still copying. */
        buffer_info.size = SLICE_BYTES * FRAMES_IN_FLIGHT;
        buffer_info.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
        VK_CHECK(vkCreateBuffer(device, &buffer_info, NULL, &buffer));
        vkGetBufferMemoryRequirements(device, buffer, &req);
        alloc.allocationSize = req.size;
        alloc.memoryTypeIndex = find_memory_type(gpu, req.memoryTypeBits,
                                                 VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        if (alloc.memoryTypeIndex == UINT32_MAX) {
            fprintf(stderr, "FAIL: no host-visible coherent memory\n");
            failed = 1;
            goto cleanup;
        }
        VK_CHECK(vkAllocateMemory(device, &alloc, NULL, &buffer_memory));
        VK_CHECK(vkBindBufferMemory(device, buffer, buffer_memory, 0));
    }

    /* ---- one command buffer and one fence per frame in flight ---- */
    {
        VkCommandPoolCreateInfo pool_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        VkCommandBufferAllocateInfo alloc = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        VkFenceCreateInfo fence_info = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pool_info.queueFamilyIndex = queue_family;
        VK_CHECK(vkCreateCommandPool(device, &pool_info, NULL, &pool));
        alloc.commandPool = pool;
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = FRAMES_IN_FLIGHT;
        VK_CHECK(vkAllocateCommandBuffers(device, &alloc, cmds));
        fence_info.flags = VK_FENCE_CREATE_SIGNALED_BIT; /* the first wait on each slot returns at once */
        for (i = 0; i < FRAMES_IN_FLIGHT; ++i) VK_CHECK(vkCreateFence(device, &fence_info, NULL, &fences[i]));
    }

    /* ---- the cloudsky context (shared resources) and one view (one camera) ---- */
    {
        /* cloudsky: begin */
        csk_vk_context_create_info info = {0};
        csk_view_create_info view_info = {0};
        info.header_version = CSK_HEADER_VERSION;
        info.instance = instance;
        info.physical_device = gpu;
        info.device = device;
        info.queue_family_index = queue_family;
        info.get_instance_proc_addr = vkGetInstanceProcAddr; /* cloudsky links no loader */
        info.api_version = VK_API_VERSION_1_1;               /* what the instance was created with */
        info.frames_in_flight = FRAMES_IN_FLIGHT;
        info.log = on_cloudsky_log;
        CSK_CHECK(csk_vk_context_create(&info, &ctx));
        view_info.width = WIDTH;
        view_info.height = HEIGHT;
        CSK_CHECK(csk_view_create(ctx, &view_info, &view));
        /* cloudsky: end */
    }

    /* ---- load time: the noise and weather generation, outside the frames ---- */
    {
        VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        VkSubmitInfo submit = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO};
        VK_CHECK(vkBeginCommandBuffer(cmds[0], &begin));
        /* cloudsky: begin */
        CSK_CHECK(csk_vk_cmd_prepare(ctx, cmds[0]));
        /* cloudsky: end */
        VK_CHECK(vkEndCommandBuffer(cmds[0]));
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmds[0];
        VK_CHECK(vkQueueSubmit(queue, 1, &submit, VK_NULL_HANDLE));
        VK_CHECK(vkQueueWaitIdle(queue));
    }

    /* ---- 6 frames, 3 in flight ---- */
    for (i = 0; i < FRAME_COUNT; ++i) {
        const uint32_t slot = i % FRAMES_IN_FLIGHT;
        VkCommandBuffer cmd = cmds[slot];
        VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        VkSubmitInfo submit = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO};
        VkBufferImageCopy copy;
        VkBufferMemoryBarrier to_host = {.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
        /* The engine's camera: 350 m up, looking north (-Z) and 8 degrees up; fov 60.
         * Column-major, world-to-view rotation and Vulkan clip space (y down, depth 0..1). */
        const float pitch = 8.0f * 3.14159265f / 180.0f, focal = 1.0f / tanf(30.0f * 3.14159265f / 180.0f);
        const float near_plane = 0.5f, far_plane = 1.0e6f;
        const float view_matrix[16] = {1, 0, 0, 0, 0, cosf(pitch), -sinf(pitch), 0,
                                       0, sinf(pitch), cosf(pitch), 0, 0, 0, 0, 1};
        const float projection[16] = {focal * HEIGHT / WIDTH, 0, 0, 0, 0, -focal, 0, 0,
                                      0, 0, far_plane / (near_plane - far_plane), -1,
                                      0, 0, near_plane * far_plane / (near_plane - far_plane), 0};
        const float sun_elevation = 25.0f * 3.14159265f / 180.0f, sun_azimuth = 35.0f * 3.14159265f / 180.0f;
        /* cloudsky: begin */
        csk_vk_image out = {0};
        csk_frame frame = {0};
        /* cloudsky: end */

        /* Slot `slot` was last used by frame i-3: wait for it before reusing its resources
         * (cloudsky's per-frame resources rotate the same way, by frame_index % 3). */
        VK_CHECK(vkWaitForFences(device, 1, &fences[slot], VK_TRUE, UINT64_MAX));
        VK_CHECK(vkResetFences(device, 1, &fences[slot]));
        if (i >= FRAMES_IN_FLIGHT) {
            /* cloudsky: begin */
            csk_timings timings = {0}; /* frame i-3 has finished: its GPU times are ready */
            CSK_CHECK(csk_view_get_frame_timings(view, i - FRAMES_IN_FLIGHT, &timings));
            printf("frame %u: %.3f ms on the GPU\n", (unsigned)timings.frame_index, timings.total_gpu_ms);
            /* cloudsky: end */
        }
        VK_CHECK(vkResetCommandBuffer(cmd, 0));
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        VK_CHECK(vkBeginCommandBuffer(cmd, &begin));

        /* cloudsky: begin */
        /* Before: the state the previous frame's copy left (undefined for the first frame).
         * After: ready for our copy to the buffer. */
        out.image = image;
        out.view = image_view;
        out.format = VK_FORMAT_R16G16B16A16_SFLOAT;
        out.usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        out.width = WIDTH;
        out.height = HEIGHT;
        out.layout_before = image_layout;
        out.stage_before = image_stage;
        out.access_before = image_access;
        out.layout_after = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        out.stage_after = VK_PIPELINE_STAGE_TRANSFER_BIT;
        out.access_after = VK_ACCESS_TRANSFER_READ_BIT;
        frame.view = view;
        frame.frame_index = i; /* strictly increasing; i % 3 is the slot we waited for */
        frame.camera_position[1] = 350.0;
        memcpy(frame.view_matrix, view_matrix, sizeof view_matrix);
        memcpy(frame.projection_matrix, projection, sizeof projection);
        frame.sun_direction[0] = sinf(sun_azimuth) * cosf(sun_elevation);
        frame.sun_direction[1] = sinf(sun_elevation);
        frame.sun_direction[2] = -cosf(sun_azimuth) * cosf(sun_elevation);
        frame.time_s = i / 60.0;
        frame.color = &out;
        CSK_CHECK(csk_vk_cmd_render(ctx, cmd, &frame)); /* on error nothing was recorded */
        /* cloudsky: end */
        image_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL; /* what we asked cloudsky to leave */
        image_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;        /* ... and what our copy does next */
        image_access = VK_ACCESS_TRANSFER_READ_BIT;

        memset(&copy, 0, sizeof copy);
        copy.bufferOffset = SLICE_BYTES * slot;
        copy.imageSubresource.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
        copy.imageSubresource.layerCount = 1;
        copy.imageExtent.width = WIDTH;
        copy.imageExtent.height = HEIGHT;
        copy.imageExtent.depth = 1;
        vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &copy);
        /* Make the copy visible to the host's read after the fence. */
        to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        to_host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        to_host.buffer = buffer;
        to_host.offset = copy.bufferOffset;
        to_host.size = SLICE_BYTES;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, NULL, 1,
                             &to_host, 0, NULL);
        VK_CHECK(vkEndCommandBuffer(cmd));

        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd;
        VK_CHECK(vkQueueSubmit(queue, 1, &submit, fences[slot]));
    }
    VK_CHECK(vkDeviceWaitIdle(device));

    /* ---- check the last frames (one per slice): finite everywhere, not all zero ---- */
    {
        void* mapped;
        const uint16_t* texels;
        uint32_t p, c, bad = 0, nonzero = 0;
        double sum[4] = {0, 0, 0, 0};
        VK_CHECK(vkMapMemory(device, buffer_memory, 0, VK_WHOLE_SIZE, 0, &mapped));
        texels = (const uint16_t*)mapped;
        for (p = 0; p < WIDTH * HEIGHT * FRAMES_IN_FLIGHT; ++p)
            for (c = 0; c < 4; ++c) {
                const float v = half_to_float(texels[p * 4 + c]);
                if (!isfinite(v)) ++bad;
                else sum[c] += v;
                if (c < 3 && v != 0.0f) ++nonzero;
            }
        vkUnmapMemory(device, buffer_memory);
        for (c = 0; c < 4; ++c) sum[c] /= WIDTH * HEIGHT * FRAMES_IN_FLIGHT;
        printf("frames %d..%d: mean RGB %.4f %.4f %.4f, mean A %.4f, non-finite values %u, non-zero RGB values %u\n",
               FRAME_COUNT - FRAMES_IN_FLIGHT, FRAME_COUNT - 1,
               sum[0], sum[1], sum[2], sum[3], bad, nonzero);
        if (bad) { fprintf(stderr, "FAIL: %u non-finite values\n", bad); failed = 1; }
        if (!nonzero) { fprintf(stderr, "FAIL: the image is all zero\n"); failed = 1; }
    }

cleanup:
    /* Everything the GPU may still use must be finished before anything is destroyed. */
    if (device) vkDeviceWaitIdle(device);
    /* cloudsky: begin */
    csk_view_destroy(view); /* views first, then the context; NULL is ignored */
    csk_context_destroy(ctx);
    /* cloudsky: end */
    if (device) {
        for (i = 0; i < FRAMES_IN_FLIGHT; ++i) vkDestroyFence(device, fences[i], NULL);
        vkDestroyCommandPool(device, pool, NULL); /* frees the command buffers */
        vkDestroyBuffer(device, buffer, NULL);
        vkFreeMemory(device, buffer_memory, NULL);
        vkDestroyImageView(device, image_view, NULL);
        vkDestroyImage(device, image, NULL);
        vkFreeMemory(device, image_memory, NULL);
        vkDestroyDevice(device, NULL);
    }
    if (messenger) destroy_messenger(instance, messenger, NULL);
    if (instance) vkDestroyInstance(instance, NULL);

    printf("validation messages: %u\n", validation_messages);
    if (validation_messages) { fprintf(stderr, "FAIL: %u validation messages\n", validation_messages); failed = 1; }
    printf("%s\n", failed ? "FAILED" : "PASSED");
    return failed ? 1 : 0;
}
