// The cloud pass's pipelines: one per (colour format, cloud format, specialization
// flags), created the first time a frame needs it and kept for the context's lifetime.
#include "../context.h"

#include "../vk/vk_pipeline.h"

namespace csk {

csk_result get_cloud_pipeline(Context& c, ColorFormat color, CloudFormat cloud, uint32_t flags,
                              VkPipeline* out) {
    const size_t index = (size_t(color) * size_t(CloudFormat::Count) + size_t(cloud)) * kCloudFlagCombinations +
                         (flags & (kCloudFlagCombinations - 1));
    VkPipeline& slot = c.cloud_pipelines[index];
    if (!slot) {
        csk_result r = vk::create_compute_pipeline(c.device, c.pipeline_cache,
                                                   c.cloud_modules[uint32_t(color)][uint32_t(cloud)],
                                                   c.cloud_pipeline_layout, flags, "cloud pass", &slot);
        if (r != CSK_SUCCESS) return r;
    }
    *out = slot;
    return CSK_SUCCESS;
}

} // namespace csk
