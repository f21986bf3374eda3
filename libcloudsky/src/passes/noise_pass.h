// Pass 1a: the two tileable noise volumes (base 128^3: Perlin-Worley + Worley fBm; detail
// 32^3: high-frequency Worley), generated on the GPU from the formulas in
// shaders/include/csk_noise.glsl. Recorded while the content of the current seed is not
// proven to exist on the GPU (context.cpp), by csk_vk_cmd_prepare or by a frame.
#pragma once

#include "pass.h"

#include "../vk/vk_pipeline.h"

namespace csk {

class NoisePass {
  public:
    static constexpr const char* kTimingName = "noise";

    csk_result create(const PassEnvironment& env);
    void destroy(const PassEnvironment& env);

    // Overwrites both volumes with the noise of `seed` and leaves them SHADER_READ_ONLY for
    // compute reads. Their old contents are discarded, so this is valid whether or not any
    // earlier recording reached the GPU.
    void record(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing, uint32_t seed) const;

    VkImageView base_view() const { return base_.view; }
    VkImageView detail_view() const { return detail_.view; }
    VkDeviceSize gpu_bytes() const { return base_.bytes() + detail_.bytes(); }

  private:
    vk::Image base_, detail_;
    vk::StorageImageKernel base_kernel_, detail_kernel_;
};

} // namespace csk
