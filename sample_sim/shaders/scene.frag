#version 450
// Lit by the same sun and ambient as the clouds, on the scale of cloudsky's own ground
// (csk_ground_radiance): albedo * (sun * cos * 0.2 * cloud shadow + ambient * 0.3). The cloud
// shadow is cloudsky's map as its last frame left it (cloudsky/cloudsky_shadow.glsl).
#extension GL_GOOGLE_include_directive : require
#include "cloudsky/cloudsky_shadow.glsl"

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_uv;
layout(location = 2) in vec4 v_color; // the vertex colour (glTF COLOR_0), white without one

layout(push_constant) uniform Draw {
    mat4 clip_from_object;
    vec4 base_color;
    vec4 sun;
    vec4 light;
} draw;

layout(set = 0, binding = 0) uniform sampler2D base_texture; // sRGB format: sampled linear

layout(set = 1, binding = 0) uniform ShadowUniforms {
    mat4 world_from_clip; // clip -> position relative to the camera
    mat4 shadow_from_camera[4];
    vec4 shadow;   // x cascades (0: none), y margin
    vec4 viewport; // xy size, zw 1 / size
} shadows;
layout(set = 1, binding = 1) uniform sampler2DArray cloud_shadow;

layout(location = 0) out vec4 color;

void main() {
    vec4 albedo = draw.base_color * v_color * texture(base_texture, v_uv);
    float cos_sun = max(dot(normalize(v_normal), draw.sun.xyz), 0.0);
    float shadow = 1.0;
    if (shadows.shadow.x > 0.5 && cos_sun > 0.0) {
        vec4 clip = vec4(gl_FragCoord.xy * shadows.viewport.zw * 2.0 - 1.0, gl_FragCoord.z, 1.0);
        vec4 p = shadows.world_from_clip * clip;
        shadow = csk_cloud_shadow_transmittance(cloud_shadow, shadows.shadow_from_camera, int(shadows.shadow.x),
                                                shadows.shadow.y, p.xyz / p.w);
    }
    color = vec4(albedo.rgb * (draw.sun.w * cos_sun * 0.2 * shadow + draw.light.x * 0.3), 1.0);
}
