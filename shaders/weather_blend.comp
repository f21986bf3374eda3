#version 450
// Bakes a running weather transition: both maps <- mix(weather, target, blend), so that a
// new transition can start from what the march shows at that moment (weather_pass.h).
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_generation.glsl"

layout(local_size_x = CSK_IMAGE_GROUP, local_size_y = CSK_IMAGE_GROUP) in;
// The two maps (R8G8B8A8_UINT views of the UNORM images); push z says which is the weather.
// Push: xy map size, z index of the weather map, w the blend (float bits).
// Array layer gl_GlobalInvocationID.z: one cloud layer's map.
layout(set = 0, binding = CSK_BINDING_GEN_TARGET, rgba8ui) uniform uimage2DArray maps[2];

void main() {
    ivec3 id = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(uvec2(id.xy), push.size_seed.xy))) return;
    float blend = uintBitsToFloat(push.size_seed.w);
    // Constant indices only (dynamic indexing of image arrays is an optional feature).
    vec4 a = vec4(imageLoad(maps[0], id)) / 255.0;
    vec4 b = vec4(imageLoad(maps[1], id)) / 255.0;
    bool weather_is_0 = push.size_seed.z == 0u;
    vec4 from = weather_is_0 ? a : b, to = weather_is_0 ? b : a;
    uvec4 bits = csk_unorm8_bits(mix(from, to, blend));
    imageStore(maps[0], id, bits);
    imageStore(maps[1], id, bits);
}
