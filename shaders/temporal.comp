#version 450
// The temporal pass: rebuilds the full-resolution cloud layer from this frame's samples
// (one pixel per pattern block, clouds.comp with CSK_FLAG_TEMPORAL_MARCH) and the view's
// history, then composites it over the analytic sky or ground into the host's image.
//
// Per pixel: the cloud point it shows (this frame's nearest sample's representative
// distance along its ray) is reprojected into the last frame with the last camera, moved
// back by the wind; the history there is clipped to a box around this frame's samples
// nearby (mean +- z sigma in YCoCg and opacity), so stale cloud cannot persist where new
// samples disagree. A pixel marched this frame blends its sample in with weight
// u.temporal.x; the others keep the clipped history; where there is no valid history
// (first frame, cut, off-screen) they take the bilinear mix of the samples around them.
// The sky is evaluated fresh for every pixel and never reprojected: no smearing of the sky.
#extension GL_GOOGLE_include_directive : require
#include "csk_glsl_prelude.glsl"
#include "csk_shader_interface.h"
#include "csk_noise.glsl"
#include "csk_geometry.glsl"
#include "csk_cloud_model.glsl"
#include "csk_atmosphere.glsl"
#include "csk_sky.glsl"

#ifndef CSK_COLOR_FORMAT
#define CSK_COLOR_FORMAT rgba16f
#endif
#ifndef CSK_CLOUD_FORMAT
#define CSK_CLOUD_FORMAT rgba16f
#endif

layout(local_size_x = CSK_IMAGE_GROUP, local_size_y = CSK_IMAGE_GROUP) in;
layout(constant_id = 0) const uint CSK_SPEC_FLAGS = 0u;

layout(set = 0, binding = CSK_BINDING_MARCH_COLOR) uniform sampler2D march_color;
layout(set = 0, binding = CSK_BINDING_MARCH_DEPTH) uniform sampler2D march_depth;
layout(set = 0, binding = CSK_BINDING_HISTORY_IN) uniform sampler2D history_in;
// Read too with CSK_FLAG_SCENE: it holds the host's scene, composited over.
layout(set = 0, binding = CSK_BINDING_OUT_COLOR, CSK_COLOR_FORMAT) uniform image2D out_color;
layout(set = 0, binding = CSK_BINDING_OUT_CLOUD, CSK_CLOUD_FORMAT) uniform writeonly image2D out_cloud;
layout(set = 0, binding = CSK_BINDING_HISTORY_OUT, rgba16f) uniform writeonly image2D history_out;
layout(set = 0, binding = CSK_BINDING_SAMPLES_IN) uniform sampler2D samples_in;
layout(set = 0, binding = CSK_BINDING_SAMPLES_OUT, rgba8) uniform writeonly image2D samples_out;
layout(set = 0, binding = CSK_BINDING_TEMPORAL_SCENE_DEPTH) uniform sampler2D scene_depth;

bool has_flag(uint flag) {
    return (CSK_SPEC_FLAGS & flag) != 0u;
}

#include "csk_scene.glsl"
#include "csk_sky_pass.glsl"

vec3 to_ycocg(vec3 c) {
    return vec3(0.25 * c.r + 0.5 * c.g + 0.25 * c.b, 0.5 * c.r - 0.5 * c.b, -0.25 * c.r + 0.5 * c.g - 0.25 * c.b);
}

vec3 from_ycocg(vec3 y) {
    return vec3(y.x + y.y - y.z, y.x + y.z, y.x - y.y - y.z);
}

ivec2 march_size() {
    return ivec2(u.extent.zw);
}

// Where a pixel lies among the blocks' samples, in block units, and the block whose sample
// is nearest. A resolution pattern's samples lie at the blocks' centres.
vec2 block_position(ivec2 pixel) {
    float k = float(u.pattern.x);
    return u.pattern.w != 0u ? (vec2(pixel) + 0.5) / k - 0.5 : (vec2(pixel) - vec2(u.pattern.yz)) / k;
}
ivec2 nearest_block(ivec2 pixel) {
    return ivec2(floor(block_position(pixel) + 0.5));
}

const uint CSK_MARCH_PARTS = ((CSK_SPEC_FLAGS & CSK_FLAG_MARCH_PARTS_MASK) >> CSK_FLAG_MARCH_PARTS_SHIFT) + 1u;

// This frame's sample of block `cell` (clamped to the march image): its parts (CSK_MARCH_PARTS
// invocations shared the ray, each from transmittance 1; part z in column x + z march
// widths) composited in order, L = L0 + T0 L1 + T0 T1 L2 ..., each part's light completed
// with the transmittance x in front of it (its sun light of the octaves' build-up terms in x
// and x^2, in its distance texel's G and B: clouds.comp's march_segment); `depth` the cloud's
// distance (R, the opacity-weighted mean over the parts; part 0's where there is next to no
// cloud: where the ray crosses the layer) and the scene's (G, part 0's).
void composite_sample(ivec2 cell, out vec4 color, out vec2 depth) {
    ivec2 c = clamp(cell, ivec2(0), march_size() - 1);
    color = texelFetch(march_color, c, 0);
    depth = texelFetch(march_depth, c, 0).rg * CSK_MARCH_DISTANCE_UNIT;
    const uint parts = CSK_MARCH_PARTS;
    if (parts == 1u) return;
    float transmittance = 1.0 - color.a;
    float weighted = color.a * depth.x;
    for (uint z = 1u; z < parts; ++z) {
        ivec2 texel = c + ivec2(int(z) * march_size().x, 0);
        vec4 part = texelFetch(march_color, texel, 0);
        vec3 distance_later = texelFetch(march_depth, texel, 0).rgb;
        float x = transmittance;
        color.rgb += x * (part.rgb + u.sun_color.xyz * (x * (distance_later.y + x * distance_later.z)));
        weighted += x * part.a * (distance_later.x * CSK_MARCH_DISTANCE_UNIT);
        transmittance *= 1.0 - part.a;
    }
    color.a = 1.0 - transmittance;
    if (color.a > 1e-4) depth.x = weighted / color.a;
}

// A block's sample as the pixels use it: composited, or with the cost diagnostic (the march
// images hold costs then) no cloud.
void read_sample(ivec2 cell, out vec4 color, out vec2 depth) {
    color = vec4(0.0);
    depth = vec2(0.0, CSK_NO_SCENE);
    if (!has_flag(CSK_FLAG_MARCH_COST)) composite_sample(cell, color, depth);
}

// With CSK_FLAG_STAGED_SAMPLES (GPUs) this frame's samples around the workgroup's pixels are
// composited once per workgroup into shared memory: each pixel reads the 3x3 blocks around
// its nearest one, and over a row of 8 pixels those span at most 7 blocks (the 2x2 patterns;
// 5 for 4x4). CPU implementations run a workgroup's invocations one after the other and pay
// for each barrier: there every pixel reads its own (1.5x faster on lavapipe).
const int CSK_STAGED = 7;
shared vec4 staged_color[CSK_STAGED * CSK_STAGED];
shared vec2 staged_depth[CSK_STAGED * CSK_STAGED];

ivec2 staged_origin() {
    return nearest_block(ivec2(gl_WorkGroupID.xy * CSK_IMAGE_GROUP)) - 1;
}

void stage_samples() {
    if (!has_flag(CSK_FLAG_STAGED_SAMPLES)) return; // a specialization constant: the whole workgroup returns
    ivec2 origin = staged_origin();
    for (uint i = gl_LocalInvocationIndex; i < uint(CSK_STAGED * CSK_STAGED); i += CSK_IMAGE_GROUP * CSK_IMAGE_GROUP) {
        vec4 color;
        vec2 depth;
        read_sample(origin + ivec2(int(i) % CSK_STAGED, int(i) / CSK_STAGED), color, depth);
        staged_color[i] = color;
        staged_depth[i] = depth;
    }
    barrier();
}

// Block `cell`'s sample and its distances (the cloud's, the scene's): staged, or read (a
// ray of one part reads only the texel asked for).
int staged_index(ivec2 cell) {
    ivec2 at = clamp(cell - staged_origin(), ivec2(0), ivec2(CSK_STAGED - 1));
    return at.y * CSK_STAGED + at.x;
}
vec4 sample_of(ivec2 cell) {
    if (has_flag(CSK_FLAG_STAGED_SAMPLES)) return staged_color[staged_index(cell)];
    if (has_flag(CSK_FLAG_MARCH_COST)) return vec4(0.0);
    if (CSK_MARCH_PARTS == 1u) return texelFetch(march_color, clamp(cell, ivec2(0), march_size() - 1), 0);
    vec4 color;
    vec2 depth;
    composite_sample(cell, color, depth);
    return color;
}
vec2 distances_of(ivec2 cell) {
    if (has_flag(CSK_FLAG_STAGED_SAMPLES)) return staged_depth[staged_index(cell)];
    if (has_flag(CSK_FLAG_MARCH_COST)) return vec2(0.0, CSK_NO_SCENE);
    if (CSK_MARCH_PARTS == 1u)
        return texelFetch(march_depth, clamp(cell, ivec2(0), march_size() - 1), 0).rg * CSK_MARCH_DISTANCE_UNIT;
    vec4 color;
    vec2 depth;
    composite_sample(cell, color, depth);
    return depth;
}

// CSK_DEBUG_OUTPUT_MARCH_COST: the march's cost (clouds.comp's march_cost, one per march
// texel) of the invocation that comes index-th in dispatch order, workgroup after workgroup
// of 8x8 over the blocks, part after part (the dispatch's z), as cloudsky.h lays it out;
// (0, 0, 0, 1) for a launched invocation outside the blocks, 0 past the last one.
vec4 march_cost_in_dispatch_order(uint index) {
    const uint lanes = CSK_IMAGE_GROUP * CSK_IMAGE_GROUP;
    uvec2 size = u.extent.zw;
    uvec2 groups = (size + CSK_IMAGE_GROUP - 1u) / CSK_IMAGE_GROUP;
    const uint parts = CSK_MARCH_PARTS; // the dispatch's z: part z of block (x, y) at column x + z widths
    uint group = index / lanes, lane = index % lanes;
    if (group >= groups.x * groups.y * parts) return vec4(0.0);
    uint part = group / (groups.x * groups.y), in_part = group % (groups.x * groups.y);
    uvec2 block = uvec2(in_part % groups.x, in_part / groups.x) * CSK_IMAGE_GROUP +
                  uvec2(lane % CSK_IMAGE_GROUP, lane / CSK_IMAGE_GROUP);
    if (!all(lessThan(block, size))) return vec4(0.0, 0.0, 0.0, 1.0);
    return texelFetch(march_color, ivec2(block.x + part * size.x, block.y), 0);
}

// The clip box of a pixel's samples (the 3x3 blocks around its nearest, those of them that
// are usable), in YCoCg and opacity: mean, deviation and range; and the distance to
// reproject with: the nearest cloud among them (its motion is what an edge pixel shows),
// 1e30 where none has cloud.
struct SampleBox {
    vec4 mean, sigma, lo, hi;
    float cloud_depth;
};

SampleBox box_of(vec4 around[9], vec2 distances[9], float usable[9], float usable_count) {
    vec4 sum = vec4(0.0), sum_sq = vec4(0.0);
    SampleBox box;
    box.lo = vec4(1e30);
    box.hi = vec4(-1e30);
    box.cloud_depth = 1e30;
    for (int i = 0; i < 9; ++i) {
        if (usable[i] == 0.0) continue;
        vec4 s = around[i];
        if (s.a > 0.05) box.cloud_depth = min(box.cloud_depth, distances[i].x);
        vec4 y = vec4(to_ycocg(s.rgb), s.a);
        sum += y;
        sum_sq += y * y;
        box.lo = min(box.lo, y);
        box.hi = max(box.hi, y);
    }
    box.mean = sum / usable_count;
    box.sigma = sqrt(max(sum_sq / usable_count - box.mean * box.mean, vec4(0.0)));
    return box;
}

// Without a scene every sample is usable, so a box depends on the nearest block alone: with
// staged samples the workgroup makes each once (the blocks that can be a pixel's nearest:
// the staged ones but the border) instead of each pixel its own.
const int CSK_BOXED = CSK_STAGED - 2;
shared vec4 boxed_mean[CSK_BOXED * CSK_BOXED], boxed_sigma[CSK_BOXED * CSK_BOXED];
shared vec4 boxed_lo[CSK_BOXED * CSK_BOXED], boxed_hi[CSK_BOXED * CSK_BOXED];
shared float boxed_cloud_depth[CSK_BOXED * CSK_BOXED];

bool staged_boxes() {
    return has_flag(CSK_FLAG_STAGED_SAMPLES) && !has_flag(CSK_FLAG_SCENE);
}

void stage_boxes() {
    if (!staged_boxes()) return; // specialization constants: the whole workgroup returns
    ivec2 first = staged_origin() + 1;
    for (uint i = gl_LocalInvocationIndex; i < uint(CSK_BOXED * CSK_BOXED); i += CSK_IMAGE_GROUP * CSK_IMAGE_GROUP) {
        ivec2 nearest = first + ivec2(int(i) % CSK_BOXED, int(i) / CSK_BOXED);
        vec4 around[9];
        vec2 distances[9];
        float usable[9];
        for (int k = 0; k < 9; ++k) {
            ivec2 cell = nearest + ivec2(k % 3 - 1, k / 3 - 1);
            around[k] = sample_of(cell);
            distances[k] = distances_of(cell);
            usable[k] = 1.0;
        }
        SampleBox box = box_of(around, distances, usable, 9.0);
        boxed_mean[i] = box.mean;
        boxed_sigma[i] = box.sigma;
        boxed_lo[i] = box.lo;
        boxed_hi[i] = box.hi;
        boxed_cloud_depth[i] = box.cloud_depth;
    }
    barrier();
}

SampleBox staged_box(ivec2 nearest) {
    ivec2 at = clamp(nearest - (staged_origin() + 1), ivec2(0), ivec2(CSK_BOXED - 1));
    int i = at.y * CSK_BOXED + at.x;
    SampleBox box;
    box.mean = boxed_mean[i];
    box.sigma = boxed_sigma[i];
    box.lo = boxed_lo[i];
    box.hi = boxed_hi[i];
    box.cloud_depth = boxed_cloud_depth[i];
    return box;
}

// The full-resolution pixel that block `cell` marched this frame.
ivec2 marched_pixel(ivec2 cell) {
    ivec2 k = ivec2(u.pattern.x);
    return min(cell * k + ivec2(u.pattern.yz), ivec2(u.extent.xy) - 1);
}

// The history at `uv` through a Catmull-Rom filter: bilinear resampling blurs a moving
// history a little every frame, which adds up. Five bilinear taps over the 4x4 texels: the
// filter's four corners weigh at most 1/64 between them and are left out (the others
// renormalised), which saves four of nine reads.
vec4 history_at(vec2 uv) {
    vec2 size = vec2(textureSize(history_in, 0));
    vec2 position = uv * size;
    vec2 center = floor(position - 0.5) + 0.5;
    vec2 f = position - center;
    vec2 w0 = f * (-0.5 + f * (1.0 - 0.5 * f));
    vec2 w1 = 1.0 + f * f * (-2.5 + 1.5 * f);
    vec2 w2 = f * (0.5 + f * (2.0 - 1.5 * f));
    vec2 w3 = f * f * (-0.5 + 0.5 * f);
    vec2 w12 = w1 + w2;
    vec2 t0 = (center - 1.0) / size, t3 = (center + 2.0) / size, t12 = (center + w2 / w12) / size;
    vec4 r = vec4(0.0);
    r += textureLod(history_in, vec2(t12.x, t0.y), 0.0) * (w12.x * w0.y);
    r += textureLod(history_in, vec2(t0.x, t12.y), 0.0) * (w0.x * w12.y);
    r += textureLod(history_in, vec2(t12.x, t12.y), 0.0) * (w12.x * w12.y);
    r += textureLod(history_in, vec2(t3.x, t12.y), 0.0) * (w3.x * w12.y);
    r += textureLod(history_in, vec2(t12.x, t3.y), 0.0) * (w12.x * w3.y);
    float total = w12.x * (w0.y + w12.y + w3.y) + (w0.x + w3.x) * w12.y;
    return r / total;
}

// What samples_in keeps beside a history pixel: how many of its own samples its value averages
// (R), and whether the surface it showed (G, csk_scene_code) is the one with scene code `code`.
float samples_kept(vec4 kept) {
    return floor(kept.r * 255.0 + 0.5);
}
bool kept_surface_is(vec4 kept, float code) {
    return abs(kept.g - code) <= 3.0 / 255.0;
}

// Near a silhouette the history of this pixel's surface alone (scene code `code`, as
// samples_in keeps it): the bilinear mix of those of the 2x2 texels around `uv` that showed
// it, and how many samples the nearest of them averages. The Catmull-Rom filter's taps reach two
// texels across the edge, and the other side's cloud they mix in comes back every frame
// (Scene.FlyingPastAMountainEdgeLeavesNoHalo on lavapipe: the band's error 8.74% that way,
// 7.97% this way, 3.63% marching every pixel). False where none of the four showed this
// surface.
bool history_of_surface(vec2 uv, float code, out vec4 h, out float had) {
    ivec2 size = textureSize(history_in, 0);
    vec2 position = uv * vec2(size) - 0.5;
    ivec2 base = ivec2(floor(position));
    vec2 f = position - vec2(base);
    h = vec4(0.0);
    had = 0.0;
    float total = 0.0, nearest = 0.0;
    for (int i = 0; i < 4; ++i) {
        ivec2 texel = clamp(base + ivec2(i & 1, i >> 1), ivec2(0), size - 1);
        vec4 kept = texelFetch(samples_in, texel, 0);
        if (!kept_surface_is(kept, code)) continue;
        float weight = ((i & 1) != 0 ? f.x : 1.0 - f.x) * ((i >> 1) != 0 ? f.y : 1.0 - f.y);
        h += weight * texelFetch(history_in, texel, 0);
        total += weight;
        if (weight >= nearest) {
            nearest = weight;
            had = samples_kept(kept);
        }
    }
    if (!(total > 0.0)) return false;
    h /= total;
    return true;
}

// The host's cloud image, when it asked for one: the pixel's cloud, or the cost diagnostic.
void store_cloud_output(ivec2 pixel, vec4 cloud) {
    if (has_flag(CSK_FLAG_MARCH_COST)) {
        imageStore(out_cloud, pixel, march_cost_in_dispatch_order(uint(pixel.y) * u.extent.x + uint(pixel.x)));
    } else if (has_flag(CSK_FLAG_CLOUD_OUTPUT)) {
        imageStore(out_cloud, pixel, cloud);
    }
}

void main() {
    stage_samples(); // every invocation takes part in both, before any returns
    stage_boxes();
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (pixel.x >= int(u.extent.x) || pixel.y >= int(u.extent.y)) return;

    vec2 ndc = (vec2(pixel) + 0.5) / vec2(u.extent.xy) * 2.0 - 1.0;
    vec4 on_ray = u.world_from_clip * vec4(ndc, 0.5, 1.0);
    vec3 dir = normalize(on_ray.xyz / on_ray.w);
    vec3 sun = u.sun.xyz;
    float t_ground = csk_ground_distance(dir.y, u.geometry.x, u.geometry.w);

    // The host's scene: a pixel whose geometry is nearer than the cloud layer shows no cloud
    // (and costs next to nothing): the host's colour stays as it was drawn (but for the
    // aerial perspective, when on).
    float t_scene = csk_scene_distance(pixel, ndc);
    bool geometry = t_scene < CSK_NO_SCENE;
    vec2 screen_uv = (vec2(pixel) + 0.5) / vec2(u.extent.xy);
    if (geometry) {
        vec2 seg0 = vec2(0.0), seg1 = vec2(0.0);
        float t_end = min(t_ground >= 0.0 ? min(t_ground, u.medium.x) : u.medium.x, t_scene);
        if (csk_layer_segments(dir.y, u.geometry.x, u.geometry.y, u.geometry.z, t_end, seg0, seg1) == 0) {
            imageStore(history_out, pixel, vec4(0.0));
            imageStore(samples_out, pixel, vec4(0.0, csk_scene_code(t_scene), 0.0, 0.0));
            store_cloud_output(pixel, vec4(0.0));
            if (u.scene.z < 0.5) {
                imageStore(out_color, pixel, vec4(0.0, 0.0, 0.0, 1.0));
            } else if (u.atmosphere.z > 0.5) {
                vec4 scene = imageLoad(out_color, pixel);
                imageStore(out_color, pixel,
                           vec4(csk_apply_aerial(scene.rgb, 1.0, aerial_at(screen_uv, t_scene), u.sun.w), scene.a));
            }
            return;
        }
    }

    // Where this pixel lies among the blocks' samples, in block units. A resolution pattern's
    // samples lie at the blocks' centres and belong to no pixel: every pixel takes the
    // upsampled estimate as its new sample, every frame.
    float k = float(u.pattern.x);
    bool resolution = u.pattern.w != 0u;
    vec2 at = block_position(pixel);
    ivec2 nearest = nearest_block(pixel);
    bool marched = !resolution && marched_pixel(nearest) == pixel && all(lessThan(nearest, march_size())) &&
                   all(greaterThanEqual(nearest, ivec2(0)));
    // This frame's samples of the 3x3 blocks around the pixel, read once: the clip box, the
    // reprojection distance and the bilinear estimate all use them.
    // With their distances (R the cloud's, G the scene's) where they are used: with a scene
    // every sample's, else those with cloud and the nearest's (read where not staged).
    vec4 around[9];
    vec2 distances[9];
    for (int i = 0; i < 9; ++i) {
        ivec2 cell = nearest + ivec2(i % 3 - 1, i / 3 - 1);
        around[i] = sample_of(cell);
        bool used = has_flag(CSK_FLAG_STAGED_SAMPLES) || has_flag(CSK_FLAG_SCENE) || around[i].a > 0.05 || i == 4;
        distances[i] = used ? distances_of(cell) : vec2(0.0);
    }
    vec4 current = around[4];

    // With a scene, only samples whose rays met the same surface (or, like this pixel, none)
    // stand for this pixel: across a silhouette the other side's samples saw other geometry,
    // and taking them would draw a halo of sky around it or cloud on it.
    float usable[9];
    float usable_count = 0.0;
    for (int i = 0; i < 9; ++i) {
        usable[i] = has_flag(CSK_FLAG_SCENE) && !csk_same_surface(t_scene, distances[i].y) ? 0.0 : 1.0;
        usable_count += usable[i];
    }
    if (usable_count == 0.0) { // no sample saw this pixel's surface: take them all
        for (int i = 0; i < 9; ++i) usable[i] = 1.0;
        usable_count = 9.0;
    }

    // The box of this frame's usable samples around the pixel (without a scene all of them,
    // and with staged samples the workgroup made it once for its block: stage_boxes).
    SampleBox box;
    if (staged_boxes()) {
        box = staged_box(nearest);
    } else {
        box = box_of(around, distances, usable, usable_count);
    }

    // Without history: the bilinear mix of the four samples around the pixel (the lower-left
    // one is the nearest or the one before it, so all four are among the 3x3), of the usable
    // ones; if none of the four is, the usable ones' mean.
    vec2 base = floor(at);
    vec2 f = at - base;
    int b = (int(base.y) - nearest.y + 1) * 3 + (int(base.x) - nearest.x + 1);
    vec4 corner_weights = vec4((1.0 - f.x) * (1.0 - f.y) * usable[b], f.x * (1.0 - f.y) * usable[b + 1],
                               (1.0 - f.x) * f.y * usable[b + 3], f.x * f.y * usable[b + 4]);
    float corner_total = corner_weights.x + corner_weights.y + corner_weights.z + corner_weights.w;
    vec4 spatial = vec4(0.0);
    if (corner_total > 1e-6) {
        spatial = (around[b] * corner_weights.x + around[b + 1] * corner_weights.y + around[b + 3] * corner_weights.z +
                   around[b + 4] * corner_weights.w) / corner_total;
    } else {
        for (int i = 0; i < 9; ++i) spatial += around[i] * usable[i];
        spatial /= usable_count;
    }
    bool fresh = marched || resolution; // a new sample of this pixel this frame
    vec4 fresh_value = resolution ? spatial : current;
    vec4 result = fresh ? fresh_value : spatial;
    // How many of the pixel's own samples its value averages (0: only the estimate from the
    // samples around it). A value that never met a sample of its own is not kept: it is
    // estimated again from this frame's samples, which are always fresh.
    float samples = fresh ? 1.0 : 0.0;

    if (u.temporal.y > 0.5) {
        // The cloud point this pixel shows, from the nearest sample's distance along its ray.
        float depth = box.cloud_depth < 1e29 ? box.cloud_depth : distances[4].x;
        if (!(depth > 0.0)) depth = 20000.0; // no layer on the ray: any distance reprojects the sky alike
        depth = min(depth, t_scene);          // geometry in front of the cloud moves as geometry
        vec4 prev = u.prev_clip_from_world * vec4(dir * depth, 1.0);
        vec2 uv = prev.xy / prev.w * 0.5 + 0.5;
        if (prev.w > 0.0 && all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)))) {
            // Near a silhouette (a sample around saw other geometry) only this surface's
            // history; elsewhere the sharper filter, and the surface of the texel it lands on.
            bool near_silhouette = has_flag(CSK_FLAG_SCENE) && usable_count < 9.0;
            vec4 h;
            float had;
            bool same_surface = true;
            if (near_silhouette) {
                same_surface = history_of_surface(uv, csk_scene_code(t_scene), h, had);
                if (!same_surface) h = vec4(0.0);
            } else {
                h = history_at(uv);
                ivec2 texel = clamp(ivec2(uv * vec2(u.extent.xy)), ivec2(0), ivec2(u.extent.xy) - 1);
                vec4 kept = texelFetch(samples_in, texel, 0);
                had = samples_kept(kept);
                // A history pixel of other geometry (the silhouette moved over it) is not this
                // pixel's past: start again from this frame's samples.
                same_surface = !has_flag(CSK_FLAG_SCENE) || kept_surface_is(kept, csk_scene_code(t_scene));
            }
            if (!any(isnan(h)) && !any(isinf(h))) {
                // The clip box tightens with the parallax, the part of the motion that depends
                // on the distance and so on an estimate (rotation reprojects exactly): a pixel
                // without parallax keeps detail finer than the pattern's blocks, which the
                // samples around it cannot see; one with parallax is held to what this
                // frame's samples allow (no ghosts).
                vec4 far = u.prev_clip_from_world * vec4(dir, 0.0);
                vec2 uv_far = far.xy / far.w * 0.5 + 0.5;
                float motion = far.w > 0.0 ? length((uv - uv_far) * vec2(u.extent.xy)) / k : 1.0;
                float z = mix(8.0, u.temporal.z, clamp(motion, 0.0, 1.0));
                vec4 box_lo = motion < 0.05 ? vec4(-1e30)
                                            : max(box.lo - (box.hi - box.lo) * (1.0 - motion), box.mean - z * box.sigma);
                vec4 box_hi = motion < 0.05 ? vec4(1e30)
                                            : min(box.hi + (box.hi - box.lo) * (1.0 - motion), box.mean + z * box.sigma);
                vec4 y = clamp(vec4(to_ycocg(h.rgb), h.a), box_lo, box_hi);
                vec4 clipped = vec4(from_ycocg(y.xyz), y.w);
                // Every resampling of a moving history blurs it a little, and a pixel gets a
                // new sample only once per block cycle: the faster the image moves, the more
                // of the new sample it takes, down to the still camera's averaging weight.
                float moved = length(uv * vec2(u.extent.xy) - (vec2(pixel) + 0.5));
                if (!same_surface) {
                    // keep this frame's estimate
                } else if (fresh) {
                    samples = min(had + 1.0, 255.0);
                    float weight = max(max(1.0 / samples, u.temporal.x), clamp(2.0 * moved, 0.0, 1.0));
                    result = mix(clipped, fresh_value, weight);
                } else if (had > 0.0) {
                    samples = had;
                    result = clipped;
                }
            }
        }
    }
    // Clipping colour and opacity separately, and the filter's negative lobes, could leave
    // more radiance than the opacity can carry: hold it to what the sun and ambient supply
    // along this ray (csk_source_bound).
    result.a = clamp(result.a, 0.0, 1.0);
    // The haze the clouds gained (aerial perspective) grows with distance: at most what the
    // volume's last slice holds.
    vec3 supply = csk_source_bound(dot(dir, sun), u.medium.w, u.octaves, u.sun_color.xyz, u.ambient_top,
                                   u.ambient_bottom, u.medium.z) +
                  aerial_at(screen_uv, u.atmosphere.y).xyz * u.sun.w;
    // The thin high layer's ice scatters forward more strongly than the clouds' phase.
    if (u.cirrus.y > 0.0)
        supply = max(supply, csk_cirrus_source(dot(dir, sun), u.sun_color.xyz, u.ambient_top, u.ambient_bottom,
                                               u.medium.z) +
                                 aerial_at(screen_uv, u.atmosphere.y).xyz * u.sun.w);
    result.rgb = min(max(result.rgb, vec3(0.0)), supply * result.a);

    imageStore(history_out, pixel, result);
    imageStore(samples_out, pixel, vec4(samples / 255.0, csk_scene_code(t_scene), 0.0, 0.0));
    if (geometry && u.scene.z > 0.5) {
        vec4 scene = imageLoad(out_color, pixel);
        vec3 hazed = csk_apply_aerial(scene.rgb, 1.0, aerial_at(screen_uv, t_scene), u.sun.w);
        imageStore(out_color, pixel, vec4(hazed * (1.0 - result.a) + result.rgb, scene.a));
    } else if (geometry) {
        imageStore(out_color, pixel, vec4(result.rgb, 1.0)); // the host composites frame->cloud
    } else {
        vec3 background = sky_background(dir, sun, t_ground, screen_uv);
        imageStore(out_color, pixel, vec4(background * (1.0 - result.a) + result.rgb, 1.0));
    }
    store_cloud_output(pixel, result);
}
