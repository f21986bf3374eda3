// Draws a scene::Scene with Vulkan raster passes (geometry is what fragment shaders are
// for; the cloud passes stay compute): colour and depth for cloudsky to composite over.
#pragma once

#include "scene.h"

#include "host/headless_vulkan.h"

#include <cloudsky/cloudsky_vulkan.h>

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace scene {

struct DrawCamera {
    std::array<double, 3> position;
    std::array<float, 16> view;       // column-major world-to-view rotation (host::view_matrix)
    // Column-major Vulkan projection, reversed Z with an infinite far plane
    // (host::projection_matrix(pose, aspect, true)): the renderer's depth test is GREATER.
    std::array<float, 16> projection;
    std::array<float, 3> sun;         // unit vector toward the sun
    float sun_radiance = 20.0f, ambient = 1.2f;
    // The scene's vehicle meshes (Mesh::vehicle): where they stand, at a pose (position, and
    // the object-to-world rotation, column-major 3x3), or not at all (a cockpit view).
    enum class Vehicle { Static, Posed, Hidden } vehicle = Vehicle::Static;
    std::array<double, 3> vehicle_position{0.0, 0.0, 0.0};
    std::array<double, 9> vehicle_rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
    // cloudsky's cloud shadow map for the sun's light (csk_vk_view_get_cloud_shadow for
    // `position`), or none (NULL, or not ready): the scene in full sun.
    const csk_vk_cloud_shadow* cloud_shadow = nullptr;
};

class SceneRenderer {
  public:
    SceneRenderer() = default;
    ~SceneRenderer() { destroy(); }
    SceneRenderer(const SceneRenderer&) = delete;
    SceneRenderer& operator=(const SceneRenderer&) = delete;

    // Uploads the scene's meshes and textures and builds the pipeline for colour and depth
    // targets of these formats.
    bool init(host::HeadlessVulkan& vulkan, const Scene& scene, VkFormat color_format, VkFormat depth_format,
              std::string* error);
    void destroy();

    // Records the render pass: clears `color` and `depth` (to the far plane, depth 1), draws
    // every mesh. Afterwards `color` is in GENERAL (written at COLOR_ATTACHMENT_OUTPUT with
    // COLOR_ATTACHMENT_WRITE) and `depth` in SHADER_READ_ONLY_OPTIMAL (written at
    // LATE_FRAGMENT_TESTS with DEPTH_STENCIL_ATTACHMENT_WRITE). `color` needs usage
    // COLOR_ATTACHMENT, `depth` DEPTH_STENCIL_ATTACHMENT; their earlier uses must have ended
    // by COMPUTE_SHADER or TRANSFER (the pass waits on those stages).
    bool record(VkCommandBuffer cmd, const host::HostImage& color, const host::HostImage& depth,
                const DrawCamera& camera, std::string* error);

  private:
    struct GpuMesh {
        VkBuffer vertices = VK_NULL_HANDLE, indices = VK_NULL_HANDLE;
        VkDeviceMemory memory = VK_NULL_HANDLE;
        uint32_t index_count = 0;
        std::array<double, 3> origin;
        uint32_t material = 0;
        bool vehicle = false;
    };
    bool upload(const Scene& scene, std::string* error);
    bool upload_texture(const Texture& texture, std::string* error);
    VkFramebuffer framebuffer(const host::HostImage& color, const host::HostImage& depth, std::string* error);
    bool create_shadow_lookup(std::string* error);

    host::HeadlessVulkan* vulkan_ = nullptr;
    VkRenderPass render_pass_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
    VkSampler sampler_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    std::vector<host::HostImage> textures_;       // [0]: 1x1 white, for materials without one
    std::vector<VkDescriptorSet> texture_sets_;   // one per texture
    std::vector<std::array<float, 4>> material_colors_;
    std::vector<int> material_textures_;          // index into textures_
    std::vector<GpuMesh> meshes_;
    std::map<std::pair<VkImageView, VkImageView>, VkFramebuffer> framebuffers_;
    // The cloud shadow lookup (set 1): per recording a slot of kShadowSlots in turn, each a
    // uniform block (ShadowUniforms) and a set naming it and the map (or a 1x1 stand-in).
    static constexpr uint32_t kShadowSlots = 8; // at least the frames in flight
    VkDescriptorSetLayout shadow_set_layout_ = VK_NULL_HANDLE;
    VkDescriptorPool shadow_pool_ = VK_NULL_HANDLE;
    std::array<VkDescriptorSet, kShadowSlots> shadow_sets_{};
    host::HostBuffer shadow_uniforms_;
    host::HostImage shadow_stand_in_; // in GENERAL
    VkSampler shadow_sampler_ = VK_NULL_HANDLE;
    uint32_t next_shadow_slot_ = 0;
};

// Metres from the camera to the depth image's surface along each pixel ray (+inf where the
// depth is the far plane), for the standard-Z projection `camera.projection`.
std::vector<float> distances_from_depth(const std::vector<float>& depth, uint32_t width, uint32_t height,
                                        const DrawCamera& camera);

} // namespace scene
