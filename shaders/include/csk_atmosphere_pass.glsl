// What the atmosphere pass's shaders share: their images (storage, rgba16f), the push
// constants (gpu::AtmospherePush) and the tables' bilinear reads (clamped, uv 0 and 1 at the
// first and last texel's centres, as the CPU reference reads its tables).
#ifndef CSK_ATMOSPHERE_PASS_GLSL
#define CSK_ATMOSPHERE_PASS_GLSL

layout(push_constant) uniform AtmospherePush {
    vec4 sun_radius;
    vec4 aerial;
    mat4 world_from_clip;
} pc;

layout(set = 0, binding = CSK_BINDING_ATMO_TRANSMITTANCE, rgba16f) uniform image2D transmittance_lut;
layout(set = 0, binding = CSK_BINDING_ATMO_MULTISCATTERING, rgba16f) uniform image2D multiscattering_lut;

#define CSK_LUT_BILINEAR(lut, size, uv, result)                                                              \
    {                                                                                                         \
        vec2 texel_ = clamp(uv, 0.0, 1.0) * (vec2(size) - 1.0);                                              \
        ivec2 i0_ = min(ivec2(floor(texel_)), ivec2(size) - 1);                                               \
        ivec2 i1_ = min(i0_ + 1, ivec2(size) - 1);                                                            \
        vec2 f_ = texel_ - vec2(i0_);                                                                         \
        result = mix(mix(imageLoad(lut, i0_).rgb, imageLoad(lut, ivec2(i1_.x, i0_.y)).rgb, f_.x),              \
                     mix(imageLoad(lut, ivec2(i0_.x, i1_.y)).rgb, imageLoad(lut, i1_).rgb, f_.x), f_.y);      \
    }

vec3 sample_transmittance_lut(float r, float mu) {
    vec3 v;
    CSK_LUT_BILINEAR(transmittance_lut, uvec2(CSK_TRANSMITTANCE_WIDTH, CSK_TRANSMITTANCE_HEIGHT),
                     csk_transmittance_uv(r, mu), v);
    return v;
}
vec3 sample_multiscattering_lut(float r, float mu_sun) {
    vec3 v;
    CSK_LUT_BILINEAR(multiscattering_lut, uvec2(CSK_MULTISCATTERING_SIZE), csk_multiscattering_uv(r, mu_sun), v);
    return v;
}
#define CSK_SAMPLE_TRANSMITTANCE(r, mu) sample_transmittance_lut(r, mu)
#define CSK_SAMPLE_MULTISCATTERING(r, mu_sun) sample_multiscattering_lut(r, mu_sun)

#endif // CSK_ATMOSPHERE_PASS_GLSL
