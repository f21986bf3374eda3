#include "weather_pass.h"

#include "cloudsky_spirv/csk_spv_weather.h"

namespace csk {

csk_result WeatherPass::create(const PassEnvironment& env) {
    // Written through a UINT view, sampled as UNORM: see NoisePass::create.
    csk_result r = vk::create_image(env.device, VK_IMAGE_TYPE_2D, VK_FORMAT_R8G8B8A8_UNORM,
                                    {CSK_WEATHER_SIZE, CSK_WEATHER_SIZE, 1},
                                    VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, "weather map", &map_,
                                    VK_FORMAT_R8G8B8A8_UINT);
    if (r == CSK_SUCCESS)
        r = vk::create_storage_image_kernel(env.device, env.pipeline_cache, {csk_spv_weather, sizeof csk_spv_weather},
                                            sizeof(gpu::GenPushConstants), map_.storage_view, "weather generation",
                                            &kernel_);
    return r;
}

void WeatherPass::destroy(const PassEnvironment& env) {
    vk::destroy_storage_image_kernel(env.device, kernel_);
    vk::destroy_image(env.device, map_);
}

void WeatherPass::record(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing,
                         uint32_t seed) const {
    const vk::Functions& fn = env.device.fn;
    VkImageMemoryBarrier b =
        image_barrier(map_.image, 0, VK_ACCESS_SHADER_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL);
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 1, &b);
    timing.begin_pass(kTimingName);
    const gpu::GenPushConstants push{glm::uvec4(CSK_WEATHER_SIZE, CSK_WEATHER_SIZE, 1, seed)};
    const uint32_t groups[3] = {CSK_WEATHER_SIZE / CSK_IMAGE_GROUP, CSK_WEATHER_SIZE / CSK_IMAGE_GROUP, 1};
    vk::dispatch_storage_image_kernel(env.device, cmd, kernel_, &push, groups);
    timing.end_pass();
    b = image_barrier(map_.image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT, VK_IMAGE_LAYOUT_GENERAL,
                      VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 1, &b);
}

} // namespace csk
