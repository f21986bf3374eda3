#version 450
// The sky's multiple-scattering LUT (csk_atmosphere_march.glsl): Psi_ms per (r, mu_sun),
// from the transmittance LUT. Once per context.
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_cloud_model.glsl"
#include "csk_atmosphere.glsl"
#include "csk_atmosphere_pass.glsl"
#include "csk_atmosphere_march.glsl"

layout(local_size_x = CSK_IMAGE_GROUP, local_size_y = CSK_IMAGE_GROUP) in;

void main() {
    uvec2 id = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(id, uvec2(CSK_MULTISCATTERING_SIZE)))) return;
    vec2 uv = vec2(id) / float(CSK_MULTISCATTERING_SIZE - 1u);
    float mu_sun = uv.x * 2.0 - 1.0;
    float r = CSK_ATMO_BOTTOM + uv.y * (CSK_ATMO_TOP - CSK_ATMO_BOTTOM);
    r = clamp(r, CSK_ATMO_BOTTOM + 1.0, CSK_ATMO_TOP - 1.0);
    imageStore(multiscattering_lut, ivec2(id),
               vec4(csk_multiscattering_texel(r, mu_sun, int(CSK_MULTISCATTERING_STEPS)), 1.0));
}
