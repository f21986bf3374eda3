// Bad input through the C API with a real device: an error code and a log message ID,
// nothing recorded, no validation message, no leak.
#include "gpu_environment.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace {

struct LogCapture {
    std::vector<csk_log_id> ids;
    static void fn(void* user, csk_log_level level, csk_log_id id, const char*) {
        if (level == CSK_LOG_LEVEL_ERROR) static_cast<LogCapture*>(user)->ids.push_back(id);
    }
    csk_log_id last() const { return ids.empty() ? CSK_LOG_ID_NONE : ids.back(); }
};

csk_vk_context_create_info base_info(LogCapture* log) {
    csk_vk_context_create_info info = host::context_create_info(gpu::vulkan());
    info.log = &LogCapture::fn;
    info.log_user_data = log;
    return info;
}

// The harness itself: the validation layer is loaded and its messages reach the tests.
// The misuse is one every driver tolerates (anisotropic filtering without the device
// feature), so that the test is safe on real GPUs too.
TEST(Harness, ValidationLayerReportsMisuse) {
    auto& vk = gpu::vulkan();
    const size_t before = vk.validation_messages().size();
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.anisotropyEnable = VK_TRUE; // the device was created without samplerAnisotropy
    info.maxAnisotropy = 4.0f;
    VkSampler sampler = VK_NULL_HANDLE;
    if (vkCreateSampler(vk.device(), &info, nullptr, &sampler) == VK_SUCCESS) vkDestroySampler(vk.device(), sampler, nullptr);
    EXPECT_GT(vk.validation_messages().size(), before) << "the validation layer must be active";
    vk.forget_validation_messages_from(before);
}

TEST(ApiErrors, ContextCreationRejectsBadInfo) {
    gpu::ValidationCheck validation;
    LogCapture log;
    csk_context* context = nullptr;

    auto info = base_info(&log);
    info.queue_family_index = 99;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(log.last(), CSK_LOG_ID_NO_SUCH_QUEUE_FAMILY);
    EXPECT_EQ(context, nullptr);

    info = base_info(&log);
    info.frames_in_flight = 9;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_OUT_OF_RANGE);

    info = base_info(&log);
    info.type = CSK_STRUCTURE_TYPE_FRAME;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(log.last(), CSK_LOG_ID_WRONG_STRUCTURE_TYPE);

    info = base_info(&log);
    info.header_version = CSK_MAKE_VERSION(CSK_HEADER_VERSION_MAJOR + 1, 0, 0);
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_INCOMPATIBLE_VERSION);
    EXPECT_EQ(log.last(), CSK_LOG_ID_INCOMPATIBLE_VERSION);

    info = base_info(&log);
    info.device = VK_NULL_HANDLE;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(log.last(), CSK_LOG_ID_NULL_POINTER);

    info = base_info(&log);
    info.api_version = VK_API_VERSION_1_0;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_UNSUPPORTED_DEVICE);

    csk_settings bad{};
    csk_settings_default(CSK_PRESET_HIGH, &bad);
    bad.absorption = std::numeric_limits<float>::quiet_NaN();
    info = base_info(&log);
    info.settings = &bad;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(log.last(), CSK_LOG_ID_SETTING_NOT_FINITE);

    csk_allocator half{};
    half.allocate = [](void*, size_t, size_t) -> void* { return nullptr; };
    info = base_info(&log);
    info.allocator = &half;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(context, nullptr);
}

struct CountingAllocator {
    int allocations = 0, frees = 0;
    static void* allocate(void* user, size_t size, size_t alignment) {
        static_cast<CountingAllocator*>(user)->allocations++;
        return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
    }
    static void free(void* user, void* p) {
        static_cast<CountingAllocator*>(user)->frees++;
        std::free(p);
    }
};

TEST(ApiErrors, HostAllocatorIsUsedAndBalanced) {
    gpu::ValidationCheck validation;
    LogCapture log;
    CountingAllocator counter;
    csk_allocator allocator{&counter, &CountingAllocator::allocate, &CountingAllocator::free};
    auto info = base_info(&log);
    info.allocator = &allocator;
    csk_context* context = nullptr;
    ASSERT_EQ(csk_vk_context_create(&info, &context), CSK_SUCCESS);
    csk_view_create_info view_info{};
    view_info.width = 16;
    view_info.height = 8;
    csk_view* view = nullptr;
    ASSERT_EQ(csk_view_create(context, &view_info, &view), CSK_SUCCESS);
    csk_memory_usage memory{};
    ASSERT_EQ(csk_get_memory_usage(context, &memory), CSK_SUCCESS);
    EXPECT_GT(memory.host_bytes, 0u);
    EXPECT_GT(counter.allocations, 0);
    csk_view_destroy(view);
    csk_context_destroy(context);
    EXPECT_EQ(counter.allocations, counter.frees);
}

TEST(ApiErrors, ViewCreationRejectsBadSizes) {
    gpu::ValidationCheck validation;
    auto& session = gpu::shared_session();
    csk_view* view = reinterpret_cast<csk_view*>(0x1);
    csk_view_create_info info{};
    info.width = 0;
    info.height = 10;
    EXPECT_EQ(csk_view_create(session.context(), &info, &view), CSK_ERROR_SIZE_MISMATCH);
    EXPECT_EQ(view, nullptr);
    info.width = 20000;
    EXPECT_EQ(csk_view_create(session.context(), &info, &view), CSK_ERROR_SIZE_MISMATCH);
    EXPECT_EQ(session.log_messages().back().first, CSK_LOG_ID_VIEW_SIZE_OUT_OF_RANGE);
    EXPECT_EQ(csk_view_create(session.context(), nullptr, &view), CSK_ERROR_INVALID_ARGUMENT);
    info.width = 10;
    info.type = CSK_STRUCTURE_TYPE_SETTINGS;
    EXPECT_EQ(csk_view_create(session.context(), &info, &view), CSK_ERROR_INVALID_ARGUMENT);
}

// Records into a real command buffer; every failed call must leave it empty and valid.
class RenderErrors : public ::testing::Test {
  protected:
    void SetUp() override {
        auto& vk = gpu::vulkan();
        std::string error;
        ASSERT_TRUE(vk.create_image(32, 16, VK_FORMAT_R16G16B16A16_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT, &color_, &error));
        ASSERT_TRUE(vk.create_image(32, 16, VK_FORMAT_R16G16B16A16_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, &no_storage_,
                                    &error));
        ASSERT_TRUE(vk.create_image(32, 16, VK_FORMAT_B8G8R8A8_UNORM, VK_IMAGE_USAGE_SAMPLED_BIT, &bgra_, &error));
        csk_view_create_info info{};
        info.width = 32;
        info.height = 16;
        ASSERT_EQ(csk_view_create(gpu::shared_session().context(), &info, &view_), CSK_SUCCESS);
        VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        alloc.commandPool = vk.command_pool();
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = 1;
        ASSERT_EQ(vkAllocateCommandBuffers(vk.device(), &alloc, &cmd_), VK_SUCCESS);
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        vkBeginCommandBuffer(cmd_, &begin);
    }
    void TearDown() override {
        auto& vk = gpu::vulkan();
        vkEndCommandBuffer(cmd_);
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd_;
        EXPECT_EQ(vkQueueSubmit(vk.queue(), 1, &submit, VK_NULL_HANDLE), VK_SUCCESS);
        vkQueueWaitIdle(vk.queue());
        vkFreeCommandBuffers(vk.device(), vk.command_pool(), 1, &cmd_);
        csk_view_destroy(view_);
        vk.destroy_image(color_);
        vk.destroy_image(no_storage_);
        vk.destroy_image(bgra_);
    }

    csk_vk_image describe(const host::HostImage& img) const {
        return host::describe_image(img, VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
                                    VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0);
    }

    csk_frame frame(const csk_vk_image* color) const {
        csk_frame f{};
        f.view = view_;
        f.frame_index = 100;
        f.camera_position[1] = 500.0;
        const auto v = host::view_matrix({0.0, 5.0, 60.0});
        const auto p = host::projection_matrix({0.0, 5.0, 60.0}, 2.0);
        std::memcpy(f.view_matrix, v.data(), sizeof f.view_matrix);
        std::memcpy(f.projection_matrix, p.data(), sizeof f.projection_matrix);
        f.sun_direction[1] = 1.0f;
        f.color = color;
        return f;
    }

    // The call fails with `expected` and logs `id`.
    void expect_failure(const csk_frame* f, csk_result expected, csk_log_id id, VkCommandBuffer cmd = nullptr) {
        auto& session = gpu::shared_session();
        const size_t before = session.log_messages().size();
        EXPECT_EQ(csk_vk_cmd_render(session.context(), cmd ? cmd : cmd_, f), expected);
        ASSERT_GT(session.log_messages().size(), before) << "an error must be logged";
        EXPECT_EQ(session.log_messages().back().first, id) << session.log_messages().back().second;
    }

    host::HostImage color_, no_storage_, bgra_;
    csk_view* view_ = nullptr;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    gpu::ValidationCheck validation_;
};

TEST_F(RenderErrors, NullPointersAndTypeTags) {
    const csk_vk_image color = describe(color_);
    csk_frame f = frame(&color);
    auto* ctx = gpu::shared_session().context();
    EXPECT_EQ(csk_vk_cmd_render(ctx, VK_NULL_HANDLE, &f), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_vk_cmd_render(ctx, cmd_, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_vk_cmd_render(nullptr, cmd_, &f), CSK_ERROR_INVALID_ARGUMENT);
    f.view = nullptr;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER);
    f = frame(nullptr);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER);
    f = frame(&color);
    f.type = CSK_STRUCTURE_TYPE_SETTINGS;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE);
    f = frame(&color);
    // The versioning rule: a chained struct of a type this version does not define for
    // csk_frame is refused, the same as for every other struct (test_settings, below).
    csk_chain_header from_the_future{csk_structure_type(9999), nullptr};
    f.next = &from_the_future;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_STRUCTURE);
    csk_vk_image no_handle = color;
    no_handle.view = VK_NULL_HANDLE;
    f = frame(&no_handle);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER);
}

TEST_F(RenderErrors, ImagesThatDoNotFit) {
    csk_vk_image wrong_size = describe(color_);
    wrong_size.width = 31;
    csk_frame f = frame(&wrong_size);
    expect_failure(&f, CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_IMAGE_SIZE_MISMATCH);

    const csk_vk_image bgra = describe(bgra_);
    f = frame(&bgra);
    expect_failure(&f, CSK_ERROR_UNSUPPORTED_FORMAT, CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT);

    const csk_vk_image no_storage = describe(no_storage_);
    f = frame(&no_storage);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_MISSING_USAGE);

    csk_vk_image bad_layout = describe(color_);
    bad_layout.layout_after = VK_IMAGE_LAYOUT_UNDEFINED;
    f = frame(&bad_layout);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT);
    bad_layout = describe(color_);
    bad_layout.layout_before = VkImageLayout(123456);
    f = frame(&bad_layout);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT);

    // The cloud output must be a supported format and another image.
    const csk_vk_image color = describe(color_);
    f = frame(&color);
    f.cloud = &bgra;
    expect_failure(&f, CSK_ERROR_UNSUPPORTED_FORMAT, CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT);
    f.cloud = &color;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_SAME_IMAGE_TWICE);

    // A flag bit this version does not define is refused, not ignored.
    f = frame(&color);
    f.flags = CSK_FRAME_RESET_HISTORY | 0x80u;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_FLAGS);
}

// What the host declared is checked against the layouts it asks for, each mismatch with its
// own message ID, before any barrier of ours could carry the mistake to the validation layer.
TEST_F(RenderErrors, UsageMustAllowTheLayouts) {
    const struct {
        VkImageLayout layout;
        VkImageUsageFlags usage_that_allows_it;
        csk_log_id id;
    } cases[] = {
        {VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_USAGE_SAMPLED_BIT, CSK_LOG_ID_LAYOUT_NEEDS_SAMPLED_USAGE},
        {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
         CSK_LOG_ID_LAYOUT_NEEDS_COLOR_ATTACHMENT_USAGE},
        {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_USAGE_TRANSFER_SRC_BIT, CSK_LOG_ID_LAYOUT_NEEDS_TRANSFER_SRC_USAGE},
        {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_USAGE_TRANSFER_DST_BIT, CSK_LOG_ID_LAYOUT_NEEDS_TRANSFER_DST_USAGE},
    };
    for (const auto& c : cases) {
        csk_vk_image image = describe(color_);
        image.usage = VK_IMAGE_USAGE_STORAGE_BIT; // declared without the layout's usage
        image.layout_after = c.layout;
        image.stage_after = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
        csk_frame f = frame(&image);
        expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, c.id);
        image = describe(color_);
        image.usage = VK_IMAGE_USAGE_STORAGE_BIT;
        image.layout_before = c.layout; // the layout it is in now must fit its usage too
        image.stage_before = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
        f = frame(&image);
        expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, c.id);
    }
    // The synchronization2 layouts need a Vulkan 1.3 context (this one is 1.1 or is told so).
    csk_vk_image image = describe(color_);
    image.usage |= VK_IMAGE_USAGE_SAMPLED_BIT;
    image.layout_after = VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL;
    csk_frame f = frame(&image);
    const csk_vk_context_create_info info = host::context_create_info(gpu::vulkan());
    if (VK_API_VERSION_MINOR(info.api_version) < 3)
        expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_LAYOUT_NEEDS_SYNCHRONIZATION2);
}

TEST_F(RenderErrors, AccessFlagsMustBeInTheirStages) {
    csk_vk_image image = describe(color_);
    image.access_after = VK_ACCESS_TRANSFER_READ_BIT; // a copy...
    image.stage_after = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT; // ...is no fragment-shader access
    csk_frame f = frame(&image);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_ACCESS_NOT_IN_STAGE);
    image = describe(color_);
    image.access_before = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    image.stage_before = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    f = frame(&image);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_ACCESS_NOT_IN_STAGE);
    image = describe(color_);
    image.access_after = VK_ACCESS_SHADER_READ_BIT;
    image.stage_after = 0;
    f = frame(&image);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_ACCESS_NOT_IN_STAGE);
    // ALL_GRAPHICS and ALL_COMMANDS cover what their stages do.
    image = describe(color_);
    image.access_after = VK_ACCESS_SHADER_READ_BIT;
    image.stage_after = VK_PIPELINE_STAGE_ALL_GRAPHICS_BIT;
    f = frame(&image);
    auto& session = gpu::shared_session();
    EXPECT_EQ(csk_vk_cmd_render(session.context(), cmd_, &f), CSK_SUCCESS);
}

// One rule for `next` everywhere: a chained struct of a type this version does not define
// for the struct it hangs from is refused, with the same message ID.
TEST_F(RenderErrors, UnknownChainedStructsAreRefusedEverywhere) {
    auto& session = gpu::shared_session();
    const csk_chain_header unknown{csk_structure_type(4242), nullptr};
    auto expect_logged = [&](csk_result got) {
        EXPECT_EQ(got, CSK_ERROR_INVALID_ARGUMENT);
        ASSERT_FALSE(session.log_messages().empty());
        EXPECT_EQ(session.log_messages().back().first, CSK_LOG_ID_UNKNOWN_STRUCTURE) << session.log_messages().back().second;
    };
    csk_vk_image image = describe(color_);
    image.next = &unknown;
    csk_frame f = frame(&image);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_STRUCTURE);

    csk_settings settings{};
    csk_get_settings(session.context(), &settings);
    settings.next = &unknown;
    expect_logged(csk_set_settings(session.context(), &settings));

    csk_view_create_info view_info{};
    view_info.width = view_info.height = 8;
    view_info.next = &unknown;
    csk_view* view = nullptr;
    expect_logged(csk_view_create(session.context(), &view_info, &view));
    EXPECT_EQ(view, nullptr);
    // The timings window (0.4.1) is the one extension of csk_view_create_info: nothing may
    // hang from it, and its size has a range.
    csk_view_timings_create_info kept{CSK_STRUCTURE_TYPE_VIEW_TIMINGS_CREATE_INFO, &unknown, 8};
    view_info.next = &kept;
    expect_logged(csk_view_create(session.context(), &view_info, &view));
    kept.next = nullptr;
    kept.frames_kept = CSK_MAX_FRAMES_KEPT + 1;
    EXPECT_EQ(csk_view_create(session.context(), &view_info, &view), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(session.log_messages().back().first, CSK_LOG_ID_SETTING_OUT_OF_RANGE);
    EXPECT_EQ(view, nullptr);
    kept.frames_kept = CSK_MAX_FRAMES_KEPT;
    ASSERT_EQ(csk_view_create(session.context(), &view_info, &view), CSK_SUCCESS);
    csk_view_destroy(view);
    view = nullptr;

    csk_timings timings{};
    timings.next = &unknown;
    expect_logged(csk_view_get_timings(view_, &timings));
    expect_logged(csk_view_get_frame_timings(view_, 0, &timings));
    expect_logged(csk_get_prepare_timings(session.context(), &timings));

    csk_memory_usage usage{};
    usage.next = &unknown;
    expect_logged(csk_get_memory_usage(session.context(), &usage));

    std::vector<csk_log_id> ids;
    csk_vk_context_create_info info = host::context_create_info(gpu::vulkan());
    info.next = &unknown;
    info.log_user_data = &ids;
    info.log = [](void* user, csk_log_level, csk_log_id id, const char*) {
        static_cast<std::vector<csk_log_id>*>(user)->push_back(id);
    };
    csk_context* context = nullptr;
    EXPECT_EQ(csk_vk_context_create(&info, &context), CSK_ERROR_INVALID_ARGUMENT);
    ASSERT_FALSE(ids.empty());
    EXPECT_EQ(ids.back(), CSK_LOG_ID_UNKNOWN_STRUCTURE);
}

// The host's depth (csk_vk_scene) is checked like the output images, with its own rules:
// a depth format the device can sample, SAMPLED usage, a layout that keeps its contents,
// and frame->color must hold the scene (not UNDEFINED before).
TEST_F(RenderErrors, SceneDepthThatDoesNotFit) {
    auto& vk = gpu::vulkan();
    std::string error;
    host::HostImage depth, small_depth, unsampled_depth;
    ASSERT_TRUE(vk.create_image(32, 16, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, &depth, &error)) << error;
    ASSERT_TRUE(vk.create_image(16, 16, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_SAMPLED_BIT, &small_depth, &error));
    ASSERT_TRUE(vk.create_image(32, 16, VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                &unsampled_depth, &error));
    csk_vk_image color = host::describe_image(color_, VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                              VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0);
    auto describe_depth = [](const host::HostImage& img) {
        return host::describe_image(img, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                    VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0);
    };
    csk_vk_image d = describe_depth(depth);
    csk_vk_scene scene{CSK_STRUCTURE_TYPE_VK_SCENE, nullptr, nullptr, 1};
    csk_frame f = frame(&color);
    f.next = &scene;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER); // no depth
    scene.depth = &d;
    const csk_chain_header unknown{csk_structure_type(4242), nullptr};
    scene.next = &unknown;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_STRUCTURE);
    scene.next = nullptr;

    csk_vk_image wrong = describe_depth(small_depth);
    scene.depth = &wrong;
    expect_failure(&f, CSK_ERROR_SIZE_MISMATCH, CSK_LOG_ID_IMAGE_SIZE_MISMATCH);
    wrong = describe(color_); // a colour image as depth
    wrong.layout_before = VK_IMAGE_LAYOUT_GENERAL;
    expect_failure(&f, CSK_ERROR_UNSUPPORTED_FORMAT, CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT);
    wrong = describe_depth(unsampled_depth);
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_MISSING_USAGE);
    wrong = describe_depth(depth);
    wrong.layout_before = VK_IMAGE_LAYOUT_UNDEFINED;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT);
    wrong = describe_depth(depth);
    wrong.layout_after = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT);
    wrong = describe_depth(depth);
    wrong.layout_after = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL; // without that usage
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_MISSING_USAGE);
    wrong.layout_after = VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL; // the same usage rule
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_MISSING_USAGE);
    wrong = describe_depth(depth);
    wrong.access_before = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT; // not a compute-stage access
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_ACCESS_NOT_IN_STAGE);

    // Compositing over the scene in frame->color: its contents cannot be UNDEFINED.
    scene.depth = &d;
    csk_vk_image discarded = describe(color_);
    f.color = &discarded;
    expect_failure(&f, CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT);

    vk.destroy_image(depth);
    vk.destroy_image(small_depth);
    vk.destroy_image(unsampled_depth);
}

TEST_F(RenderErrors, NumbersThatMakeNoFrame) {
    const csk_vk_image color = describe(color_);
    csk_frame f = frame(&color);
    f.camera_position[0] = std::numeric_limits<double>::quiet_NaN();
    expect_failure(&f, CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_NOT_FINITE);
    f = frame(&color);
    f.projection_matrix[0] = std::numeric_limits<float>::infinity();
    expect_failure(&f, CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_NOT_FINITE);
    f = frame(&color);
    f.sun_direction[1] = 0.0f;
    expect_failure(&f, CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_DEGENERATE);
    f = frame(&color);
    std::memset(f.projection_matrix, 0, sizeof f.projection_matrix);
    expect_failure(&f, CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_DEGENERATE);
}

TEST_F(RenderErrors, FrameIndexMustIncreaseAndViewMustBelong) {
    const csk_vk_image color = describe(color_);
    csk_frame f = frame(&color);
    // A valid frame first (it records), then the same index again.
    ASSERT_EQ(csk_vk_cmd_render(gpu::shared_session().context(), cmd_, &f), CSK_SUCCESS);
    expect_failure(&f, CSK_ERROR_INVALID_STATE, CSK_LOG_ID_FRAME_INDEX_NOT_INCREASING);
    f.frame_index = 99;
    expect_failure(&f, CSK_ERROR_INVALID_STATE, CSK_LOG_ID_FRAME_INDEX_NOT_INCREASING);

    LogCapture log;
    auto info = base_info(&log);
    csk_context* other = nullptr;
    ASSERT_EQ(csk_vk_context_create(&info, &other), CSK_SUCCESS);
    f.frame_index = 200;
    EXPECT_EQ(csk_vk_cmd_render(other, cmd_, &f), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(log.last(), CSK_LOG_ID_VIEW_OF_OTHER_CONTEXT);
    csk_context_destroy(other);
}

TEST_F(RenderErrors, SettingsErrorsChangeNothing) {
    auto* ctx = gpu::shared_session().context();
    csk_settings before{}, after{};
    csk_get_settings(ctx, &before);
    csk_settings bad = before;
    bad.layer_top_m = bad.layer_bottom_m - 10.0f;
    EXPECT_EQ(csk_set_settings(ctx, &bad), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(gpu::shared_session().log_messages().back().first, CSK_LOG_ID_SETTING_INCONSISTENT);
    bad = before;
    bad.phase_g = 2.0f;
    EXPECT_EQ(csk_set_settings(ctx, &bad), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(gpu::shared_session().log_messages().back().first, CSK_LOG_ID_SETTING_OUT_OF_RANGE);
    EXPECT_EQ(csk_set_settings(ctx, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    csk_get_settings(ctx, &after);
    EXPECT_EQ(std::memcmp(&before, &after, sizeof before), 0);
}

} // namespace
