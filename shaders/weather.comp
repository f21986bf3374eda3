#version 450
// Generates the default weather map (tileable): R coverage, G reserved, B cloud type.
// The formula is csk_weather_texel in csk_noise.glsl.
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_noise.glsl"
#include "csk_generation.glsl"

layout(local_size_x = CSK_IMAGE_GROUP, local_size_y = CSK_IMAGE_GROUP) in;
// Every layer's map (array layer gl_GlobalInvocationID.z) starts as the same default weather.
layout(set = 0, binding = CSK_BINDING_GEN_TARGET, rgba8ui) uniform writeonly uimage2DArray target;

void main() {
    uvec2 id = gl_GlobalInvocationID.xy;
    uvec2 size = push.size_seed.xy;
    if (any(greaterThanEqual(id, size))) return;
    vec2 uv = (vec2(id) + 0.5) / vec2(size);
    imageStore(target, ivec3(id, gl_GlobalInvocationID.z), csk_unorm8_bits(csk_weather_texel(uv, push.size_seed.w)));
}
