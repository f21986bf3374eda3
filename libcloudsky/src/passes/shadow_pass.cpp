#include "shadow_pass.h"

#include "cloudsky_spirv/csk_spv_cloud_shadow_ssbo.h"
#include "cloudsky_spirv/csk_spv_cloud_shadow_ubo.h"
#include "cloudsky_spirv/csk_spv_light_shafts_ssbo.h"
#include "cloudsky_spirv/csk_spv_light_shafts_ubo.h"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace csk {

bool shadow_config_from(const csk_vk_cloud_shadow_create_info& info, ShadowConfig* out, Problem* problem) {
    ShadowConfig c;
    auto refuse = [&](const char* field, double value, const char* range) {
        problem->id = CSK_LOG_ID_SETTING_OUT_OF_RANGE;
        std::snprintf(problem->message, sizeof problem->message,
                      "csk_vk_cloud_shadow_create_info.%s is %g; valid range is %s", field, value, range);
        return false;
    };
    if (info.resolution) c.resolution = info.resolution;
    if (c.resolution < 16 || c.resolution > 4096) return refuse("resolution", info.resolution, "16..4096 (0 = 256)");
    if (info.cascades) c.cascades = info.cascades;
    if (c.cascades > CSK_MAX_SHADOW_CASCADES) return refuse("cascades", info.cascades, "1..4 (0 = 3)");
    if (info.range_m != 0.0f) c.range_m = double(info.range_m);
    if (!(c.range_m >= 1000.0 && c.range_m <= 2.0e6))
        return refuse("range_m", double(info.range_m), "1000..2000000 m (0 = 160000)");
    if (info.cascades_per_frame) c.cascades_per_frame = info.cascades_per_frame;
    if (c.cascades_per_frame > c.cascades)
        return refuse("cascades_per_frame", info.cascades_per_frame, "1..cascades (0 = 1)");
    if (info.steps) c.steps = info.steps;
    if (c.steps < 4 || c.steps > 1024) return refuse("steps", info.steps, "4..1024 (0 = 32)");
    if (info.update_interval_frames) c.update_interval = info.update_interval_frames;
    if (c.update_interval > 64)
        return refuse("update_interval_frames", info.update_interval_frames, "1..64 (0 = 2)");
    *out = c;
    return true;
}

ShadowConfig layer_shadow_config() {
    ShadowConfig c;
    c.steps = 16;
    c.layer_depths = true;
    return c;
}

LayerShadowContent layer_shadow_content(const csk_settings& s, uint32_t flags, uint64_t weather_updates) {
    LayerShadowContent c;
    const float values[20] = {s.coverage,        s.absorption,      s.erosion,         s.layer_bottom_m,
                              s.layer_top_m,     s.planet_radius_m, s.world_period_m,  s.layer2_bottom_m,
                              s.layer2_top_m,    s.layer2_coverage, s.layer2_type,     s.layer3_bottom_m,
                              s.layer3_top_m,    s.layer3_coverage, s.layer3_type,     s.layer4_bottom_m,
                              s.layer4_top_m,    s.layer4_coverage, s.layer4_type,     0.0f};
    std::memcpy(c.values, values, sizeof values);
    c.seed = s.seed;
    c.base_noise_tiles = s.base_noise_tiles;
    c.detail_noise_tiles = s.detail_noise_tiles;
    c.exact_filter = flags & CSK_FLAG_EXACT_FILTER;
    c.weather_updates = weather_updates;
    return c;
}

bool LayerShadowContent::operator==(const LayerShadowContent& o) const {
    return std::memcmp(values, o.values, sizeof values) == 0 && seed == o.seed &&
           base_noise_tiles == o.base_noise_tiles && detail_noise_tiles == o.detail_noise_tiles &&
           exact_filter == o.exact_filter && weather_updates == o.weather_updates;
}

double cascade_extent(const ShadowConfig& config, uint32_t c) {
    return config.range_m / std::pow(4.0, double(config.cascades - 1 - c));
}

glm::dvec3 shadow_sun(glm::dvec3 sun) {
    const double min_y = double(CSK_CLOUD_SHADOW_MIN_SUN_Y);
    if (sun.y >= min_y) return sun;
    const double horizontal = std::sqrt(sun.x * sun.x + sun.z * sun.z);
    if (horizontal <= 0.0) return {0.0, 1.0, 0.0};
    const double k = std::sqrt(1.0 - min_y * min_y) / horizontal;
    return {sun.x * k, min_y, sun.z * k};
}

ShadowCascade place_cascade(const ShadowConfig& config, uint32_t c, glm::dvec3 camera, glm::dvec3 sun) {
    ShadowCascade cascade;
    cascade.written = true;
    cascade.extent = cascade_extent(config, c);
    const double texel = cascade.extent / double(config.resolution);
    cascade.centre = glm::dvec2(std::round(camera.x / texel), std::round(camera.z / texel)) * texel;
    cascade.sun = shadow_sun(sun);
    return cascade;
}

ShadowCascade place_layer_cascade(const ShadowConfig& config, uint32_t c, glm::dvec3 camera, glm::dvec3 sun) {
    ShadowCascade cascade;
    cascade.written = true;
    cascade.extent = cascade_extent(config, c);
    cascade.sun = sun;
    // Axes normal to the sun: any pair will do, one that does not turn with the sun's azimuth
    // for a sun near the zenith.
    const glm::dvec3 reference = std::abs(sun.y) < 0.99 ? glm::dvec3(0.0, 1.0, 0.0) : glm::dvec3(1.0, 0.0, 0.0);
    cascade.axis_u = glm::normalize(glm::cross(reference, sun));
    cascade.axis_v = glm::cross(sun, cascade.axis_u);
    const double texel = cascade.extent / double(config.resolution);
    const double a = std::round(glm::dot(camera, cascade.axis_u) / texel) * texel;
    const double b = std::round(glm::dot(camera, cascade.axis_v) / texel) * texel;
    cascade.origin = a * cascade.axis_u + b * cascade.axis_v + glm::dot(camera, sun) * sun;
    return cascade;
}

glm::dmat4 shadow_from_camera(const ShadowCascade& k, glm::dvec3 camera) {
    // The point p + camera (world) is projected along the sun line onto the ground plane,
    // y = 0, at q = p + camera - sun s with s = (p.y + camera.y) / sun.y; (u, v) is q's place in
    // the cascade's square. Column-major: m[column][row].
    const double e = k.extent;
    const double kx = k.sun.x / k.sun.y, kz = k.sun.z / k.sun.y;
    glm::dmat4 m(0.0);
    m[0] = glm::dvec4(1.0 / e, 0.0, 0.0, 0.0);
    m[1] = glm::dvec4(-kx / e, -kz / e, 1.0 / k.sun.y, 0.0);
    m[2] = glm::dvec4(0.0, 1.0 / e, 0.0, 0.0);
    m[3] = glm::dvec4(((camera.x - k.centre.x) - kx * camera.y) / e + 0.5,
                      ((camera.z - k.centre.y) - kz * camera.y) / e + 0.5, camera.y / k.sun.y, 1.0);
    return m;
}

csk_result ShadowPass::create(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    sampler.magFilter = sampler.minFilter = VK_FILTER_LINEAR;
    sampler.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    VkResult vr = d.fn.vkCreateSampler(d.device, &sampler, d.allocator, &field_sampler_);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateSampler", "cloud shadow noise sampler");
    sampler.addressModeU = sampler.addressModeV = sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    vr = d.fn.vkCreateSampler(d.device, &sampler, d.allocator, &lookup_sampler_);
    if (vr != VK_SUCCESS) return vk::vulkan_failure(d, vr, "vkCreateSampler", "cloud shadow sampler");
    csk_result r = vk::create_image(d, VK_IMAGE_TYPE_2D, VK_FORMAT_R16G16B16A16_SFLOAT, {1, 1, 1},
                                    VK_IMAGE_USAGE_SAMPLED_BIT, "cloud shadow stand-in", &stand_in_,
                                    VK_FORMAT_UNDEFINED, 1);
    if (r == CSK_SUCCESS)
        r = vk::create_image(d, VK_IMAGE_TYPE_3D, VK_FORMAT_R16G16B16A16_SFLOAT, {1, 1, 1},
                             VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, "light-shaft stand-in",
                             &shaft_stand_in_);
    if (r != CSK_SUCCESS) return r;

    const VkShaderStageFlags stage = VK_SHADER_STAGE_COMPUTE_BIT;
    const VkDescriptorSetLayoutBinding bindings[] = {
        {CSK_BINDING_FRAME_UNIFORMS, env.frame_params_type(), 1, stage, nullptr},
        {CSK_BINDING_BASE_NOISE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_DETAIL_NOISE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_WEATHER, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SHADOW_MAP, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
        {CSK_BINDING_WEATHER_TARGET, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_CLOUD_SHADOW, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, stage, nullptr},
        {CSK_BINDING_SHAFT_VOLUME, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, stage, nullptr},
    };
    r = create_pass_layouts(env, bindings, uint32_t(sizeof bindings / sizeof bindings[0]), "cloud shadow pass",
                            &set_layout_, &layout_, sizeof(gpu::ShadowPush));
    if (r != CSK_SUCCESS) return r;
    const vk::ShaderCode code = env.frame_params_in_storage_buffer
                                    ? vk::ShaderCode{csk_spv_cloud_shadow_ssbo, sizeof csk_spv_cloud_shadow_ssbo}
                                    : vk::ShaderCode{csk_spv_cloud_shadow_ubo, sizeof csk_spv_cloud_shadow_ubo};
    r = vk::create_shader_module(d, code, "cloud shadow pass", &module_);
    const vk::ShaderCode shafts = env.frame_params_in_storage_buffer
                                      ? vk::ShaderCode{csk_spv_light_shafts_ssbo, sizeof csk_spv_light_shafts_ssbo}
                                      : vk::ShaderCode{csk_spv_light_shafts_ubo, sizeof csk_spv_light_shafts_ubo};
    if (r == CSK_SUCCESS) r = vk::create_shader_module(d, shafts, "light-shaft pass", &shafts_module_);
    return r;
}

void ShadowPass::destroy(const PassEnvironment& env) {
    const vk::Device& d = env.device;
    pipelines_.destroy(d, env.host);
    shafts_pipelines_.destroy(d, env.host);
    if (module_) d.fn.vkDestroyShaderModule(d.device, module_, d.allocator);
    if (shafts_module_) d.fn.vkDestroyShaderModule(d.device, shafts_module_, d.allocator);
    shafts_module_ = VK_NULL_HANDLE;
    if (layout_) d.fn.vkDestroyPipelineLayout(d.device, layout_, d.allocator);
    if (set_layout_) d.fn.vkDestroyDescriptorSetLayout(d.device, set_layout_, d.allocator);
    if (field_sampler_) d.fn.vkDestroySampler(d.device, field_sampler_, d.allocator);
    if (lookup_sampler_) d.fn.vkDestroySampler(d.device, lookup_sampler_, d.allocator);
    module_ = VK_NULL_HANDLE;
    layout_ = VK_NULL_HANDLE;
    set_layout_ = VK_NULL_HANDLE;
    field_sampler_ = lookup_sampler_ = VK_NULL_HANDLE;
    vk::destroy_image(d, stand_in_);
    vk::destroy_image(d, shaft_stand_in_);
}

csk_result ShadowPass::create_view(const PassEnvironment& env, const ShadowConfig& config,
                                   ShadowViewState* out) const {
    out->enabled = true;
    out->config = config;
    csk_result r = vk::create_image(env.device, VK_IMAGE_TYPE_2D, VK_FORMAT_R16G16B16A16_SFLOAT,
                                    {config.resolution, config.resolution, 1},
                                    VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                    "cloud shadow map",
                                    &out->map, VK_FORMAT_UNDEFINED, config.cascades);
    if (r == CSK_SUCCESS) r = create_frame_sets(env, set_layout_, 5, 2, "cloud shadow pass", &out->pool, out->sets);
    // A cloud shadow map shadows the air too: its light-shaft volume.
    out->shaft_columns =
        env.device.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? CSK_SHAFT_COLUMNS_CPU : CSK_SHAFT_COLUMNS;
    if (r == CSK_SUCCESS && !config.layer_depths)
        r = vk::create_image(env.device, VK_IMAGE_TYPE_3D, VK_FORMAT_R16G16B16A16_SFLOAT,
                             {out->shaft_columns, out->shaft_columns, CSK_AERIAL_SIZE},
                             VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, "light-shaft volume", &out->shafts);
    if (r == CSK_SUCCESS && !config.layer_depths)
        r = create_frame_sets(env, set_layout_, 5, 2, "light shafts", &out->shaft_pool, out->shaft_sets);
    return r;
}

void ShadowPass::destroy_view(const PassEnvironment& env, ShadowViewState& view) const {
    const vk::Device& d = env.device;
    if (view.pool) d.fn.vkDestroyDescriptorPool(d.device, view.pool, d.allocator);
    if (view.shaft_pool) d.fn.vkDestroyDescriptorPool(d.device, view.shaft_pool, d.allocator);
    vk::destroy_image(d, view.map);
    vk::destroy_image(d, view.shafts);
    view = ShadowViewState{};
}

csk_result ShadowPass::pipeline(const PassEnvironment& env, uint32_t flags, VkPipeline* out) {
    return pipelines_.get(env.device, env.pipeline_cache, env.host, module_, layout_,
                          flags & (CSK_FLAG_CLOUDS | CSK_FLAG_EXACT_FILTER | CSK_FLAG_LAYER_DEPTHS),
                          "cloud shadow pass", out);
}

csk_result ShadowPass::shafts_pipeline(const PassEnvironment& env, VkPipeline* out) {
    return shafts_pipelines_.get(env.device, env.pipeline_cache, env.host, shafts_module_, layout_, 0u,
                                 "light-shaft pass", out);
}

void ShadowPass::record_initialisation(const PassEnvironment& env, VkCommandBuffer cmd) const {
    // After the compute reads of earlier frames in the same command buffer (a repeated
    // initialisation): the transition waits for them.
    const VkImageMemoryBarrier b[2] = {
        image_barrier(stand_in_.image, 0, VK_ACCESS_SHADER_READ_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL),
        image_barrier(shaft_stand_in_.image, 0, VK_ACCESS_SHADER_READ_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                      VK_IMAGE_LAYOUT_GENERAL)};
    env.device.fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                       0, 0, nullptr, 0, nullptr, 2, b);
}

void ShadowPass::clear_layer_lookup(gpu::FrameUniforms* u) {
    for (uint32_t c = 0; c < CSK_MAX_SHADOW_CASCADES; ++c) u->layer_shadow_u[c] = u->layer_shadow_v[c] = glm::vec4(0.0f);
    u->layer_shadow = glm::vec4(0.0f);
}

void ShadowPass::fill_lookup(const ShadowViewState& view, glm::dvec3 camera, gpu::FrameUniforms* u) {
    if (view.config.layer_depths) {
        // A camera-relative p has u = dot(axis_u, p + camera - origin) / extent + 0.5, in double
        // up to the frame's float coefficients.
        clear_layer_lookup(u);
        for (uint32_t c = 0; c < view.config.cascades; ++c) {
            const ShadowCascade& k = view.cascades[c];
            if (!k.written) continue;
            u->layer_shadow_u[c] = glm::vec4(glm::vec3(k.axis_u / k.extent),
                                             float(glm::dot(k.axis_u, camera - k.origin) / k.extent + 0.5));
            u->layer_shadow_v[c] = glm::vec4(glm::vec3(k.axis_v / k.extent),
                                             float(glm::dot(k.axis_v, camera - k.origin) / k.extent + 0.5));
        }
        u->layer_shadow = glm::vec4(view.recorded ? float(view.config.cascades) : 0.0f,
                                    1.5f / float(view.config.resolution), 0.0f, 0.0f);
        return;
    }
    for (uint32_t c = 0; c < CSK_MAX_SHADOW_CASCADES; ++c)
        u->shadow_from_camera[c] = c < view.config.cascades && view.cascades[c].written
                                       ? glm::mat4(shadow_from_camera(view.cascades[c], camera))
                                       : glm::mat4(0.0f);
    u->shadow = glm::vec4(view.recorded ? float(view.config.cascades) : 0.0f, 1.5f / float(view.config.resolution),
                          0.0f, 0.0f);
}

void ShadowPass::write_set(const PassEnvironment& env, VkDescriptorSet set, VkBuffer uniforms, const Fields& fields,
                           VkImageView map_target, VkImageView map_read, VkImageView shaft_target) const {
    // Every binding of the layout, also those the pipeline does not use (lavapipe reads a
    // bound set whole).
    VkDescriptorBufferInfo frame_params{uniforms, 0, sizeof(gpu::FrameUniforms)};
    const VkDescriptorImageInfo images[7] = {
        {field_sampler_, fields.base_noise, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {field_sampler_, fields.detail_noise, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {field_sampler_, fields.weather, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {VK_NULL_HANDLE, map_target, VK_IMAGE_LAYOUT_GENERAL},
        {field_sampler_, fields.weather_target, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {lookup_sampler_, map_read, VK_IMAGE_LAYOUT_GENERAL},
        {VK_NULL_HANDLE, shaft_target, VK_IMAGE_LAYOUT_GENERAL},
    };
    const uint32_t bindings[7] = {CSK_BINDING_BASE_NOISE, CSK_BINDING_DETAIL_NOISE,   CSK_BINDING_WEATHER,
                                  CSK_BINDING_SHADOW_MAP, CSK_BINDING_WEATHER_TARGET, CSK_BINDING_CLOUD_SHADOW,
                                  CSK_BINDING_SHAFT_VOLUME};
    VkWriteDescriptorSet writes[8];
    for (uint32_t i = 0; i < 8; ++i) {
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = set;
        writes[i].descriptorCount = 1;
        if (i == 0) {
            writes[i].dstBinding = CSK_BINDING_FRAME_UNIFORMS;
            writes[i].descriptorType = env.frame_params_type();
            writes[i].pBufferInfo = &frame_params;
        } else {
            const uint32_t binding = bindings[i - 1];
            writes[i].dstBinding = binding;
            writes[i].descriptorType = binding == CSK_BINDING_SHADOW_MAP || binding == CSK_BINDING_SHAFT_VOLUME
                                           ? VK_DESCRIPTOR_TYPE_STORAGE_IMAGE
                                           : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
            writes[i].pImageInfo = &images[i - 1];
        }
    }
    env.device.fn.vkUpdateDescriptorSets(env.device.device, 8, writes, 0, nullptr);
}

void ShadowPass::record_shafts(const PassEnvironment& env, VkCommandBuffer cmd, ShadowViewState& view, uint32_t slot,
                               VkBuffer uniforms, VkDeviceSize offset, VkPipeline pipeline,
                               const Fields& fields) const {
    const vk::Functions& fn = env.device.fn;
    // The map read, the volume made whole (the map's own bindings as the map's pass has them;
    // this pass does not use them).
    write_set(env, view.shaft_sets[slot], uniforms, fields, view.map.view, view.map.view, view.shafts.view);
    VkImageMemoryBarrier before = barrier_to_rewrite(view.shafts.image);
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 1, &before);
    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    const uint32_t dynamic_offset = uint32_t(offset);
    fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &view.shaft_sets[slot], 1,
                               &dynamic_offset);
    fn.vkCmdDispatch(cmd, view.shaft_columns / 2, view.shaft_columns / 2, 1); // 2 x 2 columns a workgroup
    view.shafts_made = true;
    VkImageMemoryBarrier after = image_barrier(view.shafts.image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                                               VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL);
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 1, &after);
}

bool ShadowPass::due(ShadowViewState& view, bool all) {
    const bool update = all || !view.recorded || view.frames_to_update == 0;
    view.frames_to_update = update ? view.config.update_interval - 1 : view.frames_to_update - 1;
    return update;
}

void ShadowPass::record(const PassEnvironment& env, VkCommandBuffer cmd, ShadowViewState& view,
                        uint32_t slot, VkBuffer uniforms, VkDeviceSize offset,
                        VkPipeline pipeline, const Fields& fields, glm::dvec3 camera, glm::dvec3 sun, bool all,
                        uint64_t frame_index, gpu::FrameUniforms* frame_uniforms) const {
    const vk::Functions& fn = env.device.fn;
    const ShadowConfig& config = view.config;
    // Decided by the calls alone, never by how far the GPU has got (a view's frames are
    // deterministic): the view's first frame and every CSK_FRAME_RESET_HISTORY frame (which
    // the host sets after a dropped frame) give the map its layout again and write it whole.
    const bool full = all || !view.recorded;

    write_set(env, view.sets[slot], uniforms, fields, view.map.view, stand_in_.view, shaft_stand_in_.view);

    // Earlier commands may read the map (the host's lighting, the last frame's ground): wait
    // for them all. A whole update discards the old content (and layout).
    VkImageMemoryBarrier before = image_barrier(view.map.image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                                                full ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_GENERAL,
                                                VK_IMAGE_LAYOUT_GENERAL);
    before.subresourceRange.layerCount = config.cascades;
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0,
                            nullptr, 0, nullptr, 1, &before);

    fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    const uint32_t dynamic_offset = uint32_t(offset);
    fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &view.sets[slot], 1,
                               &dynamic_offset);
    const uint32_t count = full ? config.cascades : config.cascades_per_frame;
    const uint32_t groups = (config.resolution + CSK_IMAGE_GROUP - 1) / CSK_IMAGE_GROUP;
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t c = full ? i : (view.next_cascade + i) % config.cascades;
        ShadowCascade& cascade = view.cascades[c];
        gpu::ShadowPush push{};
        if (config.layer_depths) {
            cascade = place_layer_cascade(config, c, camera, sun);
            // The lines reach behind the plane as far as a marched point can lie (the march's
            // distance and the square's half diagonal).
            push.plane = glm::vec4(glm::vec3(cascade.origin - camera), float(cascade.extent));
            push.axis_u = glm::vec4(glm::vec3(cascade.axis_u),
                                    frame_uniforms->medium.x + float(cascade.extent) * 0.75f);
            push.axis_v = glm::vec4(glm::vec3(cascade.axis_v), 0.0f);
        } else {
            cascade = place_cascade(config, c, camera, sun);
            // The square's centre relative to this frame's camera, on the ground plane (y = 0).
            push.plane = glm::vec4(float(cascade.centre.x - camera.x), float(-camera.y),
                                   float(cascade.centre.y - camera.z), float(cascade.extent));
        }
        push.sun = glm::vec4(glm::vec3(cascade.sun), float(config.steps));
        push.cascade = glm::uvec4(c, config.resolution, 0u, 0u);
        fn.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
        fn.vkCmdDispatch(cmd, groups, groups, 1);
    }
    if (!full) view.next_cascade = (view.next_cascade + count) % config.cascades;
    if (full) view.recorded = true;
    view.frame_index = frame_index;

    // For every later read: the frame's ground, the host's lighting in later commands.
    VkImageMemoryBarrier after = image_barrier(view.map.image, VK_ACCESS_SHADER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT,
                                               VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL);
    after.subresourceRange.layerCount = config.cascades;
    fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0,
                            nullptr, 0, nullptr, 1, &after);
    fill_lookup(view, camera, frame_uniforms);
}

} // namespace csk
