#version 450
// A view's aerial-perspective volume (csk_atmosphere.glsl): per froxel column through the
// view's frustum, the in-scattered radiance (rgb) and the mean transmittance (a) from the
// camera to each slice's distance. Recomputed when the view's sun, altitude, orientation or
// projection changes.
//
// One invocation per froxel: each marches its own slice's stretch of the ray from fresh
// accumulators, and the slices of a column are then chained in shared memory (a slice's
// light reaches the camera through the transmittance in front of it; transmittances
// multiply). That is the column's sequential march with its sums regrouped, spread over 32
// times as many invocations: one thread per column left all but a few lanes of a GPU idle.
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_cloud_model.glsl"
#include "csk_atmosphere.glsl"
#include "csk_atmosphere_pass.glsl"
#include "csk_atmosphere_march.glsl"

layout(local_size_x = CSK_AERIAL_SIZE, local_size_y = CSK_AERIAL_COLUMNS_PER_GROUP) in;
layout(set = 0, binding = CSK_BINDING_ATMO_AERIAL, rgba16f) uniform writeonly image3D aerial;

// Each slice's own stretch: its in-scattered radiance and transmittance from its near edge.
shared vec3 slice_radiance[CSK_AERIAL_COLUMNS_PER_GROUP][CSK_AERIAL_SIZE];
shared vec3 slice_transmittance[CSK_AERIAL_COLUMNS_PER_GROUP][CSK_AERIAL_SIZE];

void main() {
    uint slice = gl_LocalInvocationID.x;
    uint column = gl_LocalInvocationID.y;
    uint index = gl_WorkGroupID.x * CSK_AERIAL_COLUMNS_PER_GROUP + column;
    uvec2 id = uvec2(index % CSK_AERIAL_SIZE, index / CSK_AERIAL_SIZE);
    vec2 ndc = (vec2(id) + 0.5) / float(CSK_AERIAL_SIZE) * 2.0 - 1.0;
    vec4 on_ray = pc.world_from_clip * vec4(ndc, 0.5, 1.0);
    vec3 dir = normalize(on_ray.xyz / on_ray.w);

    vec3 radiance = vec3(0.0);
    vec3 transmittance = vec3(1.0);
    csk_aerial_slice(pc.sun_radius.w, dir, pc.sun_radius.xyz, slice, pc.aerial.x, radiance, transmittance);
    slice_radiance[column][slice] = radiance;
    slice_transmittance[column][slice] = transmittance;
    barrier();

    // From the camera to this slice's far edge, nearest slice first.
    vec3 total_radiance = vec3(0.0);
    vec3 total_transmittance = vec3(1.0);
    for (uint k = 0u; k <= slice; ++k) {
        total_radiance += total_transmittance * slice_radiance[column][k];
        total_transmittance *= slice_transmittance[column][k];
    }
    imageStore(aerial, ivec3(id, slice),
               vec4(total_radiance, (total_transmittance.x + total_transmittance.y + total_transmittance.z) / 3.0));
}
