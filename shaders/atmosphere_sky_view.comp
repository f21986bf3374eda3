#version 450
// A view's sky-view LUT (csk_atmosphere.glsl): the sky's radiance per unit of sun radiance
// seen from the camera's altitude, by zenith angle and azimuth from the sun. Recomputed
// when the sun or the camera's altitude changes (atmosphere_pass.cpp).
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_cloud_model.glsl"
#include "csk_atmosphere.glsl"
#include "csk_atmosphere_pass.glsl"
#include "csk_atmosphere_march.glsl"

layout(local_size_x = CSK_IMAGE_GROUP, local_size_y = CSK_IMAGE_GROUP) in;
layout(set = 0, binding = CSK_BINDING_ATMO_SKY_VIEW, rgba16f) uniform writeonly image2D sky_view;

void main() {
    uvec2 size = uvec2(CSK_SKY_VIEW_WIDTH, CSK_SKY_VIEW_HEIGHT);
    uvec2 id = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(id, size))) return;
    imageStore(sky_view, ivec2(id), vec4(csk_sky_view_texel(pc.sun_radius.w, pc.sun_radius.xyz,
                                                            vec2(id) / (vec2(size) - 1.0)), 1.0));
}
