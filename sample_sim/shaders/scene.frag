#version 450
// Lit by the same sun and ambient as the clouds, on the scale of cloudsky's own ground
// (csk_ground_radiance): albedo * (sun * cos * 0.2 + ambient * 0.3).
layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_uv;

layout(push_constant) uniform Draw {
    mat4 clip_from_object;
    vec4 base_color;
    vec4 sun;
    vec4 light;
} draw;

layout(set = 0, binding = 0) uniform sampler2D base_texture; // sRGB format: sampled linear

layout(location = 0) out vec4 color;

void main() {
    vec4 albedo = draw.base_color * texture(base_texture, v_uv);
    float cos_sun = max(dot(normalize(v_normal), draw.sun.xyz), 0.0);
    color = vec4(albedo.rgb * (draw.sun.w * cos_sun * 0.2 + draw.light.x * 0.3), 1.0);
}
