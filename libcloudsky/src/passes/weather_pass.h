// Pass 1b: the weather map (512^2 RGBA8: R coverage, B cloud type, G free), periodic over
// `world_period_m`. Today it holds the default weather generated from the seed on the GPU
// (shaders/weather.comp); recorded together with the noise volumes.
#pragma once

#include "pass.h"

#include "../vk/vk_pipeline.h"

namespace csk {

class WeatherPass {
  public:
    static constexpr const char* kTimingName = "weather";

    csk_result create(const PassEnvironment& env);
    void destroy(const PassEnvironment& env);

    // Overwrites the map with the default weather of `seed`, leaving it SHADER_READ_ONLY for
    // compute reads; valid whatever earlier recordings did (old contents are discarded).
    void record(const PassEnvironment& env, VkCommandBuffer cmd, vk::Recording& timing, uint32_t seed) const;

    VkImageView view() const { return map_.view; }
    VkDeviceSize gpu_bytes() const { return map_.bytes(); }

  private:
    vk::Image map_;
    vk::StorageImageKernel kernel_;
};

} // namespace csk
