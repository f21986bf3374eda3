// Threads, as engines use them: two threads record two views of one context in parallel,
// each with its own command pool, 3 frames in flight and fences, while a third thread
// reads timings and memory and switches presets. Run normally (label gpu, validation with
// sync validation on) and under ThreadSanitizer (scripts/tsan.sh), where any data race
// fails the run.
#include "../gpu/gpu_environment.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

namespace {

constexpr uint32_t kWidth = 32, kHeight = 18, kFramesInFlight = 3;
constexpr uint64_t kFrames = 16;

struct Log {
    std::mutex mutex;
    std::vector<std::string> errors;
    // The reader asks for frames the views no longer (or do not yet) hold, on purpose.
    static void fn(void* user, csk_log_level level, csk_log_id id, const char* message) {
        auto& self = *static_cast<Log*>(user);
        std::lock_guard<std::mutex> lock(self.mutex);
        if (level != CSK_LOG_LEVEL_INFO && id != CSK_LOG_ID_TIMINGS_NOT_HELD) self.errors.push_back(message);
    }
};

// One thread's view: its images, pool, command buffers and fences.
struct ViewThread {
    host::HeadlessVulkan& vk;
    csk_context* context;
    std::mutex& queue_mutex;
    csk_view* view = nullptr;
    host::HostImage color;
    uint64_t timings_read = 0;
    std::vector<std::string> failures;
    std::vector<float> last_image;

    void run(double yaw_deg) {
        VkCommandPool pool = VK_NULL_HANDLE;
        VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pool_info.queueFamilyIndex = vk.queue_family();
        vkCreateCommandPool(vk.device(), &pool_info, nullptr, &pool);
        VkCommandBuffer cmds[kFramesInFlight];
        VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        alloc.commandPool = pool;
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = kFramesInFlight;
        vkAllocateCommandBuffers(vk.device(), &alloc, cmds);
        VkFence fences[kFramesInFlight];
        for (VkFence& f : fences) {
            VkFenceCreateInfo info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
            info.flags = VK_FENCE_CREATE_SIGNALED_BIT;
            vkCreateFence(vk.device(), &info, nullptr, &f);
        }
        host::FrameRequest request = gpu::small_request(kWidth, kHeight);
        request.pose.yaw_deg = yaw_deg;
        for (uint64_t n = 0; n < kFrames; ++n) {
            const uint32_t slot = uint32_t(n % kFramesInFlight);
            vkWaitForFences(vk.device(), 1, &fences[slot], VK_TRUE, UINT64_MAX);
            if (n >= kFramesInFlight) {
                csk_timings t{};
                const csk_result r = csk_view_get_frame_timings(view, n - kFramesInFlight, &t);
                if (r == CSK_SUCCESS && t.frame_index == n - kFramesInFlight) ++timings_read;
                else failures.push_back("timings of frame " + std::to_string(n - kFramesInFlight) + ": " +
                                        csk_result_to_string(r));
            }
            std::array<double, 3> camera{};
            csk_frame frame = host::describe_frame(request, uint32_t(n), &camera);
            frame.view = view;
            frame.frame_index = n;
            // Shared by the frames in flight: each frame waits for the previous one's last use.
            const bool last = n + 1 == kFrames;
            const csk_vk_image image = host::describe_image(
                color, n ? VK_IMAGE_LAYOUT_GENERAL : VK_IMAGE_LAYOUT_UNDEFINED,
                n ? VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT : VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
                last ? VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL : VK_IMAGE_LAYOUT_GENERAL,
                last ? VK_PIPELINE_STAGE_TRANSFER_BIT : VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                last ? VK_ACCESS_TRANSFER_READ_BIT : 0);
            frame.color = &image;
            vkResetCommandBuffer(cmds[slot], 0);
            VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
            vkBeginCommandBuffer(cmds[slot], &begin);
            const csk_result r = csk_vk_cmd_render(context, cmds[slot], &frame);
            vkEndCommandBuffer(cmds[slot]);
            if (r != CSK_SUCCESS) {
                failures.push_back(std::string("csk_vk_cmd_render: ") + csk_result_to_string(r));
                break;
            }
            vkResetFences(vk.device(), 1, &fences[slot]);
            VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
            submit.commandBufferCount = 1;
            submit.pCommandBuffers = &cmds[slot];
            std::lock_guard<std::mutex> lock(queue_mutex); // VkQueue is externally synchronized
            vkQueueSubmit(vk.queue(), 1, &submit, fences[slot]);
        }
        vkWaitForFences(vk.device(), kFramesInFlight, fences, VK_TRUE, UINT64_MAX);
        for (uint64_t n = kFrames - kFramesInFlight; n < kFrames; ++n) {
            csk_timings t{};
            if (csk_view_get_frame_timings(view, n, &t) == CSK_SUCCESS) ++timings_read;
            else failures.push_back("timings of frame " + std::to_string(n));
        }
        for (VkFence f : fences) vkDestroyFence(vk.device(), f, nullptr);
        vkDestroyCommandPool(vk.device(), pool, nullptr);
    }
};

TEST(Threads, TwoViewsRecordInParallelWhileAThirdThreadReads) {
    gpu::ValidationCheck validation;
    auto& vk = gpu::vulkan();
    Log log;
    csk_vk_context_create_info info = host::context_create_info(vk);
    info.frames_in_flight = kFramesInFlight;
    info.log = &Log::fn;
    info.log_user_data = &log;
    csk_context* context = nullptr;
    ASSERT_EQ(csk_vk_context_create(&info, &context), CSK_SUCCESS);

    std::mutex queue_mutex;
    ViewThread views[2] = {{vk, context, queue_mutex}, {vk, context, queue_mutex}};
    for (ViewThread& v : views) {
        csk_view_create_info view_info{};
        view_info.width = kWidth;
        view_info.height = kHeight;
        ASSERT_EQ(csk_view_create(context, &view_info, &v.view), CSK_SUCCESS);
        std::string error;
        ASSERT_TRUE(vk.create_image(kWidth, kHeight, VK_FORMAT_R32G32B32A32_SFLOAT,
                                    VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, &v.color, &error))
            << error;
    }

    // The reader: timings of both views, memory, settings (preset switches keep the seed).
    std::atomic<bool> done{false};
    std::atomic<uint64_t> reads{0};
    std::thread reader([&] {
        csk_settings high{}, low{};
        csk_settings_default(CSK_PRESET_HIGH, &high);
        csk_settings_default(CSK_PRESET_LOW, &low);
        for (uint64_t i = 0; !done.load(); ++i) {
            csk_timings t{};
            for (ViewThread& v : views) {
                csk_view_get_timings(v.view, &t);
                csk_view_get_frame_timings(v.view, i % kFrames, &t);
            }
            csk_memory_usage usage{};
            csk_get_memory_usage(context, &usage);
            csk_settings current{};
            csk_get_settings(context, &current);
            if (i % 64 == 0) csk_set_settings(context, (i / 64) % 2 ? &low : &high);
            reads += 1;
            std::this_thread::yield();
        }
    });
    std::thread a([&] { views[0].run(0.0); });
    std::thread b([&] { views[1].run(120.0); });
    a.join();
    b.join();
    done = true;
    reader.join();

    for (ViewThread& v : views) {
        for (const auto& f : v.failures) ADD_FAILURE() << f;
        EXPECT_EQ(v.timings_read, kFrames) << "every frame's timings, read by the recording thread";
        std::string error;
        ASSERT_TRUE(vk.read_rgba32f(v.color, &v.last_image, &error)) << error;
        size_t lit = 0, bad = 0;
        for (float x : v.last_image) {
            if (!std::isfinite(x) || x < 0.0f) ++bad;
            if (x > 0.0f) ++lit;
        }
        EXPECT_EQ(bad, 0u);
        EXPECT_GT(lit, v.last_image.size() / 2);
        csk_view_destroy(v.view);
        vk.destroy_image(v.color);
    }
    EXPECT_GT(reads.load(), 0u);
    for (const auto& e : log.errors) ADD_FAILURE() << "cloudsky: " << e;
    std::printf("2 views x %llu frames recorded in parallel, %llu reader iterations, 0 errors\n",
                static_cast<unsigned long long>(kFrames), static_cast<unsigned long long>(reads.load()));
    csk_context_destroy(context);
}

} // namespace
