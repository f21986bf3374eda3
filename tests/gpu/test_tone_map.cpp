// cloudsky-sim's window tone map (sample_sim/window/tone_map.h) against the PNG writer's
// curve (image_io.cpp): the window shows what the PNG shows. lavapipe, validation on.
#include "gpu_environment.h"

#include "image_io.h"
#include "window/tone_map.h"

#include <cmath>
#include <cstring>
#include <vector>

namespace {

float half_to_float(uint16_t h) {
    const uint32_t sign = uint32_t(h >> 15) << 31, exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
    uint32_t bits;
    if (exponent == 0) {
        const float value = std::ldexp(float(mantissa), -24);
        return sign ? -value : value;
    }
    if (exponent == 31) bits = sign | 0x7f800000u | (mantissa << 13);
    else bits = sign | ((exponent + 112) << 23) | (mantissa << 13);
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}

// The tone map of `radiance` (RGBA32F, width x 1) read back as floats.
std::vector<float> tone_map(const std::vector<float>& radiance, float exposure, bool encode_srgb) {
    host::HeadlessVulkan& vk = gpu::vulkan();
    const uint32_t width = uint32_t(radiance.size() / 4);
    std::string error;
    host::HostImage color;
    EXPECT_TRUE(vk.create_image(width, 1, VK_FORMAT_R32G32B32A32_SFLOAT,
                                VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, &color, &error))
        << error;
    EXPECT_TRUE(vk.upload(color, radiance.data(), radiance.size() * sizeof(float), VK_IMAGE_LAYOUT_GENERAL,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, &error))
        << error;
    sim::ToneMap map;
    EXPECT_TRUE(map.init(vk, &error)) << error;
    bool recorded = false;
    EXPECT_TRUE(vk.run_commands(
        [&](VkCommandBuffer cmd) {
            recorded = map.record(cmd, color, VK_IMAGE_LAYOUT_GENERAL, exposure, encode_srgb, &error);
            VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
            b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
            b.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
            b.oldLayout = VK_IMAGE_LAYOUT_GENERAL;
            b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
            b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            b.image = map.output().image;
            b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                                 nullptr, 0, nullptr, 1, &b);
        },
        &error))
        << error;
    EXPECT_TRUE(recorded) << error;
    std::vector<uint8_t> bytes;
    EXPECT_TRUE(vk.read_bytes(map.output(), 8, &bytes, &error)) << error;
    std::vector<float> out(bytes.size() / 2);
    for (size_t i = 0; i < out.size(); ++i) {
        uint16_t h;
        std::memcpy(&h, &bytes[2 * i], 2);
        out[i] = half_to_float(h);
    }
    map.destroy();
    vk.destroy_image(color);
    return out;
}

TEST(ToneMap, TheWindowShowsWhatThePngShows) {
    gpu::ValidationCheck validation;
    // Radiances from black to far above the physical sky's (1.5 at the horizon), negative too.
    std::vector<float> radiance;
    for (float v : {-1.0f, 0.0f, 0.001f, 0.02f, 0.3f, 1.0f, 1.5f, 3.0f, 10.0f, 200.0f})
        radiance.insert(radiance.end(), {v, 0.5f * v, 2.0f * v, 1.0f});
    const double exposure = 0.3;
    const std::vector<float> srgb = tone_map(radiance, float(exposure), true);
    const std::vector<float> linear = tone_map(radiance, float(exposure), false);
    ASSERT_EQ(srgb.size(), radiance.size());
    ASSERT_EQ(linear.size(), radiance.size());
    for (size_t i = 0; i < radiance.size(); ++i) {
        if (i % 4 == 3) {
            EXPECT_EQ(srgb[i], 1.0f);
            continue;
        }
        // The PNG's value (ACES fit, then sRGB) to half precision and well within an 8-bit step.
        const float png = sim::tone_map_channel(radiance[i], exposure);
        EXPECT_NEAR(srgb[i], png, 1.5e-3) << "radiance " << radiance[i];
        // Without the encoding, what an sRGB swapchain's blit encodes into the same value.
        const float l = linear[i];
        const float encoded = l <= 0.0031308f ? 12.92f * l : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
        EXPECT_NEAR(encoded, png, 1.5e-3) << "radiance " << radiance[i];
        EXPECT_GE(l, 0.0f);
        EXPECT_LE(l, 1.0f);
    }
}

} // namespace
