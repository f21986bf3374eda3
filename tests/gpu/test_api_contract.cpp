// The integration contract of C API 0.2, each rule tried as a host would (lavapipe, the
// validation layer with synchronization validation on): initialisation outside the frame
// and dropped command buffers, zeroed settings, RGBA8 cloud images, timings of every frame
// with 3 in flight, resizing, versions, and device memory through the host.
#include "gpu_environment.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Relative RMSE of two RGBA float images over RGB.
double relative_rmse(const std::vector<float>& a, const std::vector<float>& b) {
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < a.size(); ++i) {
        if (i % 4 == 3) continue;
        num += double(a[i] - b[i]) * double(a[i] - b[i]);
        den += double(b[i]) * double(b[i]);
    }
    return std::sqrt(num / std::max(den, 1e-30));
}

// A host with its own command buffers, written like an engine's: it records, submits,
// drops and waits exactly as each test says. Images are RGBA32F (colour) and `cloud_format`
// (cloud), both left in TRANSFER_SRC_OPTIMAL after every frame, and read back on request.
class RawHost {
  public:
    struct Options {
        uint32_t width = 48, height = 27;
        uint32_t frames_in_flight = 2;
        const csk_settings* settings = nullptr;
        const csk_vk_memory_callbacks* memory = nullptr;
        VkFormat cloud_format = VK_FORMAT_R32G32B32A32_SFLOAT;
        uint32_t frames_kept = 0; // csk_view_timings_create_info's, when nonzero
    };

    explicit RawHost(const Options& options) : vk_(gpu::vulkan()), options_(options) {
        csk_vk_context_create_info info = host::context_create_info(vk_);
        info.frames_in_flight = options.frames_in_flight;
        // Unless a test says otherwise: `high` with every pixel marched every frame, so that
        // a frame's image does not depend on the frames before it (the temporal tests are
        // in test_temporal.cpp).
        csk_settings_default(CSK_PRESET_HIGH, &standalone_);
        standalone_.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF;
        info.settings = options.settings ? options.settings : &standalone_;
        info.memory_callbacks = options.memory;
        info.log = &RawHost::on_log;
        info.log_user_data = this;
        result_ = csk_vk_context_create(&info, &context_);
        if (result_ != CSK_SUCCESS) return;
        csk_view_create_info view_info{};
        view_info.width = options.width;
        view_info.height = options.height;
        csk_view_timings_create_info timings_info{CSK_STRUCTURE_TYPE_VIEW_TIMINGS_CREATE_INFO, nullptr,
                                                  options.frames_kept};
        if (options.frames_kept) view_info.next = &timings_info;
        result_ = csk_view_create(context_, &view_info, &view_);
        std::string error;
        const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        EXPECT_TRUE(vk_.create_image(options.width, options.height, VK_FORMAT_R32G32B32A32_SFLOAT, usage, &color_, &error))
            << error;
        EXPECT_TRUE(vk_.create_image(options.width, options.height, options.cloud_format, usage, &cloud_, &error))
            << error;
    }
    ~RawHost() {
        vkDeviceWaitIdle(vk_.device());
        csk_view_destroy(view_);
        csk_context_destroy(context_);
        if (color_.image) vk_.destroy_image(color_);
        if (cloud_.image) vk_.destroy_image(cloud_);
    }
    RawHost(const RawHost&) = delete;
    RawHost& operator=(const RawHost&) = delete;

    csk_result created() const { return result_; }
    csk_context* context() const { return context_; }
    csk_view* view() const { return view_; }
    const std::vector<std::pair<csk_log_id, std::string>>& log() const { return log_; }

    VkCommandBuffer begin() {
        VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        alloc.commandPool = vk_.command_pool();
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = 1;
        VkCommandBuffer cmd = VK_NULL_HANDLE;
        EXPECT_EQ(vkAllocateCommandBuffers(vk_.device(), &alloc, &cmd), VK_SUCCESS);
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        vkBeginCommandBuffer(cmd, &begin);
        return cmd;
    }

    // Frame `frame_index` of the test view: the picture of frame 0 of gpu::small_request
    // (with jitter on, the march's offsets follow the index).
    // `sun_elevation_deg` < -90: the request's own sun.
    csk_result record(VkCommandBuffer cmd, uint64_t frame_index, bool with_cloud = true,
                      double sun_elevation_deg = -100.0, uint32_t flags = 0) {
        host::FrameRequest request = gpu::small_request(options_.width, options_.height);
        if (sun_elevation_deg >= -90.0) request.sun_elevation_deg = sun_elevation_deg;
        std::array<double, 3> camera{};
        csk_frame frame = host::describe_frame(request, 0, &camera);
        frame.view = view_;
        frame.frame_index = frame_index;
        // Submitted frames left the images TRANSFER_SRC and a read (the copy) may follow.
        const VkImageLayout before = used_ ? VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL : VK_IMAGE_LAYOUT_UNDEFINED;
        const VkPipelineStageFlags stage = used_ ? VK_PIPELINE_STAGE_TRANSFER_BIT : VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT;
        const csk_vk_image color = host::describe_image(color_, before, stage, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                                        VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
        const csk_vk_image cloud = host::describe_image(cloud_, before, stage, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                                        VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
        frame.color = &color;
        frame.cloud = with_cloud ? &cloud : nullptr;
        frame.flags = flags;
        return csk_vk_cmd_render(context_, cmd, &frame);
    }

    // Ends, submits and waits; the images' state is then the one the frames leave.
    void submit_and_wait(VkCommandBuffer cmd, bool carried_a_frame = true) {
        vkEndCommandBuffer(cmd);
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd;
        EXPECT_EQ(vkQueueSubmit(vk_.queue(), 1, &submit, VK_NULL_HANDLE), VK_SUCCESS);
        vkQueueWaitIdle(vk_.queue());
        vkFreeCommandBuffers(vk_.device(), vk_.command_pool(), 1, &cmd);
        if (carried_a_frame) used_ = true;
    }
    // Submits without waiting: with no fence the caller waits with wait_idle, which frees
    // the command buffer; with a fence the caller waits for it and frees the buffer.
    void submit(VkCommandBuffer cmd, VkFence fence = VK_NULL_HANDLE, bool carried_a_frame = true) {
        vkEndCommandBuffer(cmd);
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd;
        EXPECT_EQ(vkQueueSubmit(vk_.queue(), 1, &submit, fence), VK_SUCCESS);
        if (!fence) pending_.push_back(cmd);
        if (carried_a_frame) used_ = true; // later frames follow this one's state
    }
    void wait_idle() {
        vkQueueWaitIdle(vk_.queue());
        for (VkCommandBuffer cmd : pending_) vkFreeCommandBuffers(vk_.device(), vk_.command_pool(), 1, &cmd);
        pending_.clear();
    }
    // The host gives up on a recorded command buffer: it is never submitted.
    void drop(VkCommandBuffer cmd) {
        vkEndCommandBuffer(cmd);
        vkFreeCommandBuffers(vk_.device(), vk_.command_pool(), 1, &cmd);
    }

    std::vector<float> color() {
        std::vector<float> pixels;
        std::string error;
        EXPECT_TRUE(vk_.read_rgba32f(color_, &pixels, &error)) << error;
        return pixels;
    }
    // The cloud image as floats, whatever its format (RGBA8 is converted from 0..255).
    std::vector<float> cloud() {
        if (options_.cloud_format == VK_FORMAT_R32G32B32A32_SFLOAT) {
            std::vector<float> pixels;
            std::string error;
            EXPECT_TRUE(vk_.read_rgba32f(cloud_, &pixels, &error)) << error;
            return pixels;
        }
        return read_rgba8(cloud_);
    }

    // The GPU time of the pass `name` of `frame_index` (-1 if it was not timed).
    double pass_ms(uint64_t frame_index, const char* name) {
        csk_timings t{};
        EXPECT_EQ(csk_view_get_frame_timings(view_, frame_index, &t), CSK_SUCCESS);
        for (uint32_t p = 0; p < t.pass_count; ++p)
            if (std::strcmp(t.passes[p].name, name) == 0) return t.passes[p].gpu_ms;
        return -1.0;
    }

    // The pass names the GPU timed for `frame_index`.
    std::vector<std::string> passes(uint64_t frame_index) {
        csk_timings t{};
        EXPECT_EQ(csk_view_get_frame_timings(view_, frame_index, &t), CSK_SUCCESS);
        std::vector<std::string> names;
        for (uint32_t p = 0; p < t.pass_count; ++p) names.push_back(t.passes[p].name);
        return names;
    }

  private:
    static void on_log(void* user, csk_log_level level, csk_log_id id, const char* message) {
        if (level != CSK_LOG_LEVEL_INFO) static_cast<RawHost*>(user)->log_.emplace_back(id, message);
    }

    std::vector<float> read_rgba8(const host::HostImage& image) {
        std::vector<uint8_t> bytes;
        std::string error;
        EXPECT_TRUE(vk_.read_bytes(image, 4, &bytes, &error)) << error;
        std::vector<float> pixels(bytes.size());
        for (size_t i = 0; i < bytes.size(); ++i) pixels[i] = float(bytes[i]) / 255.0f;
        return pixels;
    }

    host::HeadlessVulkan& vk_;
    Options options_;
    csk_settings standalone_{};
    csk_result result_ = CSK_SUCCESS;
    csk_context* context_ = nullptr;
    csk_view* view_ = nullptr;
    host::HostImage color_, cloud_;
    bool used_ = false; // a submitted frame has written the images
    std::vector<VkCommandBuffer> pending_;
    std::vector<std::pair<csk_log_id, std::string>> log_;
};

bool has(const std::vector<std::string>& names, const char* name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

// Frames in flight as an engine keeps them: a command buffer and a fence per slot, the
// slot's fence waited for before the slot is recorded again.
class FrameRing {
  public:
    FrameRing(RawHost& host, uint32_t slots) : vk_(gpu::vulkan()), host_(host), slots_(slots) {
        for (uint32_t s = 0; s < slots_; ++s) {
            VkFenceCreateInfo info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
            info.flags = VK_FENCE_CREATE_SIGNALED_BIT;
            vkCreateFence(vk_.device(), &info, nullptr, &fences_[s]);
        }
    }
    ~FrameRing() {
        vkQueueWaitIdle(vk_.queue());
        for (uint32_t s = 0; s < slots_; ++s) {
            if (cmds_[s]) vkFreeCommandBuffers(vk_.device(), vk_.command_pool(), 1, &cmds_[s]);
            vkDestroyFence(vk_.device(), fences_[s], nullptr);
        }
    }
    FrameRing(const FrameRing&) = delete;
    FrameRing& operator=(const FrameRing&) = delete;

    // Waits until the GPU has finished the frame that last used frame n's slot; then a new
    // command buffer, recording, for frame n.
    VkCommandBuffer begin(uint64_t n) {
        const uint32_t s = uint32_t(n % slots_);
        vkWaitForFences(vk_.device(), 1, &fences_[s], VK_TRUE, UINT64_MAX);
        if (cmds_[s]) vkFreeCommandBuffers(vk_.device(), vk_.command_pool(), 1, &cmds_[s]);
        cmds_[s] = host_.begin();
        return cmds_[s];
    }
    // Submits frame n's command buffer with its slot's fence; `wait`: and waits for it.
    void submit(uint64_t n, bool wait = false) {
        const uint32_t s = uint32_t(n % slots_);
        vkResetFences(vk_.device(), 1, &fences_[s]);
        host_.submit(cmds_[s], fences_[s]);
        if (wait) vkWaitForFences(vk_.device(), 1, &fences_[s], VK_TRUE, UINT64_MAX);
    }

  private:
    host::HeadlessVulkan& vk_;
    RawHost& host_;
    uint32_t slots_;
    VkFence fences_[8] = {};
    VkCommandBuffer cmds_[8] = {};
};

// The same frame rendered by a host that did nothing unusual: frame 0, then frame 1.
std::vector<float> clean_frame_1() {
    RawHost clean({});
    VkCommandBuffer cmd = clean.begin();
    EXPECT_EQ(clean.record(cmd, 0), CSK_SUCCESS);
    clean.submit_and_wait(cmd);
    cmd = clean.begin();
    EXPECT_EQ(clean.record(cmd, 1), CSK_SUCCESS);
    clean.submit_and_wait(cmd);
    return clean.color();
}

TEST(Initialisation, DroppedFrameIsFollowedByAGoodFrame) {
    gpu::ValidationCheck validation;
    const std::vector<float> reference = clean_frame_1();
    RawHost host({});
    VkCommandBuffer cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 0), CSK_SUCCESS); // carries the noise generation...
    host.drop(cmd);                              // ...which never reaches the GPU
    cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 1), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    EXPECT_TRUE(has(host.passes(1), "noise")) << "the frame after a dropped one generates again";
    EXPECT_LT(relative_rmse(host.color(), reference), 1e-6) << "no garbage from the dropped frame";
    // Once a recording of the generation has run, later frames do not repeat it.
    cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 2), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    EXPECT_EQ(host.passes(2), (std::vector<std::string>{"sky", "clouds"}));
}

// The view's sky-view LUT and aerial volume are kept while their inputs stay put, and are
// recomputed when the sun moves, also after a dropped frame that would have recomputed them.
TEST(SkyTables, KeptWhileTheSunStaysAndRecomputedWhenItMoves) {
    gpu::ValidationCheck validation;
    constexpr double kLowSun = 8.0; // the request's own sun is at 25 degrees
    // Without jitter a frame's image does not depend on its index, so frames compare exactly.
    csk_settings settings;
    csk_settings_default(CSK_PRESET_HIGH, &settings);
    settings.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF;
    settings.jitter = CSK_TOGGLE_OFF;
    RawHost::Options options;
    options.settings = &settings;
    std::vector<float> low_sun_reference;
    {
        RawHost clean(options);
        VkCommandBuffer cmd = clean.begin();
        ASSERT_EQ(clean.record(cmd, 0, true, kLowSun), CSK_SUCCESS);
        clean.submit_and_wait(cmd);
        low_sun_reference = clean.color();
    }
    RawHost host(options);
    uint64_t index = 0;
    auto render = [&](double sun) {
        VkCommandBuffer cmd = host.begin();
        EXPECT_EQ(host.record(cmd, index, true, sun), CSK_SUCCESS);
        host.submit_and_wait(cmd);
        return index++;
    };
    const uint64_t first = render(-100.0);
    const std::vector<float> own_sun = host.color();
    ASSERT_GT(relative_rmse(own_sun, low_sun_reference), 0.05) << "the two suns must give different images";
    const uint64_t kept = render(-100.0);
    EXPECT_EQ(relative_rmse(host.color(), own_sun), 0.0) << "kept tables give the same image";
    // On lavapipe computing the tables takes milliseconds; keeping them, only the timestamps.
    const double computed_ms = host.pass_ms(first, "sky"), kept_ms = host.pass_ms(kept, "sky");
    ASSERT_GT(computed_ms, 0.0);
    EXPECT_LT(kept_ms, 0.25 * computed_ms) << "computed " << computed_ms << " ms, kept " << kept_ms << " ms";

    // A frame with the low sun is recorded, then dropped: its tables never reach the GPU.
    VkCommandBuffer cmd = host.begin();
    ASSERT_EQ(host.record(cmd, index++, true, kLowSun), CSK_SUCCESS);
    host.drop(cmd);
    const uint64_t after_drop = render(kLowSun);
    EXPECT_EQ(relative_rmse(host.color(), low_sun_reference), 0.0) << "no tables of the old sun after a drop";
    EXPECT_GT(host.pass_ms(after_drop, "sky"), 0.25 * computed_ms) << "recomputed after the dropped frame";
    render(kLowSun);
    EXPECT_EQ(relative_rmse(host.color(), low_sun_reference), 0.0);
    render(-100.0);
    EXPECT_EQ(relative_rmse(host.color(), own_sun), 0.0) << "back to the first sun";
}

TEST(Initialisation, PrepareAtLoadTimeTakesGenerationOutOfTheFirstFrame) {
    gpu::ValidationCheck validation;
    const std::vector<float> reference = clean_frame_1();

    // Without prepare: the first frame carries the generation.
    RawHost implicit({});
    auto start = std::chrono::steady_clock::now();
    VkCommandBuffer cmd = implicit.begin();
    ASSERT_EQ(implicit.record(cmd, 0), CSK_SUCCESS);
    implicit.submit_and_wait(cmd);
    const double implicit_first = seconds_since(start);
    EXPECT_TRUE(has(implicit.passes(0), "noise"));

    // With prepare, submitted and waited for at load time.
    RawHost prepared({});
    start = std::chrono::steady_clock::now();
    cmd = prepared.begin();
    ASSERT_EQ(csk_vk_cmd_prepare(prepared.context(), cmd), CSK_SUCCESS);
    prepared.submit_and_wait(cmd, false);
    const double prepare_time = seconds_since(start);
    start = std::chrono::steady_clock::now();
    cmd = prepared.begin();
    ASSERT_EQ(prepared.record(cmd, 1), CSK_SUCCESS);
    prepared.submit_and_wait(cmd);
    const double prepared_first = seconds_since(start);
    EXPECT_EQ(prepared.passes(1), (std::vector<std::string>{"sky", "clouds"})) << "nothing left to generate";
    EXPECT_LT(relative_rmse(prepared.color(), reference), 1e-6);
    csk_timings prepare_timings{};
    ASSERT_EQ(csk_get_prepare_timings(prepared.context(), &prepare_timings), CSK_SUCCESS);
    ASSERT_EQ(prepare_timings.pass_count, 3u);
    EXPECT_STREQ(prepare_timings.passes[0].name, "noise");
    EXPECT_STREQ(prepare_timings.passes[1].name, "weather");
    EXPECT_STREQ(prepare_timings.passes[2].name, "sky_tables");
    // A second prepare has nothing to do: it records nothing (the command buffer stays empty).
    cmd = prepared.begin();
    EXPECT_EQ(csk_vk_cmd_prepare(prepared.context(), cmd), CSK_SUCCESS);
    prepared.submit_and_wait(cmd, false);
    // (No assertion on the wall times: on a GPU both are a few milliseconds of noise.)
    std::printf("prepare (submit + wait): %.0f ms; first frame %dx%d: %.0f ms with the generation in it, %.0f ms "
                "after prepare (wall clock; GPU: noise %.1f ms, weather %.1f ms)\n",
                prepare_time * 1e3, 48, 27, implicit_first * 1e3, prepared_first * 1e3,
                prepare_timings.passes[0].gpu_ms, prepare_timings.passes[1].gpu_ms);
}

TEST(Initialisation, DroppedPrepareIsRecordedAgainByTheFrame) {
    gpu::ValidationCheck validation;
    const std::vector<float> reference = clean_frame_1();
    RawHost host({});
    VkCommandBuffer cmd = host.begin();
    ASSERT_EQ(csk_vk_cmd_prepare(host.context(), cmd), CSK_SUCCESS);
    host.drop(cmd);
    cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 1), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    EXPECT_TRUE(has(host.passes(1), "noise"));
    EXPECT_LT(relative_rmse(host.color(), reference), 1e-6);
}

// The header allows csk_vk_cmd_prepare at the top of a frame's own command buffer: the frame
// after it in the same command buffer is free of hazards (synchronization validation: the
// generations' layout transitions wait for the earlier writes) and renders the clean image;
// with CSK_FRAME_AFTER_PREPARE it records no second generation, and a drop of the two
// together leaves the next frame to generate.
TEST(Initialisation, PrepareAndFrameInOneCommandBufferGenerateOnce) {
    gpu::ValidationCheck validation;
    const std::vector<float> reference = clean_frame_1();
    {
        RawHost host({});
        VkCommandBuffer cmd = host.begin();
        ASSERT_EQ(csk_vk_cmd_prepare(host.context(), cmd), CSK_SUCCESS);
        ASSERT_EQ(host.record(cmd, 1), CSK_SUCCESS); // without the flag: generates again
        host.submit_and_wait(cmd);
        EXPECT_TRUE(has(host.passes(1), "noise"));
        EXPECT_LT(relative_rmse(host.color(), reference), 1e-6);
        cmd = host.begin();
        ASSERT_EQ(host.record(cmd, 2), CSK_SUCCESS);
        host.submit_and_wait(cmd);
        EXPECT_EQ(host.passes(2), (std::vector<std::string>{"sky", "clouds"})) << "generated once the GPU ran it";
    }
    RawHost host({});
    VkCommandBuffer other = host.begin();
    EXPECT_EQ(host.record(other, 0, true, -100.0, CSK_FRAME_AFTER_PREPARE), CSK_ERROR_INVALID_STATE)
        << "no prepare was recorded into this command buffer";
    ASSERT_FALSE(host.log().empty());
    EXPECT_EQ(host.log().back().first, CSK_LOG_ID_NOT_AFTER_PREPARE);
    host.drop(other);
    // Prepare + flagged frame, dropped together: the next frame generates.
    VkCommandBuffer cmd = host.begin();
    ASSERT_EQ(csk_vk_cmd_prepare(host.context(), cmd), CSK_SUCCESS);
    ASSERT_EQ(host.record(cmd, 0, true, -100.0, CSK_FRAME_AFTER_PREPARE), CSK_SUCCESS);
    host.drop(cmd);
    cmd = host.begin();
    ASSERT_EQ(csk_vk_cmd_prepare(host.context(), cmd), CSK_SUCCESS) << "records the generation again";
    ASSERT_EQ(host.record(cmd, 1, true, -100.0, CSK_FRAME_AFTER_PREPARE | CSK_FRAME_RESET_HISTORY), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    EXPECT_EQ(host.passes(1), (std::vector<std::string>{"sky", "clouds"})) << "the prepare's generation, once";
    EXPECT_LT(relative_rmse(host.color(), reference), 1e-6) << "no garbage from the dropped pair";
    csk_timings prepared{};
    ASSERT_EQ(csk_get_prepare_timings(host.context(), &prepared), CSK_SUCCESS);
    EXPECT_STREQ(prepared.passes[0].name, "noise") << "the generation ran in the prepare";
    EXPECT_EQ(host.log().size(), 1u) << "the one refusal";
}

TEST(Initialisation, PrepareSubmittedLetsFramesSkipTheRepeat) {
    gpu::ValidationCheck validation;
    const std::vector<float> reference = clean_frame_1();
    RawHost host({});
    VkCommandBuffer prepare = host.begin();
    ASSERT_EQ(csk_vk_cmd_prepare(host.context(), prepare), CSK_SUCCESS);
    host.submit(prepare, VK_NULL_HANDLE, false); // not waited for
    EXPECT_EQ(csk_vk_prepare_submitted(host.context()), CSK_SUCCESS);
    VkCommandBuffer cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 1), CSK_SUCCESS);
    host.submit(cmd);
    host.wait_idle();
    EXPECT_EQ(host.passes(1), (std::vector<std::string>{"sky", "clouds"}));
    EXPECT_LT(relative_rmse(host.color(), reference), 1e-6);
    EXPECT_EQ(csk_vk_prepare_submitted(nullptr), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_vk_cmd_prepare(host.context(), VK_NULL_HANDLE), CSK_ERROR_INVALID_ARGUMENT);
}

TEST(Initialisation, PresetSwitchKeepingTheSeedRegeneratesNothing) {
    gpu::ValidationCheck validation;
    RawHost host({});
    VkCommandBuffer cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 0), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    csk_settings low{};
    csk_settings_default(CSK_PRESET_LOW, &low);
    ASSERT_EQ(csk_set_settings(host.context(), &low), CSK_SUCCESS);
    cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 1), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    EXPECT_FALSE(has(host.passes(1), "noise")) << "the same seed is the same noise";
    low.seed = 7;
    ASSERT_EQ(csk_set_settings(host.context(), &low), CSK_SUCCESS);
    cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 2), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    EXPECT_TRUE(has(host.passes(2), "noise")) << "a new seed is new noise";
}

TEST(Settings, ZeroedStructRendersLikeThePresetDefaults) {
    gpu::ValidationCheck validation;
    csk_settings zeroed{};
    zeroed.preset = CSK_PRESET_MEDIUM;
    csk_settings medium{};
    csk_settings_default(CSK_PRESET_MEDIUM, &medium);
    RawHost a({48, 27, 2, &zeroed}), b({48, 27, 2, &medium});
    for (RawHost* host : {&a, &b}) {
        VkCommandBuffer cmd = host->begin();
        ASSERT_EQ(host->record(cmd, 0), CSK_SUCCESS);
        host->submit_and_wait(cmd);
    }
    const std::vector<float> image = a.color(), expected = b.color();
    EXPECT_EQ(relative_rmse(image, expected), 0.0);
    double cloud = 0.0;
    for (float v : a.cloud()) cloud += v;
    EXPECT_GT(cloud, 0.0) << "the zeroed request shows clouds, not a black empty sky";
}

TEST(Images, Rgba8CloudImageHoldsTheOpacity) {
    gpu::ValidationCheck validation;
    RawHost rgba8({48, 27, 2, nullptr, nullptr, VK_FORMAT_R8G8B8A8_UNORM});
    RawHost rgba32({48, 27, 2});
    for (RawHost* host : {&rgba8, &rgba32}) {
        VkCommandBuffer cmd = host->begin();
        ASSERT_EQ(host->record(cmd, 0), CSK_SUCCESS);
        host->submit_and_wait(cmd);
    }
    const std::vector<float> a = rgba8.cloud(), b = rgba32.cloud();
    ASSERT_EQ(a.size(), b.size());
    double worst = 0.0, mean_opacity = 0.0;
    for (size_t i = 3; i < a.size(); i += 4) {
        worst = std::max(worst, std::fabs(double(a[i]) - double(b[i])));
        mean_opacity += b[i];
    }
    EXPECT_GT(mean_opacity, 0.0);
    EXPECT_LE(worst, 1.0 / 255.0 + 1e-6) << "8-bit opacity is the float opacity to within one step";
}

TEST(Timings, EveryFrameIsReadableWithThreeInFlight) {
    gpu::ValidationCheck validation;
    auto& vk = gpu::vulkan();
    RawHost host({48, 27, 3});
    FrameRing ring(host, 3);
    std::set<uint64_t> read;
    const uint64_t frames = 12;
    for (uint64_t n = 0; n < frames; ++n) {
        VkCommandBuffer cmd = ring.begin(n);
        if (n >= 3) { // the frame that used this slot has finished: its timings are there
            csk_timings t{};
            ASSERT_EQ(csk_view_get_frame_timings(host.view(), n - 3, &t), CSK_SUCCESS) << "frame " << n - 3;
            EXPECT_EQ(t.frame_index, n - 3);
            EXPECT_GT(t.total_gpu_ms, 0.0);
            read.insert(t.frame_index);
        }
        ASSERT_EQ(host.record(cmd, n), CSK_SUCCESS);
        csk_timings early{};
        EXPECT_EQ(csk_view_get_frame_timings(host.view(), n, &early), CSK_NOT_READY) << "recorded, not submitted";
        ring.submit(n);
    }
    vkQueueWaitIdle(vk.queue());
    for (uint64_t n = frames - 3; n < frames; ++n) {
        csk_timings t{};
        ASSERT_EQ(csk_view_get_frame_timings(host.view(), n, &t), CSK_SUCCESS);
        read.insert(t.frame_index);
    }
    EXPECT_EQ(read.size(), frames) << "every frame's timings were read";
    csk_timings t{};
    // Kept after their queries were reused (64 frames by default), each read again alike.
    ASSERT_EQ(csk_view_get_frame_timings(host.view(), 2, &t), CSK_SUCCESS) << "kept after its slot was reused";
    EXPECT_EQ(t.frame_index, 2u);
    EXPECT_EQ(csk_view_get_frame_timings(host.view(), 99, &t), CSK_NOT_READY) << "not recorded yet";
    EXPECT_TRUE(host.log().empty()) << "reading timings logs nothing";
    EXPECT_EQ(csk_view_get_timings(host.view(), &t), CSK_SUCCESS);
    EXPECT_EQ(t.frame_index, frames - 1) << "the newest finished frame";
}

// A reader thread polls every frame's timings while the host records with 3 in flight: it
// gets each one (the view keeps the last frames_kept), and an answer without a log for those
// it cannot have (dropped, or older than the window).
TEST(Timings, AReaderThreadGetsEveryFrameOfItsWindow) {
    gpu::ValidationCheck validation;
    auto& vk = gpu::vulkan();
    constexpr uint32_t kInFlight = 3, kKept = 16;
    constexpr uint64_t kFrames = 1000;
    RawHost host({16, 9, kInFlight, nullptr, nullptr, VK_FORMAT_R32G32B32A32_SFLOAT, kKept});
    ASSERT_EQ(host.created(), CSK_SUCCESS);
    std::atomic<uint64_t> got{0}, missed{0}, polls{0};
    std::thread reader([&] {
        for (uint64_t n = 0; n < kFrames;) {
            csk_timings t{};
            const csk_result r = csk_view_get_frame_timings(host.view(), n, &t);
            polls.fetch_add(1);
            if (r == CSK_SUCCESS) {
                if (t.frame_index == n && t.total_gpu_ms > 0.0) got.fetch_add(1);
                ++n;
            } else if (r == CSK_NOT_AVAILABLE) {
                missed.fetch_add(1);
                ++n;
            } else {
                EXPECT_EQ(r, CSK_NOT_READY);
                std::this_thread::yield();
            }
        }
    });
    {
        FrameRing ring(host, kInFlight);
        for (uint64_t n = 0; n < kFrames; ++n) {
            ASSERT_EQ(host.record(ring.begin(n), n, false), CSK_SUCCESS);
            ring.submit(n);
        }
    }
    reader.join();
    vkQueueWaitIdle(vk.queue());
    std::printf("reader thread: %llu of %llu frames read, %llu not available, %llu calls\n",
                static_cast<unsigned long long>(got.load()), static_cast<unsigned long long>(kFrames),
                static_cast<unsigned long long>(missed.load()), static_cast<unsigned long long>(polls.load()));
    EXPECT_EQ(got.load(), kFrames) << "every frame, read within its window";

    // Outside the window, and a dropped frame: CSK_NOT_AVAILABLE, not logged.
    csk_timings t{};
    EXPECT_EQ(csk_view_get_frame_timings(host.view(), kFrames - 1, &t), CSK_SUCCESS);
    EXPECT_EQ(csk_view_get_frame_timings(host.view(), kFrames - kKept - 1, &t), CSK_NOT_AVAILABLE) << "window passed";
    VkCommandBuffer dropped = host.begin();
    ASSERT_EQ(host.record(dropped, kFrames, false), CSK_SUCCESS);
    host.drop(dropped);
    EXPECT_EQ(csk_view_get_frame_timings(host.view(), kFrames, &t), CSK_NOT_READY) << "recorded, never finished";
    for (uint64_t n = kFrames + 1; n <= kFrames + kInFlight; ++n) {
        VkCommandBuffer cmd = host.begin();
        // The frame after a dropped one says so (CSK_FRAME_RESET_HISTORY).
        ASSERT_EQ(host.record(cmd, n, false, -100.0, n == kFrames + 1 ? CSK_FRAME_RESET_HISTORY : 0u), CSK_SUCCESS);
        host.submit_and_wait(cmd);
    }
    EXPECT_EQ(csk_view_get_frame_timings(host.view(), kFrames, &t), CSK_NOT_AVAILABLE) << "its queries were reused";
    EXPECT_EQ(csk_view_get_frame_timings(host.view(), kFrames + 2, &t), CSK_SUCCESS);
    EXPECT_TRUE(host.log().empty()) << "reading timings logs nothing";
}

// A frame's image is a function of the calls alone: a temporal run recorded three frames
// ahead of the GPU, under CPU load, equals bit for bit one that waits for every frame (in
// 0.4.0 a frame recorded before the GPU had run its predecessor ignored the history).
TEST(Determinism, TemporalFramesDoNotDependOnHowFarTheGpuHasGot) {
    gpu::ValidationCheck validation;
    csk_settings temporal;
    csk_settings_default(CSK_PRESET_HIGH, &temporal); // the 1/16 pattern with its history
    constexpr uint32_t kInFlight = 3;
    constexpr uint64_t kFrames = 7;
    auto run = [&](bool wait_each_frame) {
        RawHost host({48, 27, kInFlight, &temporal});
        EXPECT_EQ(host.created(), CSK_SUCCESS);
        {
            FrameRing ring(host, kInFlight);
            for (uint64_t n = 0; n < kFrames; ++n) {
                EXPECT_EQ(host.record(ring.begin(n), n), CSK_SUCCESS);
                ring.submit(n, wait_each_frame);
            }
        } // waits for the GPU
        return std::make_pair(host.color(), host.cloud());
    };
    const auto waited = run(true);
    std::atomic<bool> stop{false};
    std::vector<std::thread> load;
    for (int i = 0; i < 2; ++i)
        load.emplace_back([&] {
            volatile double x = 1.0;
            while (!stop.load()) x = x * 1.0000001 + 1e-9;
        });
    const auto ahead = run(false);
    stop = true;
    for (std::thread& t : load) t.join();
    EXPECT_EQ(relative_rmse(ahead.first, waited.first), 0.0) << "colour";
    EXPECT_TRUE(ahead.second == waited.second) << "cloud image, bit for bit";
    double cloud = 0.0;
    for (float v : waited.second) cloud += v;
    EXPECT_GT(cloud, 0.0);
}

// Two frames of one view that share a per-frame slot (frames_in_flight apart) cannot share a
// command buffer: the second is refused before it touches the first's descriptor sets. The
// same command buffer handle is fine once that frame has run, or after a drop the host reports.
TEST(Views, TwoFramesOfOneSlotInOneCommandBufferAreRefused) {
    gpu::ValidationCheck validation;
    RawHost host({48, 27, 2});
    VkCommandBuffer cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 0), CSK_SUCCESS);
    ASSERT_EQ(host.record(cmd, 1), CSK_SUCCESS) << "another slot: fine in one command buffer";
    EXPECT_EQ(host.record(cmd, 2), CSK_ERROR_INVALID_STATE) << "slot 0 again, frame 0 not run";
    ASSERT_FALSE(host.log().empty());
    EXPECT_EQ(host.log().back().first, CSK_LOG_ID_FRAME_SLOT_IN_USE);
    host.submit_and_wait(cmd);
    cmd = host.begin();
    EXPECT_EQ(host.record(cmd, 2), CSK_SUCCESS) << "frame 0 has run";
    host.drop(cmd);
    cmd = host.begin(); // may be the dropped handle again
    EXPECT_EQ(host.record(cmd, 4, true, -100.0, CSK_FRAME_RESET_HISTORY), CSK_SUCCESS) << "after a reported drop";
    EXPECT_EQ(host.record(cmd, 5), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    EXPECT_EQ(host.log().size(), 1u) << "one refusal, nothing else";
}

TEST(Views, ResizeChangesTheSizeFramesMustHave) {
    gpu::ValidationCheck validation;
    RawHost host({48, 27});
    VkCommandBuffer cmd = host.begin();
    ASSERT_EQ(host.record(cmd, 0), CSK_SUCCESS);
    host.submit_and_wait(cmd);
    ASSERT_EQ(csk_view_resize(host.view(), 32, 18), CSK_SUCCESS);
    cmd = host.begin();
    EXPECT_EQ(host.record(cmd, 1), CSK_ERROR_SIZE_MISMATCH) << "48x27 images no longer fit";
    EXPECT_EQ(host.log().back().first, CSK_LOG_ID_IMAGE_SIZE_MISMATCH);
    host.drop(cmd);
    EXPECT_EQ(csk_view_resize(host.view(), 0, 18), CSK_ERROR_SIZE_MISMATCH);
    EXPECT_EQ(csk_view_resize(host.view(), 32, 16385), CSK_ERROR_SIZE_MISMATCH);
    EXPECT_EQ(csk_view_resize(nullptr, 32, 18), CSK_ERROR_INVALID_ARGUMENT);
    ASSERT_EQ(csk_view_resize(host.view(), 48, 27), CSK_SUCCESS);
    cmd = host.begin();
    EXPECT_EQ(host.record(cmd, 2), CSK_SUCCESS);
    host.submit_and_wait(cmd);
}

TEST(Versions, HeadersOfAnotherMinorAreRefusedBeforeOne) {
    const struct {
        uint32_t version;
        csk_result expected;
    } cases[] = {
        {CSK_HEADER_VERSION, CSK_SUCCESS},
        {CSK_MAKE_VERSION(CSK_HEADER_VERSION_MAJOR, CSK_HEADER_VERSION_MINOR, CSK_HEADER_VERSION_PATCH + 5), CSK_SUCCESS},
        {CSK_MAKE_VERSION(0, 1, 0), CSK_ERROR_INCOMPATIBLE_VERSION}, // older layouts
        {CSK_MAKE_VERSION(CSK_HEADER_VERSION_MAJOR, CSK_HEADER_VERSION_MINOR + 1, 0), CSK_ERROR_INCOMPATIBLE_VERSION},
        {CSK_MAKE_VERSION(1, 0, 0), CSK_ERROR_INCOMPATIBLE_VERSION},
        {0, CSK_ERROR_INCOMPATIBLE_VERSION},
    };
    for (const auto& c : cases) {
        csk_vk_context_create_info info = host::context_create_info(gpu::vulkan());
        info.header_version = c.version;
        csk_context* context = nullptr;
        EXPECT_EQ(csk_vk_context_create(&info, &context), c.expected)
            << CSK_VERSION_MAJOR(c.version) << "." << CSK_VERSION_MINOR(c.version);
        csk_context_destroy(context);
    }
    EXPECT_EQ(csk_get_version(), CSK_HEADER_VERSION);
}

// Device memory through the host, the way a VMA-style allocator would hand it out: a
// block per request with the resource at a non-zero offset inside it.
struct HostDeviceMemory {
    enum class Mistake { None, NullMemory, Misaligned, NoMappedPointer, OutOfMemory };
    VkDevice device = VK_NULL_HANDLE;
    Mistake mistake = Mistake::None;
    int live = 0, total = 0, images = 0, dedicated = 0;
    VkDeviceSize live_bytes = 0;
    std::set<std::string> purposes;

    static VkResult allocate(void* user, const csk_vk_memory_request* request, csk_vk_memory_allocation* out) {
        auto& self = *static_cast<HostDeviceMemory*>(user);
        if (self.mistake == Mistake::OutOfMemory) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
        // What VMA takes: the type bits include cloudsky's choice, which has the properties.
        EXPECT_TRUE(request->memory_type_bits & (1u << request->memory_type_index)) << request->purpose;
        EXPECT_TRUE(request->resource_is_image == 0 || request->resource_is_image == 1);
        EXPECT_EQ(request->prefers_dedicated, request->size >= (4u << 20) ? 1u : 0u) << request->purpose;
        EXPECT_TRUE(request->priority > 0.0f && request->priority <= 1.0f);
        if (request->resource_is_image) self.images += 1;
        if (request->prefers_dedicated) self.dedicated += 1;
        const VkDeviceSize offset = request->alignment ? request->alignment : 256;
        VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        info.allocationSize = request->size + offset;
        info.memoryTypeIndex = request->memory_type_index;
        VkDeviceMemory memory = VK_NULL_HANDLE;
        VkResult r = vkAllocateMemory(self.device, &info, nullptr, &memory);
        if (r != VK_SUCCESS) return r;
        out->memory = self.mistake == Mistake::NullMemory ? VK_NULL_HANDLE : memory;
        out->offset = self.mistake == Mistake::Misaligned ? offset + 1 : offset;
        out->mapped = nullptr;
        if ((request->properties & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) && self.mistake != Mistake::NoMappedPointer) {
            void* base = nullptr;
            vkMapMemory(self.device, memory, 0, VK_WHOLE_SIZE, 0, &base);
            out->mapped = static_cast<char*>(base) + offset;
        }
        // With NullMemory the host still holds the block under its own handle: a successful
        // allocate is owed its free, even when cloudsky refuses what it returned.
        out->host_data = reinterpret_cast<void*>(memory);
        self.live += 1;
        self.total += 1;
        self.live_bytes += request->size;
        self.purposes.insert(request->purpose);
        return VK_SUCCESS;
    }
    static void free(void* user, const csk_vk_memory_allocation* allocation) {
        auto& self = *static_cast<HostDeviceMemory*>(user);
        vkFreeMemory(self.device, reinterpret_cast<VkDeviceMemory>(allocation->host_data), nullptr);
        self.live -= 1;
    }
};

TEST(DeviceMemory, EveryAllocationGoesThroughTheHostAndIsCounted) {
    gpu::ValidationCheck validation;
    HostDeviceMemory memory;
    memory.device = gpu::vulkan().device();
    csk_vk_memory_callbacks callbacks{&memory, &HostDeviceMemory::allocate, &HostDeviceMemory::free};
    {
        RawHost::Options options;
        options.memory = &callbacks;
        RawHost host(options);
        ASSERT_EQ(host.created(), CSK_SUCCESS);
        VkCommandBuffer cmd = host.begin();
        ASSERT_EQ(host.record(cmd, 0), CSK_SUCCESS);
        host.submit_and_wait(cmd);
        csk_memory_usage usage{};
        ASSERT_EQ(csk_get_memory_usage(host.context(), &usage), CSK_SUCCESS);
        EXPECT_EQ(int(usage.gpu_allocation_count), memory.live);
        EXPECT_GE(usage.gpu_bytes, usage.gpu_noise_bytes + usage.gpu_weather_bytes + usage.gpu_view_bytes);
        EXPECT_GT(usage.gpu_view_bytes, 0u);
        EXPECT_TRUE(memory.purposes.count("base noise") && memory.purposes.count("view frame parameters"));
        // Sub-allocated memory at an offset renders the same as memory of our own.
        double cloud = 0.0;
        for (float v : host.cloud()) cloud += v;
        EXPECT_GT(cloud, 0.0);
    }
    EXPECT_EQ(memory.live, 0) << "every allocation was given back";
    EXPECT_GT(memory.total, 5);
    EXPECT_GT(memory.images, 0);
    EXPECT_LT(memory.images, memory.total) << "buffers too";
    EXPECT_GT(memory.dedicated, 0) << "the noise volumes are large";
}

// An engine allocator is called at create, resize and prepare, never while a command buffer
// is being recorded: a view's temporal images come with the view (and its resize).
TEST(DeviceMemory, NothingIsAllocatedWhileRecording) {
    gpu::ValidationCheck validation;
    HostDeviceMemory memory;
    memory.device = gpu::vulkan().device();
    csk_vk_memory_callbacks callbacks{&memory, &HostDeviceMemory::allocate, &HostDeviceMemory::free};
    csk_settings temporal;
    csk_settings_default(CSK_PRESET_HIGH, &temporal); // the 1/16 pattern: the view has a history
    int at_context = 0, at_view = 0, at_prepare = 0, in_frames = 0, at_resize = 0;
    {
        RawHost::Options options;
        options.memory = &callbacks;
        options.settings = &temporal;
        RawHost host(options);
        ASSERT_EQ(host.created(), CSK_SUCCESS);
        at_context = memory.total; // the context and the view (RawHost makes both)
        VkCommandBuffer cmd = host.begin();
        ASSERT_EQ(csk_vk_cmd_prepare(host.context(), cmd), CSK_SUCCESS);
        at_prepare = memory.total - at_context;
        const int before_frames = memory.total;
        for (uint64_t n = 0; n < 3; ++n) {
            if (n) cmd = host.begin();
            ASSERT_EQ(host.record(cmd, n), CSK_SUCCESS); // the first after the prepare
            host.submit_and_wait(cmd);
        }
        in_frames = memory.total - before_frames;
        const int before_resize = memory.total;
        ASSERT_EQ(csk_view_resize(host.view(), 48, 27), CSK_SUCCESS); // same size: nothing to do
        ASSERT_EQ(csk_view_resize(host.view(), 40, 20), CSK_SUCCESS);
        at_resize = memory.total - before_resize;
        ASSERT_EQ(csk_view_resize(host.view(), 48, 27), CSK_SUCCESS);
        const int before_more = memory.total;
        cmd = host.begin();
        ASSERT_EQ(host.record(cmd, 4), CSK_SUCCESS);
        host.submit_and_wait(cmd);
        in_frames += memory.total - before_more;
        at_view = memory.live;
    }
    std::printf("device-memory allocate calls: context + view %d, prepare %d, 4 frames %d, resize %d; live before "
                "destruction %d\n",
                at_context, at_prepare, in_frames, at_resize, at_view);
    EXPECT_EQ(in_frames, 0) << "no allocate call while recording frames";
    EXPECT_GT(at_resize, 0) << "a resize makes the view's temporal images anew";
    EXPECT_EQ(memory.live, 0) << "every block freed";
}

TEST(DeviceMemory, HostMistakesAreRefusedWithoutLeaks) {
    gpu::ValidationCheck validation;
    const struct {
        HostDeviceMemory::Mistake mistake;
        csk_result expected;
        csk_log_id id;
    } cases[] = {
        {HostDeviceMemory::Mistake::NullMemory, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_HOST_MEMORY_CALLBACK},
        {HostDeviceMemory::Mistake::Misaligned, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_HOST_MEMORY_CALLBACK},
        {HostDeviceMemory::Mistake::NoMappedPointer, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_HOST_MEMORY_CALLBACK},
        {HostDeviceMemory::Mistake::OutOfMemory, CSK_ERROR_OUT_OF_DEVICE_MEMORY, CSK_LOG_ID_OUT_OF_DEVICE_MEMORY},
    };
    for (const auto& c : cases) {
        HostDeviceMemory memory;
        memory.device = gpu::vulkan().device();
        memory.mistake = c.mistake;
        csk_vk_memory_callbacks callbacks{&memory, &HostDeviceMemory::allocate, &HostDeviceMemory::free};
        std::vector<csk_log_id> ids;
        csk_vk_context_create_info info = host::context_create_info(gpu::vulkan());
        info.memory_callbacks = &callbacks;
        info.log_user_data = &ids;
        info.log = [](void* user, csk_log_level level, csk_log_id id, const char*) {
            if (level == CSK_LOG_LEVEL_ERROR) static_cast<std::vector<csk_log_id>*>(user)->push_back(id);
        };
        csk_context* context = nullptr;
        EXPECT_EQ(csk_vk_context_create(&info, &context), c.expected);
        EXPECT_EQ(context, nullptr);
        ASSERT_FALSE(ids.empty());
        EXPECT_EQ(ids.front(), c.id);
        EXPECT_EQ(memory.live, 0) << "what the host gave was given back";
    }
    csk_vk_memory_callbacks half{nullptr, &HostDeviceMemory::allocate, nullptr};
    csk_vk_context_create_info info = host::context_create_info(gpu::vulkan());
    info.memory_callbacks = &half;
    csk_context* context = nullptr;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_INVALID_ARGUMENT);
}

} // namespace
