// What the generation passes (noise_base, noise_detail, weather) share: the push constants
// and the conversion of a texel to the bits of its R8G8B8A8_UNORM storage.
#ifndef CSK_GENERATION_GLSL
#define CSK_GENERATION_GLSL

layout(push_constant) uniform Push { uvec4 size_seed; } push; // xyz: target size; w: seed

// The texels are written through an R8G8B8A8_UINT view of the UNORM image, rounded to
// nearest here: a float stored into a UNORM image may be truncated instead (the NVIDIA
// driver does), which would lower every texel by half a step on average. The CPU reference
// renderer rounds the same way (reference_renderer.cpp, to_unorm8).
uvec4 csk_unorm8_bits(vec4 v) {
    return uvec4(floor(clamp(v, 0.0, 1.0) * 255.0 + 0.5));
}

#endif // CSK_GENERATION_GLSL
