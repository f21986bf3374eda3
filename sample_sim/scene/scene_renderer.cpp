#include "scene_renderer.h"

#include "scene_spirv.h" // generated: kSceneVert, kSceneFrag (sample_sim/CMakeLists.txt)

#include <glm/glm.hpp>

#include <cmath>
#include <cstring>
#include <limits>

namespace scene {
namespace {

// Floats per interleaved vertex: position 3, normal 3, uv 2, colour 4 (scene.vert's inputs).
constexpr uint32_t kVertexFloats = 12;

std::string vk_failure(const char* what, VkResult r) {
    return std::string(what) + " failed (VkResult " + std::to_string(int(r)) + ")";
}

VkShaderModule make_module(VkDevice device, const uint32_t* code, size_t bytes) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = bytes;
    info.pCode = code;
    VkShaderModule m = VK_NULL_HANDLE;
    vkCreateShaderModule(device, &info, nullptr, &m);
    return m;
}

struct Push {
    float clip_from_object[16];
    float base_color[4];
    float sun[4];
    float light[4];
};

// The fragment shader's cloud shadow lookup (set 1, binding 0; scene.frag's ShadowUniforms).
struct ShadowUniforms {
    float world_from_clip[16]; // clip -> camera-relative position (the scene's projection and view)
    float shadow_from_camera[4][16];
    float shadow[4];   // x cascades (0: no map), y margin
    float viewport[4]; // xy size, zw 1 / size
};

glm::dmat4 to_dmat4(const std::array<float, 16>& m) {
    glm::dmat4 r;
    for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) r[c][k] = double(m[size_t(c * 4 + k)]);
    return r;
}

} // namespace

bool SceneRenderer::init(host::HeadlessVulkan& vulkan, const Scene& scene, VkFormat color_format,
                         VkFormat depth_format, std::string* error) {
    destroy();
    vulkan_ = &vulkan;
    VkDevice device = vulkan.device();

    VkAttachmentDescription attachments[2] = {};
    attachments[0].format = color_format;
    attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
    attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    attachments[0].finalLayout = VK_IMAGE_LAYOUT_GENERAL;
    attachments[1] = attachments[0];
    attachments[1].format = depth_format;
    attachments[1].finalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    const VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    const VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &color_ref;
    subpass.pDepthStencilAttachment = &depth_ref;
    // In: the previous frame's compute (cloudsky) and transfer (read-back) uses of the targets.
    // Out: the layout transitions and writes before cloudsky's compute passes.
    VkSubpassDependency deps[2] = {};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                           VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[0].srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                            VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
    deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    deps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rp.attachmentCount = 2;
    rp.pAttachments = attachments;
    rp.subpassCount = 1;
    rp.pSubpasses = &subpass;
    rp.dependencyCount = 2;
    rp.pDependencies = deps;
    VkResult r = vkCreateRenderPass(device, &rp, nullptr, &render_pass_);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateRenderPass", r), false;

    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    r = vkCreateSampler(device, &sampler, nullptr, &sampler_);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateSampler", r), false;
    const VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1,
                                               VK_SHADER_STAGE_FRAGMENT_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.bindingCount = 1;
    set_info.pBindings = &binding;
    r = vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout_);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateDescriptorSetLayout", r), false;
    if (!create_shadow_lookup(error)) return false;
    const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(Push)};
    VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    const VkDescriptorSetLayout set_layouts[2] = {set_layout_, shadow_set_layout_};
    layout_info.setLayoutCount = 2;
    layout_info.pSetLayouts = set_layouts;
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push;
    r = vkCreatePipelineLayout(device, &layout_info, nullptr, &layout_);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreatePipelineLayout", r), false;

    VkShaderModule vert = make_module(device, kSceneVert, sizeof kSceneVert);
    VkShaderModule frag = make_module(device, kSceneFrag, sizeof kSceneFrag);
    VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                                 {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vert;
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = frag;
    stages[1].pName = "main";
    // position, normal, uv, colour (linear rgba multiplying the base colour; white by default)
    const VkVertexInputBindingDescription vbinding{0, kVertexFloats * sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attributes[4] = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                             {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 3 * sizeof(float)},
                                                             {2, 0, VK_FORMAT_R32G32_SFLOAT, 6 * sizeof(float)},
                                                             {3, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 8 * sizeof(float)}};
    VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertex_input.vertexBindingDescriptionCount = 1;
    vertex_input.pVertexBindingDescriptions = &vbinding;
    vertex_input.vertexAttributeDescriptionCount = 4;
    vertex_input.pVertexAttributeDescriptions = attributes;
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE; // glTF winding varies; the scene is small
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = VK_TRUE;
    depth.depthWriteEnable = VK_TRUE;
    // Reversed Z with an infinite far plane (host::projection_matrix(..., true)): float depth
    // keeps its precision to any distance (standard Z at 300 km resolves about 10 km).
    depth.depthCompareOp = VK_COMPARE_OP_GREATER;
    VkPipelineColorBlendAttachmentState blend_attachment{};
    blend_attachment.colorWriteMask = 0xF;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = 1;
    blend.pAttachments = &blend_attachment;
    const VkDynamicState dynamic_states[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = 2;
    dynamic.pDynamicStates = dynamic_states;
    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.stageCount = 2;
    info.pStages = stages;
    info.pVertexInputState = &vertex_input;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blend;
    info.pDynamicState = &dynamic;
    info.layout = layout_;
    info.renderPass = render_pass_;
    r = vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline_);
    vkDestroyShaderModule(device, vert, nullptr);
    vkDestroyShaderModule(device, frag, nullptr);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateGraphicsPipelines", r), false;
    return upload(scene, error);
}

bool SceneRenderer::upload_texture(const Texture& texture, std::string* error) {
    host::HostImage image;
    if (!vulkan_->create_image(texture.width, texture.height, VK_FORMAT_R8G8B8A8_SRGB,
                               VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, &image, error))
        return false;
    textures_.push_back(image);
    return vulkan_->upload(image, texture.rgba.data(), texture.rgba.size(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                           VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, error);
}

bool SceneRenderer::upload(const Scene& scene, std::string* error) {
    VkDevice device = vulkan_->device();
    const Texture white{1, 1, {255, 255, 255, 255}};
    if (!upload_texture(white, error)) return false;
    for (const Texture& t : scene.textures)
        if (!upload_texture(t, error)) return false;
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(textures_.size())};
    VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool.maxSets = uint32_t(textures_.size());
    pool.poolSizeCount = 1;
    pool.pPoolSizes = &size;
    VkResult r = vkCreateDescriptorPool(device, &pool, nullptr, &pool_);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateDescriptorPool", r), false;
    for (const host::HostImage& t : textures_) {
        VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        alloc.descriptorPool = pool_;
        alloc.descriptorSetCount = 1;
        alloc.pSetLayouts = &set_layout_;
        VkDescriptorSet set = VK_NULL_HANDLE;
        r = vkAllocateDescriptorSets(device, &alloc, &set);
        if (r != VK_SUCCESS) return *error = vk_failure("vkAllocateDescriptorSets", r), false;
        const VkDescriptorImageInfo image{sampler_, t.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        write.dstSet = set;
        write.descriptorCount = 1;
        write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        write.pImageInfo = &image;
        vkUpdateDescriptorSets(device, 1, &write, 0, nullptr);
        texture_sets_.push_back(set);
    }
    for (const Material& m : scene.materials) {
        material_colors_.push_back(m.base_color);
        material_textures_.push_back(m.texture >= 0 ? m.texture + 1 : 0);
    }
    if (material_colors_.empty()) {
        material_colors_.push_back({1.0f, 1.0f, 1.0f, 1.0f});
        material_textures_.push_back(0);
    }

    for (const Mesh& mesh : scene.meshes) {
        if (mesh.indices.empty()) continue;
        const size_t vertices = mesh.positions.size() / 3;
        std::vector<float> interleaved(vertices * kVertexFloats);
        const bool colored = mesh.colors.size() == vertices * 4;
        for (size_t i = 0; i < vertices; ++i) {
            float* v = &interleaved[i * kVertexFloats];
            for (int k = 0; k < 3; ++k) v[k] = mesh.positions[i * 3 + size_t(k)];
            for (int k = 0; k < 3; ++k) v[3 + k] = mesh.normals[i * 3 + size_t(k)];
            for (int k = 0; k < 2; ++k) v[6 + k] = mesh.uvs[i * 2 + size_t(k)];
            for (int k = 0; k < 4; ++k) v[8 + k] = colored ? mesh.colors[i * 4 + size_t(k)] : 1.0f;
        }
        GpuMesh g;
        g.index_count = uint32_t(mesh.indices.size());
        g.origin = mesh.origin;
        g.vehicle = mesh.vehicle;
        g.material = mesh.material < material_colors_.size() ? mesh.material : 0;
        // One host-visible allocation for both buffers: the sample's scene is small and drawn
        // once a frame; device-local staging would be the production choice.
        const VkDeviceSize vbytes = interleaved.size() * sizeof(float), ibytes = mesh.indices.size() * sizeof(uint32_t);
        VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
        info.size = vbytes;
        info.usage = VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
        vkCreateBuffer(device, &info, nullptr, &g.vertices);
        info.size = ibytes;
        info.usage = VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
        vkCreateBuffer(device, &info, nullptr, &g.indices);
        VkMemoryRequirements vreq, ireq;
        vkGetBufferMemoryRequirements(device, g.vertices, &vreq);
        vkGetBufferMemoryRequirements(device, g.indices, &ireq);
        const VkDeviceSize ioffset = (vreq.size + ireq.alignment - 1) / ireq.alignment * ireq.alignment;
        VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        alloc.allocationSize = ioffset + ireq.size;
        alloc.memoryTypeIndex = vulkan_->find_memory_type(vreq.memoryTypeBits & ireq.memoryTypeBits,
                                                          VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                                              VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        r = vkAllocateMemory(device, &alloc, nullptr, &g.memory);
        meshes_.push_back(g);
        if (r != VK_SUCCESS) return *error = vk_failure("vkAllocateMemory (scene mesh)", r), false;
        vkBindBufferMemory(device, g.vertices, g.memory, 0);
        vkBindBufferMemory(device, g.indices, g.memory, ioffset);
        void* mapped = nullptr;
        vkMapMemory(device, g.memory, 0, VK_WHOLE_SIZE, 0, &mapped);
        std::memcpy(mapped, interleaved.data(), size_t(vbytes));
        std::memcpy(static_cast<char*>(mapped) + ioffset, mesh.indices.data(), size_t(ibytes));
        vkUnmapMemory(device, g.memory);
    }
    return true;
}

VkFramebuffer SceneRenderer::framebuffer(const host::HostImage& color, const host::HostImage& depth,
                                         std::string* error) {
    auto key = std::make_pair(color.view, depth.view);
    auto it = framebuffers_.find(key);
    if (it != framebuffers_.end()) return it->second;
    // Images are recreated on a resize: views of gone images never come back, so drop them all.
    for (auto& [k, fb] : framebuffers_) vkDestroyFramebuffer(vulkan_->device(), fb, nullptr);
    framebuffers_.clear();
    const VkImageView views[2] = {color.view, depth.view};
    VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    info.renderPass = render_pass_;
    info.attachmentCount = 2;
    info.pAttachments = views;
    info.width = color.width;
    info.height = color.height;
    info.layers = 1;
    VkFramebuffer fb = VK_NULL_HANDLE;
    const VkResult r = vkCreateFramebuffer(vulkan_->device(), &info, nullptr, &fb);
    if (r != VK_SUCCESS) {
        *error = vk_failure("vkCreateFramebuffer", r);
        return VK_NULL_HANDLE;
    }
    framebuffers_[key] = fb;
    return fb;
}

bool SceneRenderer::create_shadow_lookup(std::string* error) {
    VkDevice device = vulkan_->device();
    const VkDescriptorSetLayoutBinding bindings[2] = {
        {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr}};
    VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set_info.bindingCount = 2;
    set_info.pBindings = bindings;
    VkResult r = vkCreateDescriptorSetLayout(device, &set_info, nullptr, &shadow_set_layout_);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateDescriptorSetLayout", r), false;
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kShadowSlots},
                                           {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kShadowSlots}};
    VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool.maxSets = kShadowSlots;
    pool.poolSizeCount = 2;
    pool.pPoolSizes = sizes;
    r = vkCreateDescriptorPool(device, &pool, nullptr, &shadow_pool_);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateDescriptorPool", r), false;
    std::array<VkDescriptorSetLayout, kShadowSlots> layouts;
    layouts.fill(shadow_set_layout_);
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = shadow_pool_;
    alloc.descriptorSetCount = kShadowSlots;
    alloc.pSetLayouts = layouts.data();
    r = vkAllocateDescriptorSets(device, &alloc, shadow_sets_.data());
    if (r != VK_SUCCESS) return *error = vk_failure("vkAllocateDescriptorSets", r), false;
    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    r = vkCreateSampler(device, &sampler, nullptr, &shadow_sampler_);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateSampler", r), false;
    if (!vulkan_->create_host_buffer(VkDeviceSize(kShadowSlots) * 1024, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                                     &shadow_uniforms_, error))
        return false;
    // The stand-in: a 1x1 array image the shader never reads (no map: shadow.x = 0).
    VkImageCreateInfo image{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    image.imageType = VK_IMAGE_TYPE_2D;
    image.format = VK_FORMAT_R16G16B16A16_SFLOAT;
    image.extent = {1, 1, 1};
    image.mipLevels = image.arrayLayers = 1;
    image.samples = VK_SAMPLE_COUNT_1_BIT;
    image.usage = VK_IMAGE_USAGE_SAMPLED_BIT;
    r = vkCreateImage(device, &image, nullptr, &shadow_stand_in_.image);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateImage", r), false;
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device, shadow_stand_in_.image, &req);
    VkMemoryAllocateInfo mem{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    mem.allocationSize = req.size;
    mem.memoryTypeIndex = vulkan_->find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    r = vkAllocateMemory(device, &mem, nullptr, &shadow_stand_in_.memory);
    if (r == VK_SUCCESS) r = vkBindImageMemory(device, shadow_stand_in_.image, shadow_stand_in_.memory, 0);
    if (r != VK_SUCCESS) return *error = vk_failure("vkAllocateMemory", r), false;
    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = shadow_stand_in_.image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D_ARRAY;
    view.format = image.format;
    view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    r = vkCreateImageView(device, &view, nullptr, &shadow_stand_in_.view);
    if (r != VK_SUCCESS) return *error = vk_failure("vkCreateImageView", r), false;
    return vulkan_->run_commands(
        [&](VkCommandBuffer cmd) {
            VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
            b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
            b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
            b.newLayout = VK_IMAGE_LAYOUT_GENERAL;
            b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
            b.image = shadow_stand_in_.image;
            b.subresourceRange = view.subresourceRange;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, 0,
                                 nullptr, 0, nullptr, 1, &b);
        },
        error);
}

bool SceneRenderer::record(VkCommandBuffer cmd, const host::HostImage& color, const host::HostImage& depth,
                           const DrawCamera& camera, std::string* error) {
    VkFramebuffer fb = framebuffer(color, depth, error);
    if (!fb) return false;
    // This recording's cloud shadow lookup: the map cloudsky left after its last frame, with
    // matrices for this camera, and the clip-to-camera-relative transform of this projection.
    const uint32_t slot = next_shadow_slot_;
    next_shadow_slot_ = (next_shadow_slot_ + 1) % kShadowSlots;
    const bool shadowed = camera.cloud_shadow && camera.cloud_shadow->ready;
    ShadowUniforms uniforms{};
    const glm::mat4 world_from_clip(glm::inverse(to_dmat4(camera.projection) * to_dmat4(camera.view)));
    std::memcpy(uniforms.world_from_clip, &world_from_clip[0][0], sizeof uniforms.world_from_clip);
    if (shadowed) {
        std::memcpy(uniforms.shadow_from_camera, camera.cloud_shadow->shadow_from_camera,
                    sizeof uniforms.shadow_from_camera);
        uniforms.shadow[0] = float(camera.cloud_shadow->cascade_count);
        uniforms.shadow[1] = camera.cloud_shadow->margin;
    }
    uniforms.viewport[0] = float(color.width);
    uniforms.viewport[1] = float(color.height);
    uniforms.viewport[2] = 1.0f / float(color.width);
    uniforms.viewport[3] = 1.0f / float(color.height);
    std::memcpy(static_cast<char*>(shadow_uniforms_.mapped) + slot * 1024, &uniforms, sizeof uniforms);
    const VkDescriptorBufferInfo buffer{shadow_uniforms_.buffer, VkDeviceSize(slot) * 1024, sizeof uniforms};
    const VkDescriptorImageInfo map{shadow_sampler_, shadowed ? camera.cloud_shadow->view : shadow_stand_in_.view,
                                    VK_IMAGE_LAYOUT_GENERAL};
    VkWriteDescriptorSet writes[2] = {{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}, {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}};
    writes[0].dstSet = writes[1].dstSet = shadow_sets_[slot];
    writes[0].dstBinding = 0;
    writes[0].descriptorCount = 1;
    writes[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    writes[0].pBufferInfo = &buffer;
    writes[1].dstBinding = 1;
    writes[1].descriptorCount = 1;
    writes[1].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    writes[1].pImageInfo = &map;
    vkUpdateDescriptorSets(vulkan_->device(), 2, writes, 0, nullptr);
    VkClearValue clears[2] = {};
    clears[1].depthStencil = {0.0f, 0}; // reversed Z: 0 is the infinite far plane
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = render_pass_;
    begin.framebuffer = fb;
    begin.renderArea = {{0, 0}, {color.width, color.height}};
    begin.clearValueCount = 2;
    begin.pClearValues = clears;
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    const VkViewport viewport{0.0f, 0.0f, float(color.width), float(color.height), 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, {color.width, color.height}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 1, 1, &shadow_sets_[slot], 0, nullptr);
    const glm::dmat4 clip_from_view_rotation = to_dmat4(camera.projection) * to_dmat4(camera.view);
    for (const GpuMesh& g : meshes_) {
        const bool posed = g.vehicle && camera.vehicle == DrawCamera::Vehicle::Posed;
        if (g.vehicle && camera.vehicle == DrawCamera::Vehicle::Hidden) continue;
        const std::array<double, 3>& origin = posed ? camera.vehicle_position : g.origin;
        glm::dmat4 translate(1.0);
        translate[3] = glm::dvec4(origin[0] - camera.position[0], origin[1] - camera.position[1],
                                  origin[2] - camera.position[2], 1.0);
        glm::dmat4 rotate(1.0);
        if (posed)
            for (int c = 0; c < 3; ++c)
                for (int r = 0; r < 3; ++r) rotate[c][r] = camera.vehicle_rotation[size_t(c * 3 + r)];
        const glm::mat4 m(clip_from_view_rotation * translate * rotate);
        // Lighting in the mesh's own frame: the sun turned back by the vehicle's rotation.
        const glm::dvec3 sun = glm::transpose(glm::dmat3(rotate)) * glm::dvec3(camera.sun[0], camera.sun[1], camera.sun[2]);
        Push push{};
        std::memcpy(push.clip_from_object, &m[0][0], sizeof push.clip_from_object);
        std::memcpy(push.base_color, material_colors_[g.material].data(), sizeof push.base_color);
        push.sun[0] = float(sun.x);
        push.sun[1] = float(sun.y);
        push.sun[2] = float(sun.z);
        push.sun[3] = camera.sun_radiance;
        push.light[0] = camera.ambient;
        vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push,
                           &push);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1,
                                &texture_sets_[size_t(material_textures_[g.material])], 0, nullptr);
        const VkDeviceSize offset = 0;
        vkCmdBindVertexBuffers(cmd, 0, 1, &g.vertices, &offset);
        vkCmdBindIndexBuffer(cmd, g.indices, 0, VK_INDEX_TYPE_UINT32);
        vkCmdDrawIndexed(cmd, g.index_count, 1, 0, 0, 0);
    }
    vkCmdEndRenderPass(cmd);
    return true;
}

void SceneRenderer::destroy() {
    if (!vulkan_) return;
    VkDevice device = vulkan_->device();
    vkDeviceWaitIdle(device);
    for (auto& [k, fb] : framebuffers_) vkDestroyFramebuffer(device, fb, nullptr);
    framebuffers_.clear();
    for (GpuMesh& g : meshes_) {
        if (g.vertices) vkDestroyBuffer(device, g.vertices, nullptr);
        if (g.indices) vkDestroyBuffer(device, g.indices, nullptr);
        if (g.memory) vkFreeMemory(device, g.memory, nullptr);
    }
    meshes_.clear();
    for (host::HostImage& t : textures_) vulkan_->destroy_image(t);
    textures_.clear();
    texture_sets_.clear();
    material_colors_.clear();
    material_textures_.clear();
    if (pool_) vkDestroyDescriptorPool(device, pool_, nullptr);
    if (shadow_pool_) vkDestroyDescriptorPool(device, shadow_pool_, nullptr);
    if (shadow_set_layout_) vkDestroyDescriptorSetLayout(device, shadow_set_layout_, nullptr);
    if (shadow_sampler_) vkDestroySampler(device, shadow_sampler_, nullptr);
    vulkan_->destroy_buffer(shadow_uniforms_);
    if (shadow_stand_in_.view) vkDestroyImageView(device, shadow_stand_in_.view, nullptr);
    if (shadow_stand_in_.image) vkDestroyImage(device, shadow_stand_in_.image, nullptr);
    if (shadow_stand_in_.memory) vkFreeMemory(device, shadow_stand_in_.memory, nullptr);
    shadow_stand_in_ = host::HostImage{};
    shadow_pool_ = VK_NULL_HANDLE;
    shadow_set_layout_ = VK_NULL_HANDLE;
    shadow_sampler_ = VK_NULL_HANDLE;
    next_shadow_slot_ = 0;
    if (pipeline_) vkDestroyPipeline(device, pipeline_, nullptr);
    if (layout_) vkDestroyPipelineLayout(device, layout_, nullptr);
    if (set_layout_) vkDestroyDescriptorSetLayout(device, set_layout_, nullptr);
    if (sampler_) vkDestroySampler(device, sampler_, nullptr);
    if (render_pass_) vkDestroyRenderPass(device, render_pass_, nullptr);
    pool_ = VK_NULL_HANDLE;
    pipeline_ = VK_NULL_HANDLE;
    layout_ = VK_NULL_HANDLE;
    set_layout_ = VK_NULL_HANDLE;
    sampler_ = VK_NULL_HANDLE;
    render_pass_ = VK_NULL_HANDLE;
    vulkan_ = nullptr;
}

std::vector<float> distances_from_depth(const std::vector<float>& depth, uint32_t width, uint32_t height,
                                        const DrawCamera& camera) {
    const glm::dmat4 view_from_clip = glm::inverse(to_dmat4(camera.projection));
    std::vector<float> out(depth.size(), std::numeric_limits<float>::infinity());
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const size_t i = size_t(y) * width + x;
            const double d = depth[i];
            if (!(d < 1.0)) continue; // the far plane: no geometry
            const glm::dvec4 p = view_from_clip * glm::dvec4((x + 0.5) / width * 2.0 - 1.0,
                                                             (y + 0.5) / height * 2.0 - 1.0, d, 1.0);
            out[i] = float(glm::length(glm::dvec3(p) / p.w));
        }
    return out;
}

} // namespace scene
