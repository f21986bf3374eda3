#version 450
// A view's light-shaft volume (0.5.2): per column of a screen grid (its size a side)
// and slice of the aerial volume's depths (csk_aerial_distance), the fraction of the air from
// the camera to that depth which the view's cloud shadow map lights. The cloud and temporal
// passes take the haze's single-scattered sun down by the rest (csk_sky_pass.glsl). Made every
// frame of a view with a cloud shadow map (it follows the camera), after the map's cascades.
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_atmosphere.glsl"

// A workgroup: 2 x 2 columns, each with one invocation a depth (CSK_AERIAL_SIZE = 32), which
// reads its slice's stretch of the ray; a scan along the depths then sums them from the camera.
// (One invocation a column, marching its 32 slices in turn, left an H200 mostly idle with its
// 4,096 invocations: "cloud_shadow" 0.078 ms a frame, median of 60 at 2560x1440, against
// 0.047 for the cascades alone on the 30 frames that make them; this way, 0.011 ms a frame.)
layout(local_size_x = 2, local_size_y = 2, local_size_z = 32) in;

layout(set = 0, binding = CSK_BINDING_CLOUD_SHADOW) uniform sampler2DArray cloud_shadow;
layout(set = 0, binding = CSK_BINDING_SHAFT_VOLUME, rgba16f) uniform writeonly image3D shaft_volume;

#include "cloudsky/cloudsky_shadow.glsl"

// Two midpoints a slice: the slices' depths grow with the square of their index (the near ones
// metres, the far ones kilometres), a cumulus field's shadows hundreds of metres.
const uint CSK_SHAFT_SAMPLES_PER_SLICE = 2u;

shared float lit_metres[2 * 2 * 32];

void main() {
    uvec2 column = gl_GlobalInvocationID.xy; // the columns are a multiple of 2: all inside
    float columns = float(imageSize(shaft_volume).x);
    uint k = gl_LocalInvocationID.z;
    uint lane = (gl_LocalInvocationID.y * 2u + gl_LocalInvocationID.x) * CSK_AERIAL_SIZE;
    vec2 ndc = (vec2(column) + 0.5) / columns * 2.0 - 1.0;
    vec4 on_ray = u.world_from_clip * vec4(ndc, 0.5, 1.0);
    vec3 dir = normalize(on_ray.xyz / on_ray.w);
    float t0 = csk_aerial_distance(float(k) / float(CSK_AERIAL_SIZE), u.atmosphere.y);
    float t1 = csk_aerial_distance((float(k) + 1.0) / float(CSK_AERIAL_SIZE), u.atmosphere.y);
    float dt = (t1 - t0) / float(CSK_SHAFT_SAMPLES_PER_SLICE);
    float lit = 0.0; // the slice's sunlit metres
    for (uint i = 0u; i < CSK_SHAFT_SAMPLES_PER_SLICE; ++i)
        lit += dt * csk_cloud_shadow_transmittance(cloud_shadow, u.shadow_from_camera, int(u.shadow.x), u.shadow.y,
                                                   dir * (t0 + (float(i) + 0.5) * dt));
    // Inclusive scan over the column's depths (Hillis-Steele): the sunlit metres from the camera.
    lit_metres[lane + k] = lit;
    for (uint offset = 1u; offset < CSK_AERIAL_SIZE; offset *= 2u) {
        barrier();
        float sum = lit_metres[lane + k] + (k >= offset ? lit_metres[lane + k - offset] : 0.0);
        barrier();
        lit_metres[lane + k] = sum;
    }
    imageStore(shaft_volume, ivec3(column, k), vec4(lit_metres[lane + k] / max(t1, 1e-3), 0.0, 0.0, 1.0));
}
