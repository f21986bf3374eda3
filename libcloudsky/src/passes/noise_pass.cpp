#include "noise_pass.h"

#include "cloudsky_spirv/csk_spv_noise_base.h"
#include "cloudsky_spirv/csk_spv_noise_detail.h"

namespace csk {

csk_result NoisePass::create(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    // Sampled as UNORM, written through a UINT view: the shaders round each texel
    // themselves. A float stored into a UNORM image may be truncated instead of rounded (the
    // NVIDIA driver does), which biases every texel by half a step (docs/validation.md).
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    const VkFormat sampled = VK_FORMAT_R8G8B8A8_UNORM, written = VK_FORMAT_R8G8B8A8_UINT;
    csk_result r = vk::create_image(d, VK_IMAGE_TYPE_3D, sampled,
                                    {CSK_BASE_NOISE_SIZE, CSK_BASE_NOISE_SIZE, CSK_BASE_NOISE_SIZE}, usage,
                                    "base noise", &base_, written);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_3D, sampled,
                             {CSK_DETAIL_NOISE_SIZE, CSK_DETAIL_NOISE_SIZE, CSK_DETAIL_NOISE_SIZE}, usage,
                             "detail noise", &detail_, written);
    if (r == CSK_SUCCESS)
        r = vk::create_storage_image_kernel(d, env.pipeline_cache, {csk_spv_noise_base, sizeof csk_spv_noise_base},
                                            sizeof(gpu::GenPushConstants), base_.storage_view,
                                            "base noise generation", &base_kernel_);
    if (r == CSK_SUCCESS)
        r = vk::create_storage_image_kernel(d, env.pipeline_cache,
                                            {csk_spv_noise_detail, sizeof csk_spv_noise_detail},
                                            sizeof(gpu::GenPushConstants), detail_.storage_view,
                                            "detail noise generation", &detail_kernel_);
    return r;
}

void NoisePass::destroy(const PassEnvironment& env) {
    vk::destroy_storage_image_kernel(env.device, base_kernel_);
    vk::destroy_storage_image_kernel(env.device, detail_kernel_);
    vk::destroy_image(env.device, base_);
    vk::destroy_image(env.device, detail_);
}

void NoisePass::record(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing, uint32_t seed) const {
    const vk::Functions& fn = env.device.fn;
    // Earlier frames may still sample the volumes (earlier in submission order): wait for
    // their reads before overwriting.
    VkImageMemoryBarrier to_write[2] = {
        barrier_to_rewrite(base_.image),
        barrier_to_rewrite(detail_.image),
    };
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 2, to_write);
    timing.begin_pass(kTimingName);
    const uint32_t nb = CSK_BASE_NOISE_SIZE / CSK_NOISE_GROUP, nd = CSK_DETAIL_NOISE_SIZE / CSK_NOISE_GROUP;
    const gpu::GenPushConstants base_push{glm::uvec4(CSK_BASE_NOISE_SIZE, CSK_BASE_NOISE_SIZE, CSK_BASE_NOISE_SIZE, seed)};
    const gpu::GenPushConstants detail_push{
        glm::uvec4(CSK_DETAIL_NOISE_SIZE, CSK_DETAIL_NOISE_SIZE, CSK_DETAIL_NOISE_SIZE, seed)};
    const uint32_t base_groups[3] = {nb, nb, nb}, detail_groups[3] = {nd, nd, nd};
    vk::dispatch_storage_image_kernel(env.device, cmd, base_kernel_, &base_push, base_groups);
    vk::dispatch_storage_image_kernel(env.device, cmd, detail_kernel_, &detail_push, detail_groups);
    timing.end_pass();
    VkImageMemoryBarrier to_read[2];
    for (int i = 0; i < 2; ++i)
        to_read[i] = image_barrier(to_write[i].image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                                   VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 2, to_read);
}

} // namespace csk
