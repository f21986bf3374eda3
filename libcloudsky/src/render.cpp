// One frame: the checks, then the passes in order with the barriers between them.
//
//   [until proven on the GPU] noise volumes, weather map  (context.cpp: Initialisation)
//   barrier: host images -> GENERAL (one batched barrier)
//   clouds: march + sky + composite into frame->color (and frame->cloud)
//   barrier: host images -> the state the host asked for (one batched barrier)
//   completion marker (vk/timeline.h)
#include "context.h"

#include "core/raw_enum.h"
#include "frame_setup.h"
#include "host_images.h"
#include "struct_chain.h"

namespace csk {
namespace {

// What a frame's recording needs once every check has passed.
struct FramePlan {
    FrameSetup setup;
    OutputFormat color_format = OutputFormat::Rgba16f, cloud_format = OutputFormat::Rgba16f;
    VkPipeline cloud_pipeline = VK_NULL_HANDLE;
    bool initialise = false; // record the shared content's generation first
    uint32_t seed = 0;       // of that content
};

csk_result check_frame(Context& c, const csk_frame& frame, View** out_view, FramePlan* plan) {
    const Logger& log = c.logger;
    if (!has_type(frame, CSK_STRUCTURE_TYPE_FRAME))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "frame->type is %u, expected CSK_STRUCTURE_TYPE_FRAME or 0", raw_enum(frame.type));
    csk_result r = check_chain(log, frame.next, "frame", "csk_frame");
    if (r != CSK_SUCCESS) return r;
    if (!frame.view) return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "frame->view is NULL");
    View& v = *reinterpret_cast<View*>(frame.view);
    if (v.context != &c)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_VIEW_OF_OTHER_CONTEXT,
                        "frame->view was created from another context");
    if (!frame.color) return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "frame->color is NULL");
    if (v.has_rendered && frame.frame_index <= v.last_frame_index)
        return log.fail(CSK_ERROR_INVALID_STATE, CSK_LOG_ID_FRAME_INDEX_NOT_INCREASING,
                        "frame->frame_index %llu does not follow %llu: it must increase for each view",
                        static_cast<unsigned long long>(frame.frame_index),
                        static_cast<unsigned long long>(v.last_frame_index));
    r = check_output_image(c.device, log, *frame.color, {"frame->color", v.width, v.height}, c.clouds,
                           &plan->color_format);
    if (r == CSK_SUCCESS && frame.cloud) {
        r = check_output_image(c.device, log, *frame.cloud, {"frame->cloud", v.width, v.height}, c.clouds,
                               &plan->cloud_format);
        if (r == CSK_SUCCESS && frame.cloud->image == frame.color->image)
            r = log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                         "frame->cloud and frame->color must be different images");
    }
    if (r != CSK_SUCCESS) return r;

    // The shared part, under the context's lock: settings, initialisation, pipelines.
    std::lock_guard<std::mutex> lock(c.mutex);
    Problem problem;
    r = setup_frame(frame, c.settings, v.width, v.height, &plan->setup, &problem);
    if (r != CSK_SUCCESS) return log.fail(r, problem.id, "%s", problem.message);
    if (frame.cloud) {
        plan->setup.flags |= CSK_FLAG_CLOUD_OUTPUT;
        if (c.settings.debug_output == CSK_DEBUG_OUTPUT_FETCH_COUNTS) plan->setup.flags |= CSK_FLAG_FETCH_COUNTS;
    }
    r = c.clouds.pipeline(c.env(), plan->color_format, plan->cloud_format, plan->setup.flags, &plan->cloud_pipeline);
    if (r != CSK_SUCCESS) return r;
    plan->initialise = initialisation_pending(c);
    plan->seed = c.init.seed;
    // From here on nothing can fail: this frame will carry the initialisation.
    if (plan->initialise && v.init_first_serial == 0) v.init_first_serial = v.timeline.next_serial();
    *out_view = &v;
    return CSK_SUCCESS;
}

} // namespace

csk_result record_frame(Context& c, VkCommandBuffer cmd, const csk_frame& frame) {
    View* view = nullptr;
    FramePlan plan;
    csk_result r = check_frame(c, frame, &view, &plan);
    if (r != CSK_SUCCESS) return r;
    View& v = *view;
    const PassEnvironment env = c.env();
    const vk::Functions& fn = c.device.fn;
    const uint32_t slot = uint32_t(frame.frame_index % c.frames_in_flight);
    vk::Recording timing(c.device, &v.timeline, cmd, slot, frame.frame_index);

    if (plan.initialise) record_initialisation(c, cmd, timing, plan.seed);

    VkImageMemoryBarrier in[2] = {barrier_into_compute_write(*frame.color)};
    VkImageMemoryBarrier out[2] = {barrier_out_of_compute_write(*frame.color)};
    VkPipelineStageFlags before = frame.color->stage_before, after = frame.color->stage_after;
    const uint32_t images = frame.cloud ? 2 : 1;
    if (frame.cloud) {
        in[1] = barrier_into_compute_write(*frame.cloud);
        out[1] = barrier_out_of_compute_write(*frame.cloud);
        before |= frame.cloud->stage_before;
        after |= frame.cloud->stage_after;
    }
    fn.vkCmdPipelineBarrier(cmd, before ? before : VkPipelineStageFlags(VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT),
                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0, nullptr, images, in);

    const CloudPassImages pass_images{c.noise.base_view(), c.noise.detail_view(), c.weather.view(), frame.color->view,
                                      frame.cloud ? frame.cloud->view : VK_NULL_HANDLE};
    c.clouds.record(env, cmd, timing, v.clouds, slot, plan.setup.uniforms, plan.cloud_pipeline, pass_images, v.width,
                    v.height);

    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                            after ? after : VkPipelineStageFlags(VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT), 0, 0, nullptr, 0, nullptr, images,
                            out);
    timing.end();
    v.has_rendered = true;
    v.last_frame_index = frame.frame_index;
    return CSK_SUCCESS;
}

csk_result record_prepare(Context& c, VkCommandBuffer cmd) {
    std::lock_guard<std::mutex> lock(c.mutex); // prepare recordings are rare: record under the lock
    if (!initialisation_pending(c)) return CSK_SUCCESS;
    Initialisation& init = c.init;
    if (init.prepare_first_serial == 0) init.prepare_first_serial = init.prepare_timeline.next_serial();
    vk::Recording timing(c.device, &init.prepare_timeline, cmd, 0, 0);
    record_initialisation(c, cmd, timing, init.seed);
    timing.end();
    return CSK_SUCCESS;
}

} // namespace csk
