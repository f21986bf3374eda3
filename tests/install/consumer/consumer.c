/*
 * consumer.c: the install-then-consume test's host, built against the installed cloudsky
 * only (find_package or pkg-config). It makes a headless Vulkan 1.1 instance and device on
 * whatever device exists (lavapipe on CI), with the validation layer when installed,
 * creates a cloudsky context and view, renders one 32x32 frame into an RGBA16F image,
 * copies it to host memory and waits.
 *
 * Exit status 0: every call succeeded, the installed library's version is the headers'
 * major.minor, every value is finite, some colour value is not zero, and the validation
 * layer reported nothing.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <vulkan/vulkan.h>
#include <cloudsky/cloudsky_vulkan.h>

#define SIZE 32
#define BYTES ((VkDeviceSize)SIZE * SIZE * 8) /* RGBA16F */

static unsigned validation_messages = 0;

#define CHECK_VK(call)                                                                        \
    do {                                                                                      \
        VkResult vr_ = (call);                                                                \
        if (vr_ != VK_SUCCESS) {                                                              \
            fprintf(stderr, "FAIL: %s: VkResult %d\n", #call, (int)vr_);                      \
            goto done;                                                                        \
        }                                                                                     \
    } while (0)

#define CHECK_CSK(call)                                                                       \
    do {                                                                                      \
        csk_result cr_ = (call);                                                              \
        if (cr_ != CSK_SUCCESS) {                                                             \
            fprintf(stderr, "FAIL: %s: %s\n", #call, csk_result_to_string(cr_));             \
            goto done;                                                                        \
        }                                                                                     \
    } while (0)

static VKAPI_ATTR VkBool32 VKAPI_CALL on_validation(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                    VkDebugUtilsMessageTypeFlagsEXT types,
                                                    const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                    void* user) {
    (void)severity;
    (void)types;
    (void)user;
    ++validation_messages; /* only warnings and errors are asked for */
    fprintf(stderr, "[validation] %s\n", data->pMessage);
    return VK_FALSE;
}

static void on_log(void* user, csk_log_level level, csk_log_id id, const char* message) {
    (void)user;
    fprintf(stderr, "[cloudsky %d/%d] %s\n", (int)level, (int)id, message);
}

static int validation_available(void) {
    VkLayerProperties layers[64];
    uint32_t count = 64, i;
    vkEnumerateInstanceLayerProperties(&count, layers);
    for (i = 0; i < count; ++i)
        if (!strcmp(layers[i].layerName, "VK_LAYER_KHRONOS_validation")) return 1;
    return 0;
}

static uint32_t memory_type(VkPhysicalDevice gpu, uint32_t bits, VkMemoryPropertyFlags flags) {
    VkPhysicalDeviceMemoryProperties props;
    uint32_t i;
    vkGetPhysicalDeviceMemoryProperties(gpu, &props);
    for (i = 0; i < props.memoryTypeCount; ++i)
        if (((bits >> i) & 1u) && (props.memoryTypes[i].propertyFlags & flags) == flags) return i;
    return UINT32_MAX;
}

static float from_half(uint16_t h) {
    const int e = (h >> 10) & 0x1f;
    const float m = (float)(h & 0x3ff), s = (h & 0x8000) ? -1.0f : 1.0f;
    if (e == 0x1f) return (h & 0x3ff) ? NAN : s * INFINITY;
    return e ? s * ldexpf(1024.0f + m, e - 25) : s * ldexpf(m, -24);
}

int main(void) {
    const char* layer = "VK_LAYER_KHRONOS_validation";
    const char* instance_extension = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    const int validate = validation_available();
    int passed = 0;
    uint32_t family = UINT32_MAX;
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VkPhysicalDevice gpu = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    VkImage image = VK_NULL_HANDLE;
    VkImageView image_view = VK_NULL_HANDLE;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory image_memory = VK_NULL_HANDLE, buffer_memory = VK_NULL_HANDLE;
    VkCommandPool pool = VK_NULL_HANDLE;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    csk_context* ctx = NULL;
    csk_view* view = NULL;
    const uint32_t version = csk_get_version();

    printf("cloudsky library %u.%u.%u, headers %u.%u.%u\n", CSK_VERSION_MAJOR(version),
           CSK_VERSION_MINOR(version), CSK_VERSION_PATCH(version), CSK_HEADER_VERSION_MAJOR,
           CSK_HEADER_VERSION_MINOR, CSK_HEADER_VERSION_PATCH);
    if (CSK_VERSION_MAJOR(version) != CSK_HEADER_VERSION_MAJOR ||
        CSK_VERSION_MINOR(version) != CSK_HEADER_VERSION_MINOR) {
        fprintf(stderr, "FAIL: the installed library does not match its installed headers\n");
        return 1;
    }

    { /* instance; the messenger chained at creation also sees vkCreate/DestroyInstance */
        VkApplicationInfo app = {.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO};
        VkInstanceCreateInfo info = {.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
        VkDebugUtilsMessengerCreateInfoEXT debug = {.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
        debug.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        debug.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                            VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT;
        debug.pfnUserCallback = on_validation;
        app.pApplicationName = "cloudsky install consumer";
        app.apiVersion = VK_API_VERSION_1_1;
        info.pApplicationInfo = &app;
        if (validate) {
            info.pNext = &debug;
            info.enabledLayerCount = 1;
            info.ppEnabledLayerNames = &layer;
            info.enabledExtensionCount = 1;
            info.ppEnabledExtensionNames = &instance_extension;
        }
        CHECK_VK(vkCreateInstance(&info, NULL, &instance));
        if (validate) {
            PFN_vkCreateDebugUtilsMessengerEXT create = (PFN_vkCreateDebugUtilsMessengerEXT)
                vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT");
            CHECK_VK(create(instance, &debug, NULL, &messenger));
        }
        printf("validation layer: %s\n", validate ? "on" : "not installed");
    }

    { /* the first Vulkan 1.1 device with a compute queue family */
        VkPhysicalDevice gpus[8];
        uint32_t count = 8, g, f;
        const float priority = 1.0f;
        VkDeviceQueueCreateInfo queue_info = {.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        VkDeviceCreateInfo info = {.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
        vkEnumeratePhysicalDevices(instance, &count, gpus);
        for (g = 0; g < count && gpu == VK_NULL_HANDLE; ++g) {
            VkPhysicalDeviceProperties props;
            VkQueueFamilyProperties families[8];
            uint32_t family_count = 8;
            vkGetPhysicalDeviceProperties(gpus[g], &props);
            if (props.apiVersion < VK_API_VERSION_1_1) continue;
            vkGetPhysicalDeviceQueueFamilyProperties(gpus[g], &family_count, families);
            for (f = 0; f < family_count; ++f)
                if (families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) {
                    gpu = gpus[g];
                    family = f;
                    printf("device: %s\n", props.deviceName);
                    break;
                }
        }
        if (gpu == VK_NULL_HANDLE) {
            fprintf(stderr, "FAIL: no Vulkan 1.1 device with a compute queue\n");
            goto done;
        }
        queue_info.queueFamilyIndex = family;
        queue_info.queueCount = 1;
        queue_info.pQueuePriorities = &priority;
        info.queueCreateInfoCount = 1;
        info.pQueueCreateInfos = &queue_info;
        CHECK_VK(vkCreateDevice(gpu, &info, NULL, &device));
        vkGetDeviceQueue(device, family, 0, &queue);
    }

    { /* the output image and a host-visible buffer to read it back */
        VkImageCreateInfo image_info = {.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
        VkImageViewCreateInfo view_info = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        VkBufferCreateInfo buffer_info = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
        VkMemoryAllocateInfo alloc = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        VkMemoryRequirements req;
        image_info.imageType = VK_IMAGE_TYPE_2D;
        image_info.format = VK_FORMAT_R16G16B16A16_SFLOAT;
        image_info.extent.width = SIZE;
        image_info.extent.height = SIZE;
        image_info.extent.depth = 1;
        image_info.mipLevels = 1;
        image_info.arrayLayers = 1;
        image_info.samples = VK_SAMPLE_COUNT_1_BIT;
        image_info.tiling = VK_IMAGE_TILING_OPTIMAL;
        image_info.usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        CHECK_VK(vkCreateImage(device, &image_info, NULL, &image));
        vkGetImageMemoryRequirements(device, image, &req);
        alloc.allocationSize = req.size;
        alloc.memoryTypeIndex = memory_type(gpu, req.memoryTypeBits, 0);
        CHECK_VK(vkAllocateMemory(device, &alloc, NULL, &image_memory));
        CHECK_VK(vkBindImageMemory(device, image, image_memory, 0));
        view_info.image = image;
        view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
        view_info.format = image_info.format;
        view_info.subresourceRange.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
        view_info.subresourceRange.levelCount = 1;
        view_info.subresourceRange.layerCount = 1;
        CHECK_VK(vkCreateImageView(device, &view_info, NULL, &image_view));

        buffer_info.size = BYTES;
        buffer_info.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
        CHECK_VK(vkCreateBuffer(device, &buffer_info, NULL, &buffer));
        vkGetBufferMemoryRequirements(device, buffer, &req);
        alloc.allocationSize = req.size;
        alloc.memoryTypeIndex = memory_type(gpu, req.memoryTypeBits,
                                            VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        if (alloc.memoryTypeIndex == UINT32_MAX) {
            fprintf(stderr, "FAIL: no host-visible coherent memory\n");
            goto done;
        }
        CHECK_VK(vkAllocateMemory(device, &alloc, NULL, &buffer_memory));
        CHECK_VK(vkBindBufferMemory(device, buffer, buffer_memory, 0));
    }

    { /* the cloudsky context and one view */
        csk_vk_context_create_info info = {0};
        csk_view_create_info view_info = {0};
        info.header_version = CSK_HEADER_VERSION;
        info.instance = instance;
        info.physical_device = gpu;
        info.device = device;
        info.queue_family_index = family;
        info.get_instance_proc_addr = vkGetInstanceProcAddr;
        info.api_version = VK_API_VERSION_1_1;
        info.frames_in_flight = 1;
        info.log = on_log;
        CHECK_CSK(csk_vk_context_create(&info, &ctx));
        view_info.width = SIZE;
        view_info.height = SIZE;
        CHECK_CSK(csk_view_create(ctx, &view_info, &view));
    }

    { /* one frame: render (which also generates the noise and weather), copy, wait */
        VkCommandPoolCreateInfo pool_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        VkCommandBufferAllocateInfo cmd_info = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        VkCommandBufferBeginInfo begin = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        VkFenceCreateInfo fence_info = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        VkSubmitInfo submit = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO};
        VkBufferMemoryBarrier to_host = {.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
        VkBufferImageCopy copy;
        csk_vk_image out = {0};
        csk_frame frame = {0};
        /* Looking north (-Z) and 10 degrees up from 500 m; 60 degree vertical fov, square. */
        const float up = 0.17453293f, focal = 1.7320508f, near_plane = 1.0f;
        const float view_matrix[16] = {1, 0, 0, 0, 0, cosf(up), -sinf(up), 0, 0, sinf(up), cosf(up), 0, 0, 0, 0, 1};
        const float projection[16] = {focal, 0, 0, 0, 0, -focal, 0, 0, 0, 0, 0, -1, 0, 0, near_plane, 0};

        pool_info.queueFamilyIndex = family;
        CHECK_VK(vkCreateCommandPool(device, &pool_info, NULL, &pool));
        cmd_info.commandPool = pool;
        cmd_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        cmd_info.commandBufferCount = 1;
        CHECK_VK(vkAllocateCommandBuffers(device, &cmd_info, &cmd));
        CHECK_VK(vkCreateFence(device, &fence_info, NULL, &fence));
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        CHECK_VK(vkBeginCommandBuffer(cmd, &begin));

        out.image = image;
        out.view = image_view;
        out.format = VK_FORMAT_R16G16B16A16_SFLOAT;
        out.usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        out.width = SIZE;
        out.height = SIZE;
        out.layout_before = VK_IMAGE_LAYOUT_UNDEFINED; /* first use: nothing to wait for */
        out.stage_before = VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT;
        out.layout_after = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        out.stage_after = VK_PIPELINE_STAGE_TRANSFER_BIT;
        out.access_after = VK_ACCESS_TRANSFER_READ_BIT;
        frame.view = view;
        frame.camera_position[1] = 500.0;
        memcpy(frame.view_matrix, view_matrix, sizeof view_matrix);
        memcpy(frame.projection_matrix, projection, sizeof projection);
        frame.sun_direction[0] = 0.5f;
        frame.sun_direction[1] = 0.4f;
        frame.sun_direction[2] = -0.7f;
        frame.color = &out;
        CHECK_CSK(csk_vk_cmd_render(ctx, cmd, &frame));

        memset(&copy, 0, sizeof copy);
        copy.imageSubresource.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
        copy.imageSubresource.layerCount = 1;
        copy.imageExtent.width = SIZE;
        copy.imageExtent.height = SIZE;
        copy.imageExtent.depth = 1;
        vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &copy);
        to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        to_host.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        to_host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        to_host.buffer = buffer;
        to_host.size = VK_WHOLE_SIZE;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, NULL, 1,
                             &to_host, 0, NULL);
        CHECK_VK(vkEndCommandBuffer(cmd));
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd;
        CHECK_VK(vkQueueSubmit(queue, 1, &submit, fence));
        CHECK_VK(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX));
    }

    { /* every value finite, some colour not zero */
        void* mapped;
        const uint16_t* texels;
        uint32_t i, non_finite = 0, non_zero = 0;
        const uint32_t centre = (SIZE / 2 * SIZE + SIZE / 2) * 4;
        CHECK_VK(vkMapMemory(device, buffer_memory, 0, VK_WHOLE_SIZE, 0, &mapped));
        texels = (const uint16_t*)mapped;
        for (i = 0; i < SIZE * SIZE * 4; ++i) {
            const float v = from_half(texels[i]);
            if (!isfinite(v)) ++non_finite;
            else if (i % 4 != 3 && v != 0.0f) ++non_zero;
        }
        printf("one %dx%d frame: centre pixel %.4f %.4f %.4f %.4f; non-finite values %u, non-zero colour values %u\n",
               SIZE, SIZE, from_half(texels[centre]), from_half(texels[centre + 1]),
               from_half(texels[centre + 2]), from_half(texels[centre + 3]), non_finite, non_zero);
        vkUnmapMemory(device, buffer_memory);
        if (non_finite) fprintf(stderr, "FAIL: %u non-finite values\n", non_finite);
        if (!non_zero) fprintf(stderr, "FAIL: the image is all zero\n");
        passed = !non_finite && non_zero;
    }

done:
    if (device) vkDeviceWaitIdle(device);
    csk_view_destroy(view);
    csk_context_destroy(ctx);
    if (device) {
        vkDestroyFence(device, fence, NULL);
        vkDestroyCommandPool(device, pool, NULL);
        vkDestroyBuffer(device, buffer, NULL);
        vkFreeMemory(device, buffer_memory, NULL);
        vkDestroyImageView(device, image_view, NULL);
        vkDestroyImage(device, image, NULL);
        vkFreeMemory(device, image_memory, NULL);
        vkDestroyDevice(device, NULL);
    }
    if (messenger) {
        PFN_vkDestroyDebugUtilsMessengerEXT destroy = (PFN_vkDestroyDebugUtilsMessengerEXT)
            vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT");
        destroy(instance, messenger, NULL);
    }
    if (instance) vkDestroyInstance(instance, NULL);
    printf("validation messages: %u\n", validation_messages);
    if (validation_messages) passed = 0;
    printf("%s\n", passed ? "PASSED" : "FAILED");
    return passed ? 0 : 1;
}
