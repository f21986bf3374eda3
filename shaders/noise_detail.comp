#version 450
// Generates the detail noise volume (tileable) into a storage image, one texel per
// invocation. The formula is csk_detail_noise_texel in csk_noise.glsl.
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_noise.glsl"
#include "csk_generation.glsl"

layout(local_size_x = CSK_NOISE_GROUP, local_size_y = CSK_NOISE_GROUP, local_size_z = CSK_NOISE_GROUP) in;
layout(set = 0, binding = CSK_BINDING_GEN_TARGET, rgba8ui) uniform writeonly uimage3D target;

void main() {
    uvec3 id = gl_GlobalInvocationID;
    uvec3 size = push.size_seed.xyz;
    if (any(greaterThanEqual(id, size))) return;
    vec3 q = (vec3(id) + 0.5) / vec3(size);
    imageStore(target, ivec3(id), csk_unorm8_bits(csk_detail_noise_texel(q, push.size_seed.w)));
}
