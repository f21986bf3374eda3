#version 450
// The cloud shadow pass: one cascade of a view's cloud shadow map (csk_vk_cloud_shadow in
// cloudsky_vulkan.h). Each texel is a line parallel to the sun through a point of the ground
// plane; the pass marches its stretch through the cloud shell and stores where the sun's
// light enters the cloud along it, the mean extinction below that, the whole optical depth
// and the transmittance under the cloud, for any point on the line to look up
// (cloudsky_shadow.glsl). The same density as the cloud pass's march (csk_cloud_fields.glsl).
//
// With CSK_FLAG_LAYER_DEPTHS it writes one cascade of a view's layer shadow map instead
// (0.5.2, cloudsky's own: render.cpp): lines parallel to the sun through a plane normal to it,
// each texel holding every volumetric layer's optical depth along its line toward the sun,
// layer k in channel k, so that the cloud pass reads the shadow of the other decks on a point
// once (clouds.comp, mapped_other_layers) instead of marching them.
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_geometry.glsl"
#include "csk_cloud_model.glsl"

layout(local_size_x = CSK_IMAGE_GROUP, local_size_y = CSK_IMAGE_GROUP) in;
// CSK_FLAG_CLOUDS (0: no cloud anywhere, the map is cleared), CSK_FLAG_EXACT_FILTER and
// CSK_FLAG_LAYER_DEPTHS.
layout(constant_id = 0) const uint CSK_SPEC_FLAGS = 0u;

bool has_flag(uint flag) {
    return (CSK_SPEC_FLAGS & flag) != 0u;
}

#include "csk_cloud_fields.glsl"

layout(set = 0, binding = CSK_BINDING_SHADOW_MAP, rgba16f) uniform writeonly image2DArray shadow_map;

layout(push_constant) uniform ShadowPushBlock {
    vec4 plane;
    vec4 sun;
    vec4 axis_u;
    vec4 axis_v;
    uvec4 cascade;
} push;

// The detailed density at camera-relative point p, each read only where the one before
// allows cloud (the work-efficient order: most of a map's lines cross little cloud).
float density_at(vec3 p) {
    float rel_alt = csk_relative_altitude(p, u.geometry.x);
    float h = height_fraction(rel_alt);
    if (h <= 0.0 || h >= 1.0) return 0.0;
    vec4 weather = weather_at(weather_uv(p));
    if (layer_coverage(weather) <= 0.0) return 0.0;
    float base = base_density_from(weather, sample_3d(base_noise, base_uvw(p, rel_alt)), h);
    if (base <= 0.0) return 0.0;
    return csk_detailed_density(base, sample_3d(detail_noise, detail_uvw(p, rel_alt)), h, u.light.y);
}

// A texel of the layer shadow map: the line through `through` parallel to the sun, from
// where it is lowest (or push.axis_u.w behind `through`, if that is nearer) toward the sun.
// On that half the line's altitude only grows, so each layer is one stretch of it, and a
// point with the sun above its horizon finds every layer above it whole toward the sun.
vec4 layer_depths(vec3 through, vec3 sun) {
    vec3 planet_centre = vec3(0.0, -u.geometry.x, 0.0);
    float behind = min(dot(through - planet_centre, sun), push.axis_u.w);
    vec3 origin = through - sun * behind;
    vec4 depths = vec4(0.0);
    if (!has_flag(CSK_FLAG_CLOUDS)) return depths;
    for (uint k = 0u; k < u.layer_count.x; ++k) {
        // The lowest layer shadows no other (layers do not overlap): left 0.
        bool above_another = false;
        for (uint j = 0u; j < u.layer_count.x; ++j) above_another = above_another || u.layers[j].y <= u.layers[k].x;
        vec2 s0 = vec2(0.0);
        vec2 s1 = vec2(0.0);
        if (!above_another ||
            csk_line_layer_segments(origin, sun, u.geometry.x, u.layers[k].x, u.layers[k].y, s0, s1) == 0)
            continue;
        select_layer(k);
        // push.sun.w midpoint samples over the layer's stretch.
        float length_k = s0.y - s0.x;
        uint steps_k = uint(push.sun.w);
        float ds = length_k / float(steps_k);
        float sum = 0.0;
        for (uint i = 0u; i < steps_k; ++i) sum += density_at(origin + sun * (s0.x + (float(i) + 0.5) * ds));
        depths[k] = sum * ds * u.medium.y;
    }
    return depths;
}

void main() {
    uint n = push.cascade.y;
    uvec2 texel = gl_GlobalInvocationID.xy;
    if (texel.x >= n || texel.y >= n) return;
    vec2 f = (vec2(texel) + 0.5) / float(n) - 0.5;
    vec3 sun = push.sun.xyz;
    if (has_flag(CSK_FLAG_LAYER_DEPTHS)) {
        vec3 through = push.plane.xyz + (push.axis_u.xyz * f.x + push.axis_v.xyz * f.y) * push.plane.w;
        imageStore(shadow_map, ivec3(texel, push.cascade.x), layer_depths(through, sun));
        return;
    }
    vec3 origin = push.plane.xyz + vec3(f.x, 0.0, f.y) * push.plane.w;

    float optical_depth = 0.0;
    float s_low = 3.0e38;  // where the cloud along the line starts (toward the sun)
    float s_high = 0.0;    // and where it ends: the light enters there
    // Every layer's stretches of the line (up to two each).
    vec3 stretches[2 * CSK_MAX_LAYERS]; // (from, to, layer)
    uint count = 0u;
    float total = 0.0;
    if (has_flag(CSK_FLAG_CLOUDS))
        for (uint k = 0u; k < u.layer_count.x; ++k) {
            vec2 s0 = vec2(0.0);
            vec2 s1 = vec2(0.0);
            int n = csk_line_layer_segments(origin, sun, u.geometry.x, u.layers[k].x, u.layers[k].y, s0, s1);
            if (n > 0) stretches[count++] = vec3(s0, float(k));
            if (n > 1) stretches[count++] = vec3(s1, float(k));
            if (n > 0) total += s0.y - s0.x;
            if (n > 1) total += s1.y - s1.x;
        }
    if (count > 0u) {
        // The line's steps spread over its stretches by their lengths, midpoint rule.
        float steps = push.sun.w;
        for (uint k = 0u; k < count; ++k) {
            vec2 seg = stretches[k].xy;
            select_layer(uint(stretches[k].z));
            float length_k = seg.y - seg.x;
            uint steps_k = uint(max(ceil(steps * length_k / max(total, 1e-6)), 1.0));
            float ds = length_k / float(steps_k);
            for (uint i = 0u; i < steps_k; ++i) {
                float s = seg.x + (float(i) + 0.5) * ds;
                float density = density_at(origin + sun * s);
                if (density > 0.0) {
                    optical_depth += density * ds;
                    s_low = min(s_low, s - 0.5 * ds);
                    s_high = max(s_high, s + 0.5 * ds);
                }
            }
        }
        optical_depth *= u.medium.y;
    }
    // The thin high layer (0.5.1) adds its optical depth to the whole line's (B, A: exact
    // under every cloud); entry and mean extinction stay the volumetric layers', or on a line
    // crossing the sheet alone, a 1 m step at the sheet.
    float cirrus = cirrus_optical_depth_toward(origin, sun);
    vec4 result = vec4(0.0, 0.0, 0.0, 1.0); // no cloud on this line
    if (optical_depth > 0.0) {
        result = vec4(s_high, optical_depth / max(s_high - s_low, 1e-3), optical_depth + cirrus,
                      exp(-(optical_depth + cirrus)));
    } else if (cirrus > 0.0) {
        float s0 = 0.0;
        float s1 = 0.0;
        csk_line_sphere_crossings(origin, sun, u.geometry.x, u.cirrus.x, s0, s1);
        result = vec4((s0 > 0.0 ? s0 : s1) + 0.5, cirrus, cirrus, exp(-cirrus));
    }
    imageStore(shadow_map, ivec3(texel, push.cascade.x), result);
}
