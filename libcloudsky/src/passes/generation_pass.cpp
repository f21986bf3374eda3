// Noise volumes and the default weather map, generated on the GPU from the formulas in
// shaders/include/csk_noise.glsl. Recorded by the first frame and after a seed change.
#include "../context.h"

namespace csk {

void record_generation(Context& c, VkCommandBuffer cmd, PassTimer& timer) {
    const vk::Functions& fn = c.device.fn;
    vk::Image* targets[3] = {&c.base_noise, &c.detail_noise, &c.weather};

    // Earlier frames may still sample these images (same queue, earlier in submission
    // order): wait for their reads before overwriting. Contents are discarded.
    VkImageMemoryBarrier to_write[3];
    for (int i = 0; i < 3; ++i) {
        to_write[i] = {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
        to_write[i].srcAccessMask = 0;
        to_write[i].dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        to_write[i].oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        to_write[i].newLayout = VK_IMAGE_LAYOUT_GENERAL;
        to_write[i].srcQueueFamilyIndex = to_write[i].dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        to_write[i].image = targets[i]->image;
        to_write[i].subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    }
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                            0, 0, nullptr, 0, nullptr, 3, to_write);

    const uint32_t seed = c.settings.seed;
    auto dispatch = [&](int index, uint32_t sx, uint32_t sy, uint32_t sz, uint32_t group) {
        gpu::GenPushConstants push{glm::uvec4(sx, sy, sz, seed)};
        fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, c.gen_pipelines[index]);
        fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, c.gen_pipeline_layout, 0, 1,
                                   &c.gen_sets[index], 0, nullptr);
        fn.vkCmdPushConstants(cmd, c.gen_pipeline_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
        const uint32_t gz = sz == 1 ? 1 : (sz + group - 1) / group;
        fn.vkCmdDispatch(cmd, (sx + group - 1) / group, (sy + group - 1) / group, gz);
    };
    timer.begin("noise");
    dispatch(0, CSK_BASE_NOISE_SIZE, CSK_BASE_NOISE_SIZE, CSK_BASE_NOISE_SIZE, CSK_NOISE_GROUP);
    dispatch(1, CSK_DETAIL_NOISE_SIZE, CSK_DETAIL_NOISE_SIZE, CSK_DETAIL_NOISE_SIZE, CSK_NOISE_GROUP);
    timer.end();
    timer.begin("weather");
    dispatch(2, CSK_WEATHER_SIZE, CSK_WEATHER_SIZE, 1, CSK_IMAGE_GROUP);
    timer.end();

    VkImageMemoryBarrier to_read[3];
    for (int i = 0; i < 3; ++i) {
        to_read[i] = to_write[i];
        to_read[i].srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        to_read[i].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
        to_read[i].oldLayout = VK_IMAGE_LAYOUT_GENERAL;
        to_read[i].newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    }
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                            0, 0, nullptr, 0, nullptr, 3, to_read);
    c.generated = true;
    c.generated_seed = seed;
}

} // namespace csk
