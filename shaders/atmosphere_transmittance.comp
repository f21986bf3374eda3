#version 450
// The sky's transmittance LUT (csk_atmosphere.glsl): per texel, the transmittance from
// (r, mu) to the top of the atmosphere. Once per context.
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_cloud_model.glsl"
#include "csk_atmosphere.glsl"
#include "csk_atmosphere_pass.glsl"

layout(local_size_x = CSK_IMAGE_GROUP, local_size_y = CSK_IMAGE_GROUP) in;

void main() {
    uvec2 size = uvec2(CSK_TRANSMITTANCE_WIDTH, CSK_TRANSMITTANCE_HEIGHT);
    uvec2 id = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(id, size))) return;
    vec2 rm = csk_transmittance_params(vec2(id) / (vec2(size) - 1.0));
    imageStore(transmittance_lut, ivec2(id), vec4(csk_transmittance_to_top(rm.x, rm.y, int(CSK_TRANSMITTANCE_STEPS)), 1.0));
}
