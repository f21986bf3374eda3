// cloudsky: looking up the cloud shadow map in a host's shader (GLSL 4.50 or later).
//
// The map, its format and the matrices are described in cloudsky_vulkan.h
// (csk_vk_cloud_shadow, csk_vk_view_get_cloud_shadow). Bind csk_vk_cloud_shadow.view as a
// sampler2DArray with linear filtering and clamp-to-edge addressing, in
// VK_IMAGE_LAYOUT_GENERAL, and pass shadow_from_camera, cascade_count and margin as they came
// back, e.g. in a uniform buffer. `p` is the point relative to the camera position given to
// csk_vk_view_get_cloud_shadow, in metres, Y up. Returns the sun's transmittance through the
// clouds at p, 0..1: multiply the sun's contribution to the point's lighting by it.
//
//   #include "cloudsky/cloudsky_shadow.glsl"
//   float shadow = csk_cloud_shadow_transmittance(cloud_shadow, shadows.from_camera,
//                                                 int(shadows.params.x), shadows.params.y,
//                                                 world_position - camera_position);
#ifndef CLOUDSKY_SHADOW_GLSL
#define CLOUDSKY_SHADOW_GLSL

// The optical depth toward the sun of a point `s` metres along its sun line from the ground
// plane, from the map's texel (R where the light enters the cloud, G the mean extinction
// below it, B the whole cloud's optical depth).
float csk_cloud_shadow_optical_depth(vec4 texel, float s) {
    return clamp((texel.r - s) * texel.g, 0.0, texel.b);
}

float csk_cloud_shadow_transmittance(sampler2DArray map, mat4 shadow_from_camera[4], int cascade_count,
                                     float margin, vec3 p) {
    for (int c = 0; c < cascade_count && c < 4; ++c) {
        vec4 m = shadow_from_camera[c] * vec4(p, 1.0);
        if (all(greaterThanEqual(m.xy, vec2(margin))) && all(lessThanEqual(m.xy, vec2(1.0 - margin)))) {
            vec4 texel = textureLod(map, vec3(m.xy, float(c)), 0.0);
            return exp(-csk_cloud_shadow_optical_depth(texel, m.z));
        }
    }
    return 1.0; // beyond the map: no cloud shadow known
}

#endif // CLOUDSKY_SHADOW_GLSL
