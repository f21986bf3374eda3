#version 450
// A view's aerial-perspective volume (csk_atmosphere.glsl): per froxel column through the
// view's frustum, the in-scattered radiance (rgb) and the mean transmittance (a) from the
// camera to each slice's distance. Recomputed when the view's sun, altitude, orientation or
// projection changes (atmosphere_pass.cpp). A second volume holds the part of the in-scattered
// radiance that the sun's light scattered once gives (0.5.2), which the cloud and temporal
// passes take away where the cloud shadow map shadows the air (csk_sky_pass.glsl).
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_cloud_model.glsl"
#include "csk_atmosphere.glsl"
#include "csk_atmosphere_pass.glsl"
#include "csk_atmosphere_march.glsl"

layout(local_size_x = CSK_IMAGE_GROUP, local_size_y = CSK_IMAGE_GROUP) in;
layout(set = 0, binding = CSK_BINDING_ATMO_AERIAL, rgba16f) uniform writeonly image3D aerial;
layout(set = 0, binding = CSK_BINDING_ATMO_AERIAL_SUN, rgba16f) uniform writeonly image3D aerial_sun;

void main() {
    uvec2 id = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(id, uvec2(CSK_AERIAL_SIZE)))) return;
    vec2 ndc = (vec2(id) + 0.5) / float(CSK_AERIAL_SIZE) * 2.0 - 1.0;
    vec4 on_ray = pc.world_from_clip * vec4(ndc, 0.5, 1.0);
    vec3 dir = normalize(on_ray.xyz / on_ray.w);
    vec3 radiance = vec3(0.0);
    vec3 sun_part = vec3(0.0);
    vec3 throughput = vec3(1.0);
    for (uint k = 0u; k < CSK_AERIAL_SIZE; ++k) {
        imageStore(aerial, ivec3(id, k), csk_aerial_slice_split(pc.sun_radius.w, dir, pc.sun_radius.xyz, k,
                                                                pc.aerial.x, radiance, sun_part, throughput));
        imageStore(aerial_sun, ivec3(id, k), vec4(sun_part, 0.0));
    }
}
