#version 450
// The window's tone map: the frame's linear HDR radiance, times the exposure, through the
// same ACES fit (Narkowicz 2015) as the PNG writer (image_io.cpp), into an image that the
// blit copies to the swapchain. An sRGB swapchain encodes on the blit; for any other format
// the shader encodes (`encode_srgb`).
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform sampler2D radiance;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D display;
layout(push_constant) uniform Push {
    float exposure;
    uint encode_srgb;
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(display)))) return;
    vec3 x = max(texelFetch(radiance, p, 0).rgb * pc.exposure, vec3(0.0));
    vec3 c = clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
    if (pc.encode_srgb != 0u)
        c = mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
    imageStore(display, p, vec4(c, 1.0));
}
