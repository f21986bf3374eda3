// One frame: the checks, then the passes in order with the barriers between them.
//
//   [until proven on the GPU] noise volumes, default weather map, the sky's shared LUTs
//                              (context.cpp: Initialisation)
//   [when staged] weather updates: uploads, a transition's start  (passes/weather_pass.h)
//   sky: the view's sky-view LUT and aerial volume, when their inputs changed (passes/atmosphere_pass.h)
//   [a view with a cloud shadow map] cloud_shadow: this frame's cascades (passes/shadow_pass.h)
//   [several layers, long and short steps] cloud_shadow: this frame's cascades of the view's
//                              layer shadow map (passes/shadow_pass.h)
//   barrier: host images (and the view's temporal images) -> GENERAL, one batched barrier
//   without a temporal pattern:
//     clouds: march + sky + composite into frame->color (and frame->cloud)
//   with one:
//     clouds: march one pixel per block into the view's march images
//     barrier: march images written -> read
//     temporal: history + samples -> history, and composite into the host's images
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
    VkPipeline temporal_pipeline = VK_NULL_HANDLE; // set: march a pattern, then the temporal pass
    VkPipeline shadow_pipeline = VK_NULL_HANDLE;   // set: the view's cloud shadow map is updated
    VkPipeline layer_shadow_pipeline = VK_NULL_HANDLE; // set: the clouds read the view's layer shadow map
    VkPipeline shafts_pipeline = VK_NULL_HANDLE;       // set: the view's light-shaft volume is made
    LayerShadowContent layer_content;                  // what the frame's clouds are made of (its settings')
    bool initialise = false;      // record the shared content's generation first
    uint32_t seed = 0;            // of that content
    bool history_layouts = false; // transition the history image that is read, too
    const csk_vk_image* scene_depth = nullptr; // the host's depth (csk_vk_scene), or none
    bool composite_over_scene = false;         // frame->color holds the host's scene
    uint32_t parts = 1;                        // invocations per ray of the sparse march
};

// The pattern's block size: 1 (every pixel), 2 or 4.
uint32_t pattern_block(const csk_settings& s) {
    switch (s.temporal_pattern) {
    case CSK_TEMPORAL_PATTERN_QUARTER: return 2;
    case CSK_TEMPORAL_PATTERN_SIXTEENTH: return 4;
    case CSK_TEMPORAL_PATTERN_HALF_RESOLUTION: return 2;
    case CSK_TEMPORAL_PATTERN_QUARTER_RESOLUTION: return 4;
    default: return 1;
    }
}

// llvmpipe (lavapipe, the CPU implementation the tests and the cost model run on) ends every
// loop of a shader invocation once the invocation has taken 65,535 loop iterations in all, its
// loops and the lanes it runs together counted as one (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS):
// such a ray comes back with what it had gathered by then, less cloud or none.
constexpr uint64_t kCpuLoopIterationCap = 65535;

// The most loop iterations one ray of the cloud pass can take unbatched: max_steps view steps,
// each with a light march of light_steps samples and, with several layers marched (no layer
// shadow map), two crossings of each other layer at as many. `high` takes at most 384 x 7 with
// one layer and 384 x 31 with three; the `reference` preset 40,000 x 49 and 40,000 x 241, and
// batched by 8 (CSK_FLAG_BATCHED_FETCH, a batch of samples to an iteration) 40,000 x 7 and
// 40,000 x 31.
uint64_t march_loop_iterations_bound(const csk_settings& s, uint32_t layers, bool layer_map) {
    const uint64_t light = s.light_steps;
    const uint64_t others = layers > 1 && !layer_map ? 2ull * (layers - 1) * light : 0;
    return uint64_t(s.max_steps) * (1 + light + others);
}

csk_result check_frame(Context& c, VkCommandBuffer cmd, const csk_frame& frame, View** out_view, FramePlan* plan) {
    const Logger& log = c.logger;
    if (!has_type(frame, CSK_STRUCTURE_TYPE_FRAME))
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                        "frame->type is %u, expected CSK_STRUCTURE_TYPE_FRAME or 0", raw_enum(frame.type));
    const void* extension = nullptr;
    csk_result r = check_chain_with(log, frame.next, "frame", "csk_frame", CSK_STRUCTURE_TYPE_VK_SCENE, "csk_vk_scene",
                                    &extension);
    if (r != CSK_SUCCESS) return r;
    const auto* scene = static_cast<const csk_vk_scene*>(extension);
    if (!frame.view) return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "frame->view is NULL");
    View& v = *reinterpret_cast<View*>(frame.view);
    if (v.context != &c)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_VIEW_OF_OTHER_CONTEXT,
                        "frame->view was created from another context");
    if (!frame.color) return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "frame->color is NULL");
    constexpr uint32_t kFrameFlags = CSK_FRAME_RESET_HISTORY | CSK_FRAME_AFTER_PREPARE;
    if (frame.flags & ~kFrameFlags)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_FLAGS,
                        "frame->flags is 0x%x: bits 0x%x are no CSK_FRAME_* flag of cloudsky %u.%u.%u", frame.flags,
                        frame.flags & ~kFrameFlags, CSK_HEADER_VERSION_MAJOR, CSK_HEADER_VERSION_MINOR,
                        CSK_HEADER_VERSION_PATCH);
    if (v.has_rendered && frame.frame_index <= v.last_frame_index)
        return log.fail(CSK_ERROR_INVALID_STATE, CSK_LOG_ID_FRAME_INDEX_NOT_INCREASING,
                        "frame->frame_index %llu does not follow %llu: it must increase for each view",
                        static_cast<unsigned long long>(frame.frame_index),
                        static_cast<unsigned long long>(v.last_frame_index));
    // Frames N and N + frames_in_flight share per-frame resources, which the host may reuse
    // only after the GPU ran frame N: never in one command buffer. Frame N is known not to be
    // in a command buffer still being recorded once it, or any later frame of the view, has
    // run (a dropped frame's handle may come back from the pool); a frame after a dropped one
    // (CSK_FRAME_RESET_HISTORY) may reuse the dropped one's handle anyway.
    const uint32_t slot = uint32_t(frame.frame_index % c.frames_in_flight);
    if (v.has_rendered && v.slot_command_buffers[slot] == cmd && !(frame.flags & CSK_FRAME_RESET_HISTORY) &&
        !v.timeline.has_completed(v.timeline.slot_serial(slot)))
        return log.fail(CSK_ERROR_INVALID_STATE, CSK_LOG_ID_FRAME_SLOT_IN_USE,
                        "frame %llu falls on per-frame slot %u (frame_index %% frames_in_flight %u), which an "
                        "earlier frame of this view recorded into the same command buffer still uses: record it "
                        "into another command buffer after that one has run (or, if that command buffer was "
                        "dropped, set CSK_FRAME_RESET_HISTORY)",
                        static_cast<unsigned long long>(frame.frame_index), slot, c.frames_in_flight);
    r = check_output_image(c.device, log, *frame.color, {"frame->color", v.width, v.height}, c.clouds,
                           &plan->color_format);
    if (r == CSK_SUCCESS && frame.cloud) {
        r = check_output_image(c.device, log, *frame.cloud, {"frame->cloud", v.width, v.height}, c.clouds,
                               &plan->cloud_format);
        if (r == CSK_SUCCESS && frame.cloud->image == frame.color->image)
            r = log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_SAME_IMAGE_TWICE,
                         "frame->cloud and frame->color must be different images");
    }
    if (r != CSK_SUCCESS) return r;
    if (scene) {
        if (!scene->depth)
            return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "frame's csk_vk_scene has a NULL depth");
        r = check_depth_image(c.device, log, *scene->depth, {"scene->depth", v.width, v.height}, c.clouds);
        if (r != CSK_SUCCESS) return r;
        if (scene->composite && raw_enum(frame.color->layout_before) == VK_IMAGE_LAYOUT_UNDEFINED)
            return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_IMAGE_BAD_LAYOUT,
                            "frame->color->layout_before is VK_IMAGE_LAYOUT_UNDEFINED, but with a csk_vk_scene "
                            "frame->color holds the host's scene, which cloudsky composites over");
        plan->scene_depth = scene->depth;
        plan->composite_over_scene = scene->composite != 0;
    }

    // The shared part, under the context's lock: settings and what the frame marches.
    csk_settings settings;
    uint32_t block = 1;
    bool fetch_counts = false, march_cost = false, cloud_distance = false;
    {
        std::lock_guard<std::mutex> lock(c.mutex);
        settings = c.settings;
        Problem problem;
        r = setup_frame(frame, settings, v.width, v.height, &plan->setup, &problem, c.weather.drift(),
                        c.weather.map_count());
        if (r != CSK_SUCCESS) return log.fail(r, problem.id, "%s", problem.message);
        if (plan->scene_depth) setup_scene(frame, plan->composite_over_scene, &plan->setup);
        fetch_counts = frame.cloud && settings.debug_output == CSK_DEBUG_OUTPUT_FETCH_COUNTS;
        march_cost = frame.cloud && settings.debug_output == CSK_DEBUG_OUTPUT_MARCH_COST;
        cloud_distance = frame.cloud && settings.debug_output == CSK_DEBUG_OUTPUT_CLOUD_DISTANCE;
        // A pattern needs clouds to march; fetch counts and distances are per ray, so they march
        // every pixel.
        if ((plan->setup.flags & CSK_FLAG_CLOUDS) && !fetch_counts && !cloud_distance) block = pattern_block(settings);
        if (march_cost) plan->setup.flags |= CSK_FLAG_MARCH_COST;
        // The decks above a point from the layer shadow map: the real-time presets (the
        // `reference` preset, without long and short steps, marches them), on the devices that
        // gain from it (the cost diagnostic counts the march as a GPU runs it).
        const uint32_t layer_map_needs = CSK_FLAG_CLOUDS | CSK_FLAG_SEVERAL_LAYERS | CSK_FLAG_LONG_SHORT;
        if ((c.layer_shadow_map || march_cost) && (plan->setup.flags & layer_map_needs) == layer_map_needs)
            plan->setup.flags |= CSK_FLAG_LAYER_MAP;
        // The cost diagnostic counts the march as a GPU runs it, on any device. A CPU
        // implementation batches a march that could pass its loop cap (the `reference` preset):
        // the same result in a fifth to an eighth of the loop iterations, so that the rays that
        // came back short on lavapipe (three decks toward the horizon: opaque cloud missing)
        // run to their end. One still longer than the cap allows comes back short.
        const uint32_t layers = plan->setup.uniforms.layer_count.x;
        const bool layer_map = (plan->setup.flags & CSK_FLAG_LAYER_MAP) != 0;
        const bool loop_capped = !c.batching_device && (plan->setup.flags & CSK_FLAG_CLOUDS) &&
                                 march_loop_iterations_bound(settings, layers, layer_map) > kCpuLoopIterationCap;
        const bool batched = c.fetch_batching == Context::FetchBatching::On ||
                             (c.fetch_batching == Context::FetchBatching::Auto &&
                              (((c.batching_device || march_cost) && block > 1) || loop_capped));
        if (batched)
            plan->setup.flags |= CSK_FLAG_BATCHED_FETCH | (c.light_batch == 8 || loop_capped ? CSK_FLAG_LIGHT_BATCH_8 : 0u);
        // The column incidence acts on the octaves beyond the first: with one octave (`paper`,
        // single scattering) its column would be computed for nothing (an H200, 2026-12-25:
        // +4-6% of the cloud pass).
        if (c.column_incidence && (plan->setup.flags & CSK_FLAG_CLOUDS) && settings.scattering_octaves > 1)
            plan->setup.flags |= CSK_FLAG_COLUMN_INCIDENCE;
        if (!(plan->setup.flags & CSK_FLAG_CLOUDS) && !march_cost) plan->setup.flags |= sky_tile_flag(c.sky_tile);
        // Before anything of the view changes (its temporal images below).
        if ((frame.flags & CSK_FRAME_AFTER_PREPARE) && c.init.last_prepare_cmd != cmd)
            return log.fail(CSK_ERROR_INVALID_STATE, CSK_LOG_ID_NOT_AFTER_PREPARE,
                            "frame %llu has CSK_FRAME_AFTER_PREPARE, but its command buffer is not the one the "
                            "context's last csk_vk_cmd_prepare recorded into",
                            static_cast<unsigned long long>(frame.frame_index));
    }

    // The view's own part: its temporal images and the block this frame marches (no lock: one
    // thread per view). After a dropped frame (the host's CSK_FRAME_RESET_HISTORY) the images
    // may never have been put in GENERAL: they are transitioned again, the history void.
    bool layout_ready = false;
    if (block > 1) {
        TemporalViewState& t = v.temporal;
        r = c.temporal.ensure_images(c.env(), t, v.width, v.height);
        if (r != CSK_SUCCESS) return r;
        layout_ready = t.layout_recorded && !(frame.flags & CSK_FRAME_RESET_HISTORY);
        block = temporal_block(frame, settings, block, layout_ready, v.temporal_history, plan->setup);
        // Parts per ray: the 4x4 patterns only (a fast turn's 2x2 marches whole rays), where
        // the device gains from them (Context::march_parts; the cost diagnostic counts them as a
        // GPU would run them).
        // With several layers or the thin high layer whole rays (the parts' cuts follow one
        // layer's stretches).
        plan->parts = block == 4 && (c.march_parts || march_cost) && plan->setup.uniforms.layer_count.x <= 1 &&
                              plan->setup.uniforms.cirrus.y <= 0.0f
                          ? settings.march_segments
                          : 1u;
        plan->setup.flags |= march_parts_flag(plan->parts);
    }

    // The pipelines and the initialisation, under the lock again.
    {
        std::lock_guard<std::mutex> lock(c.mutex);
        const PassEnvironment env = c.env();
        if (block > 1) {
            r = c.clouds.pipeline(env, OutputFormat::Rgba16f, OutputFormat::Rgba16f,
                                  plan->setup.flags | CSK_FLAG_TEMPORAL_MARCH, &plan->cloud_pipeline);
            if (r == CSK_SUCCESS)
                r = c.temporal.pipeline(env, plan->color_format,
                                        frame.cloud ? plan->cloud_format : OutputFormat::Rgba16f,
                                        (frame.cloud ? CSK_FLAG_CLOUD_OUTPUT : 0u) |
                                            (plan->scene_depth ? CSK_FLAG_SCENE : 0u) |
                                            (march_cost ? CSK_FLAG_MARCH_COST : 0u) |
                                            (c.staged_temporal ? CSK_FLAG_STAGED_SAMPLES : 0u) |
                                            march_parts_flag(plan->parts),
                                        &plan->temporal_pipeline);
        } else {
            // The cost diagnostic writes the cloud image in dispatch order, not per pixel.
            if (frame.cloud && !march_cost)
                plan->setup.flags |= CSK_FLAG_CLOUD_OUTPUT | (fetch_counts ? CSK_FLAG_FETCH_COUNTS : 0u) |
                                     (cloud_distance ? CSK_FLAG_CLOUD_DISTANCE : 0u);
            r = c.clouds.pipeline(env, plan->color_format, plan->cloud_format, plan->setup.flags,
                                  &plan->cloud_pipeline);
        }
        if (r == CSK_SUCCESS && v.shadow.enabled) r = c.shadow.pipeline(env, plan->setup.flags, &plan->shadow_pipeline);
        if (r == CSK_SUCCESS && v.shadow.enabled && c.light_shafts)
            r = c.shadow.shafts_pipeline(env, &plan->shafts_pipeline);
        if (r == CSK_SUCCESS && (plan->setup.flags & CSK_FLAG_LAYER_MAP))
            r = c.shadow.pipeline(env, plan->setup.flags | CSK_FLAG_LAYER_DEPTHS, &plan->layer_shadow_pipeline);
        plan->layer_content = layer_shadow_content(settings, plan->setup.flags, 0);
        if (r != CSK_SUCCESS) return r;
        // Decided by the calls alone, never by how far the GPU has got (checked above).
        const bool after_prepare = (frame.flags & CSK_FRAME_AFTER_PREPARE) != 0;
        plan->initialise = initialisation_pending(c) && !(after_prepare && c.init.last_prepare_generated);
        plan->seed = c.init.seed;
        // This frame will carry the initialisation (should it fail below, the next one that
        // records gets the same serial, so the rule holds).
        if (plan->initialise && v.init_first_serial == 0) v.init_first_serial = v.timeline.next_serial();
    }

    // The view's history, once nothing can fail any more.
    if (block > 1) {
        TemporalViewState& t = v.temporal;
        plan->history_layouts = !layout_ready;
        t.layout_recorded = true;
        setup_temporal(frame, settings, block, layout_ready, &v.temporal_history, &plan->setup);
    }
    *out_view = &v;
    return CSK_SUCCESS;
}

} // namespace

csk_result record_frame(Context& c, VkCommandBuffer cmd, const csk_frame& frame) {
    View* view = nullptr;
    FramePlan plan;
    csk_result r = check_frame(c, cmd, frame, &view, &plan);
    if (r != CSK_SUCCESS) return r;
    View& v = *view;
    const PassEnvironment env = c.env();
    const vk::Functions& fn = c.device.fn;
    const uint32_t slot = uint32_t(frame.frame_index % c.frames_in_flight);
    vk::Recording timing(c.device, &v.timeline, cmd, slot, frame.frame_index);

    // The shared content and the weather, under the lock: views recording on other threads
    // meet here, and each staged update goes into exactly one recording.
    VkImageView weather = VK_NULL_HANDLE, weather_target = VK_NULL_HANDLE, stand_in = VK_NULL_HANDLE;
    LayerShadowContent content = plan.layer_content; // with the weather's updates below
    {
        std::lock_guard<std::mutex> lock(c.mutex);
        if (plan.initialise) record_initialisation(c, cmd, timing, plan.seed);
        const float shown = c.weather.begin_frame(frame.time_s);
        c.weather.record_updates(env, cmd, timing, &v.timeline, timing.serial(), shown);
        plan.setup.uniforms.light.z = c.weather.end_frame(frame.time_s);
        weather = c.weather.weather_view();
        weather_target = c.weather.target_view();
        stand_in = c.weather.stand_in_view();
        content.weather_updates = c.weather.updates_recorded();
    }

    const csk_vk_image* depth = plan.scene_depth;
    VkImageMemoryBarrier in[9] = {barrier_into_compute_write(*frame.color, plan.composite_over_scene)};
    VkImageMemoryBarrier out[3] = {barrier_out_of_compute_write(*frame.color)};
    VkPipelineStageFlags before = frame.color->stage_before, after = frame.color->stage_after;
    uint32_t in_count = 1, out_count = 1;
    if (depth) {
        in[in_count++] = barrier_into_depth_read(*depth);
        out[out_count++] = barrier_out_of_depth_read(*depth);
        before |= depth->stage_before;
        after |= depth->stage_after;
    }
    if (frame.cloud) {
        in[in_count++] = barrier_into_compute_write(*frame.cloud);
        out[out_count++] = barrier_out_of_compute_write(*frame.cloud);
        before |= frame.cloud->stage_before;
        after |= frame.cloud->stage_after;
    }
    TemporalViewState& t = v.temporal;
    const bool temporal = plan.temporal_pipeline != VK_NULL_HANDLE;
    if (temporal) {
        // The view's images are rewritten whole each frame (the previous frame's reads of
        // them came first); the history being read only needs its layout until proven.
        const uint32_t write = 1 - t.history_read;
        for (const vk::Image* image : {&t.march_color, &t.march_depth, &t.history[write], &t.samples[write]})
            in[in_count++] = barrier_to_rewrite(image->image);
        if (plan.history_layouts)
            for (const vk::Image* image : {&t.history[t.history_read], &t.samples[t.history_read]})
                in[in_count++] = image_barrier(image->image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                                               VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL);
        before |= VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    }
    fn.vkCmdPipelineBarrier(cmd, before ? before : VkPipelineStageFlags(VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT),
                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0, nullptr, in_count, in);

    // The sky's tables of this view and frame.
    gpu::AtmospherePush sky_push{};
    const gpu::FrameUniforms& u = plan.setup.uniforms;
    sky_push.sun_radius = glm::vec4(glm::vec3(u.sun), u.atmosphere.x);
    sky_push.aerial = glm::vec4(u.atmosphere.y, 0.0f, 0.0f, 0.0f);
    sky_push.world_from_clip = u.world_from_clip;
    c.atmosphere.record_view(env, cmd, timing, v.timeline, v.atmosphere, sky_push);

    // The view's cloud shadow map and layer shadow map: this frame's cascades, before the ground
    // and the clouds that read them, timed together as "cloud_shadow" (a frame's timings have
    // room for no more passes: csk_timings). The layer shadow map is made whole again where its
    // cascades may hold other clouds: after frames without it, or once the settings or the
    // weather changed (what the wind moves, it follows in turn).
    const glm::dvec3 camera(frame.camera_position[0], frame.camera_position[1], frame.camera_position[2]);
    const glm::dvec3 sun =
        glm::normalize(glm::dvec3(frame.sun_direction[0], frame.sun_direction[1], frame.sun_direction[2]));
    const bool reset = (frame.flags & CSK_FRAME_RESET_HISTORY) != 0;
    ShadowViewState& layers = v.layer_shadow;
    const bool renew_layers = reset || !layers.used_last_frame || !(layers.content == content);
    const bool shadow_due = plan.shadow_pipeline && ShadowPass::due(v.shadow, reset);
    const bool layers_due = plan.layer_shadow_pipeline && ShadowPass::due(layers, renew_layers);
    const ShadowPass::Fields fields{c.noise.base_view(), c.noise.detail_view(), weather, weather_target};
    const bool shafts = plan.shafts_pipeline && (shadow_due || v.shadow.recorded);
    if (shadow_due || layers_due || shafts) timing.begin_pass(ShadowPass::kTimingName);
    if (shadow_due)
        c.shadow.record(env, cmd, v.shadow, slot, v.clouds.uniforms.buffer, slot * v.clouds.uniform_stride,
                        plan.shadow_pipeline, fields, camera, sun, reset, frame.frame_index, &plan.setup.uniforms);
    else if (plan.shadow_pipeline)
        ShadowPass::fill_lookup(v.shadow, camera, &plan.setup.uniforms);
    if (layers_due)
        c.shadow.record(env, cmd, layers, slot, v.clouds.uniforms.buffer, slot * v.clouds.uniform_stride,
                        plan.layer_shadow_pipeline, fields, camera, sun, renew_layers, frame.frame_index,
                        &plan.setup.uniforms);
    else if (plan.layer_shadow_pipeline)
        ShadowPass::fill_lookup(layers, camera, &plan.setup.uniforms);
    else
        ShadowPass::clear_layer_lookup(&plan.setup.uniforms);
    // The cloud shadow map shadows the air too: the light shafts (csk_sky_pass.glsl), from a
    // volume made every frame (it follows the camera).
    if (shafts) {
        c.shadow.record_shafts(env, cmd, v.shadow, slot, v.clouds.uniforms.buffer, slot * v.clouds.uniform_stride,
                               plan.shafts_pipeline, fields);
        plan.setup.uniforms.shadow.z = 1.0f;
    }
    if (shadow_due || layers_due || shafts) timing.end_pass();
    layers.used_last_frame = plan.layer_shadow_pipeline != VK_NULL_HANDLE;
    layers.content = content;

    const VkSampler sky_sampler = c.atmosphere.sampler();
    const SkyTableDescriptors sky{{sky_sampler, c.atmosphere.transmittance_view(), VK_IMAGE_LAYOUT_GENERAL},
                                  {sky_sampler, v.atmosphere.sky_view.view, VK_IMAGE_LAYOUT_GENERAL},
                                  {sky_sampler, v.atmosphere.aerial.view, VK_IMAGE_LAYOUT_GENERAL},
                                  c.shadow.lookup_descriptor(v.shadow),
                                  {sky_sampler, v.atmosphere.aerial_sun.view, VK_IMAGE_LAYOUT_GENERAL},
                                  c.shadow.shafts_descriptor(v.shadow)};

    if (!temporal) {
        const CloudPassImages pass_images{c.noise.base_view(), c.noise.detail_view(), weather,
                                          frame.color->view, frame.cloud ? frame.cloud->view : VK_NULL_HANDLE,
                                          depth ? depth->view : VK_NULL_HANDLE, weather_target, sky, stand_in,
                                          c.shadow.lookup_descriptor(layers)};
        const uint32_t per = sky_tile_of(plan.setup.flags); // pixels per axis an invocation shades
        c.clouds.record(env, cmd, timing, v.clouds, slot, plan.setup.uniforms, plan.cloud_pipeline, pass_images,
                        (v.width + per - 1) / per, (v.height + per - 1) / per);
    } else {
        const CloudPassImages march_images{c.noise.base_view(), c.noise.detail_view(), weather,
                                           t.march_color.view, t.march_depth.view, depth ? depth->view : VK_NULL_HANDLE,
                                           weather_target, sky, stand_in, c.shadow.lookup_descriptor(layers)};
        c.clouds.record(env, cmd, timing, v.clouds, slot, plan.setup.uniforms, plan.cloud_pipeline, march_images,
                        plan.setup.uniforms.extent.z, plan.setup.uniforms.extent.w, plan.parts);
        VkMemoryBarrier samples{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        samples.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        samples.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
        fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1,
                                &samples, 0, nullptr, 0, nullptr);
        c.temporal.record(env, cmd, timing, t, slot, v.clouds.uniforms, slot * v.clouds.uniform_stride,
                          sizeof(gpu::FrameUniforms), plan.temporal_pipeline,
                          {frame.color->view, frame.cloud ? frame.cloud->view : VK_NULL_HANDLE,
                           c.clouds.scene_depth_descriptor(depth ? depth->view : VK_NULL_HANDLE, stand_in), sky});
    }

    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                            after ? after : VkPipelineStageFlags(VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT), 0, 0, nullptr,
                            0, nullptr, out_count, out);
    timing.end();
    // A frame after a dropped one: the dropped frames' command buffers hold nothing that runs.
    if (frame.flags & CSK_FRAME_RESET_HISTORY)
        for (VkCommandBuffer& used : v.slot_command_buffers) used = VK_NULL_HANDLE;
    v.slot_command_buffers[slot] = cmd;
    v.has_rendered = true;
    v.last_frame_index = frame.frame_index;
    return CSK_SUCCESS;
}

csk_result record_prepare(Context& c, VkCommandBuffer cmd) {
    std::lock_guard<std::mutex> lock(c.mutex); // prepare recordings are rare: record under the lock
    const bool initialise = initialisation_pending(c);
    c.init.last_prepare_cmd = cmd;
    c.init.last_prepare_generated = initialise;
    if (!initialise && !c.weather.has_unrecorded()) return CSK_SUCCESS;
    Initialisation& init = c.init;
    if (initialise && init.prepare_first_serial == 0) init.prepare_first_serial = init.prepare_timeline.next_serial();
    vk::Recording timing(c.device, &init.prepare_timeline, cmd, 0, 0);
    if (initialise) record_initialisation(c, cmd, timing, init.seed);
    c.weather.record_updates(c.env(), cmd, timing, &init.prepare_timeline, timing.serial(), c.weather.shown_blend());
    timing.end();
    return CSK_SUCCESS;
}

csk_result record_weather_image_update(Context& c, VkCommandBuffer cmd, const csk_vk_weather_image_update& update,
                                       int map) {
    csk_result r = c.weather.check_image_update(c.device, c.logger, update);
    if (r != CSK_SUCCESS) return r;
    std::lock_guard<std::mutex> lock(c.mutex);
    // Not timed (the host's command buffer holds no slot of ours); the marker frees the
    // staging of the updates recorded first.
    vk::Timeline& markers = c.weather.upload_timeline();
    vk::Recording timing(c.device, &markers, cmd, 0, 0);
    c.weather.record_updates(c.env(), cmd, timing, &markers, timing.serial(), c.weather.shown_blend(), &update, map);
    timing.end();
    return CSK_SUCCESS;
}

} // namespace csk
