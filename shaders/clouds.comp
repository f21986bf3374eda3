#version 450
// The cloud pass: per pixel, march the view ray through the cloud shell (paper section
// 3.2), light each sample with a short march toward the sun, and composite the result
// over the analytic sky or ground into the host's colour image.
//
// With CSK_FLAG_TEMPORAL_MARCH it marches one pixel of each pattern block instead (the one
// at u.pattern.yz within the block, or with a resolution pattern the block's centre), writes the cloud alone (premultiplied radiance,
// opacity) to out_color and its representative distance to out_cloud's R, one texel per
// block; the temporal pass (temporal.comp) rebuilds the full image from them and history.
//
// Output image formats are compile-time variants (CSK_COLOR_FORMAT, CSK_CLOUD_FORMAT);
// every other choice is a bit of the specialization constant CSK_SPEC_FLAGS, so the
// untaken branches are compiled out.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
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

// Read too with CSK_FLAG_SCENE: it holds the host's scene, composited over.
layout(set = 0, binding = CSK_BINDING_OUT_COLOR, CSK_COLOR_FORMAT) uniform image2D out_color;
layout(set = 0, binding = CSK_BINDING_OUT_CLOUD, CSK_CLOUD_FORMAT) uniform writeonly image2D out_cloud;
layout(set = 0, binding = CSK_BINDING_SCENE_DEPTH) uniform sampler2D scene_depth;

bool has_flag(uint flag) {
    return (CSK_SPEC_FLAGS & flag) != 0u;
}

#include "csk_scene.glsl"
#include "csk_sky_pass.glsl"

// Counters of this invocation (CSK_FLAG_FETCH_COUNTS and CSK_FLAG_MARCH_COST only; compiled
// out otherwise).
uint g_fetches = 0u;
uint g_light_fetches = 0u;
uint g_steps = 0u;
uint g_light_samples = 0u;
// Dependent texture-read rounds: the reads issued together (a batched step, a light batch)
// count once, each read that waits for an earlier one's result counts again. A GPU's march
// is a chain of these latencies; the cost model's unit (docs/cost-model.md).
uint g_rounds = 0u;

bool counting() {
    return has_flag(CSK_FLAG_FETCH_COUNTS) || has_flag(CSK_FLAG_MARCH_COST);
}
void count_fetches(uint n) {
    if (counting()) g_fetches += n;
}
void count_rounds(uint n) {
    if (has_flag(CSK_FLAG_MARCH_COST)) g_rounds += n;
}

// Texture reads of one sample: 1 through the hardware filter; 8 (3D) or 4 (2D) texel
// reads with CSK_FLAG_EXACT_FILTER.
uint reads_3d() {
    return has_flag(CSK_FLAG_EXACT_FILTER) ? 8u : 1u;
}
uint reads_2d() {
    return has_flag(CSK_FLAG_EXACT_FILTER) ? 4u : 1u;
}

#include "csk_cloud_fields.glsl"

uint weather_reads() {
    return u.light.z > 0.0 ? 2u * reads_2d() : reads_2d();
}

// The cheap density at camera-relative point p: weather map and base noise, the noise read
// only where the weather allows cloud (work-efficient order, for CPU implementations).
// `coverage` and `type` get the weather's coverage (0 outside the layer) and cloud type there.
float base_density_at(vec3 p, float rel_alt, float h, out float coverage, out float type) {
    coverage = 0.0;
    type = 0.0;
    if (h <= 0.0 || h >= 1.0) return 0.0;
    vec4 weather = weather_at(weather_uv(p));
    coverage = layer_coverage(weather);
    type = layer_type(weather);
    count_fetches(coverage > 0.0 ? weather_reads() + reads_3d() : weather_reads());
    count_rounds(coverage > 0.0 ? 2u : 1u); // the base noise is read once the weather is known
    if (coverage <= 0.0) return 0.0;
    return base_density_from(weather, sample_3d(base_noise, base_uvw(p, rel_alt)), h);
}
float base_density_at(vec3 p, float rel_alt, float h) {
    float coverage;
    float type;
    return base_density_at(p, rel_alt, h, coverage, type);
}

// The detailed density, given the cheap one at the same point.
float detailed_density_at(vec3 p, float rel_alt, float h, float base_density) {
    count_fetches(reads_3d());
    count_rounds(1u);
    return csk_detailed_density(base_density, sample_3d(detail_noise, detail_uvw(p, rel_alt)), h, u.light.y);
}

// The thin high layer's optical depth toward the sun for every sample of the stretch being
// marched, taken once at the stretch's middle when the march takes long and short steps (the
// real-time presets): per sample, its read cost `high` 0.04-0.08 ms over clouds on an H200 at
// 2560x1440 (the sheet's target is 0.03 ms). The `reference` preset reads it per sample.
float g_stretch_cirrus = 0.0;

// Samples whose reads are issued together (light_optical_depth explains the batches).
const uint CSK_LIGHT_BATCH = (CSK_SPEC_FLAGS & CSK_FLAG_LIGHT_BATCH_8) != 0u ? 8u : 4u;

// The view's layer shadow map (render.cpp; the cloud shadow stand-in without one): each
// volumetric layer's optical depth toward the sun on lines parallel to it, layer k in channel k.
layout(set = 0, binding = CSK_BINDING_LAYER_SHADOW) uniform sampler2DArray layer_shadow;

// Optical depth (before the absorption factor) toward the sun from camera-relative point p
// through layer j, the selected one, sampled at the light march's step (light distance / light
// steps), at most light_steps samples a crossing (a longer one takes longer steps), with the
// light march's detail. With CSK_FLAG_BATCHED_FETCH a batch's reads are issued first (as
// light_optical_depth's).
float marched_layer_optical_depth(vec3 p) {
    uint max_samples = u.counts.z;
    float sample_length = u.light.x / float(u.counts.z);
    bool detailed = has_flag(CSK_FLAG_LIGHT_DETAIL);
    float optical_depth = 0.0;
    vec2 crossing[2];
    int count = csk_line_layer_segments(p, u.sun.xyz, u.geometry.x, g_layer_bottom, g_layer_top, crossing[0],
                                        crossing[1]);
    for (int c = 0; c < count; ++c) {
        float length = crossing[c].y - crossing[c].x;
        uint n = clamp(uint(ceil(length / sample_length)), 1u, max_samples);
        float ds = length / float(n);
        float sum = 0.0;
        if (has_flag(CSK_FLAG_BATCHED_FETCH)) {
            for (uint first = 0u; first < n; first += CSK_LIGHT_BATCH) {
                count_rounds(1u);
                float h[CSK_LIGHT_BATCH];
                vec4 weather[CSK_LIGHT_BATCH];
                vec4 base[CSK_LIGHT_BATCH];
                vec4 detail[CSK_LIGHT_BATCH];
                [[unroll]] for (uint k = 0u; k < CSK_LIGHT_BATCH; ++k) {
                    vec3 q = p + u.sun.xyz * (crossing[c].x + (float(first + k) + 0.5) * ds);
                    float q_alt = csk_relative_altitude(q, u.geometry.x);
                    h[k] = height_fraction(q_alt);
                    weather[k] = vec4(0.0);
                    base[k] = vec4(0.0);
                    detail[k] = vec4(0.0);
                    if (first + k < n) {
                        weather[k] = weather_at(weather_uv(q));
                        base[k] = sample_3d(base_noise, base_uvw(q, q_alt));
                        if (detailed) detail[k] = sample_3d(detail_noise, detail_uvw(q, q_alt));
                        count_fetches(weather_reads() + reads_3d() + (detailed ? reads_3d() : 0u));
                    }
                }
                [[unroll]] for (uint k = 0u; k < CSK_LIGHT_BATCH; ++k) {
                    if (first + k >= n || h[k] <= 0.0 || h[k] >= 1.0) continue;
                    float density = base_density_from(weather[k], base[k], h[k]);
                    if (detailed && density > 0.0)
                        density = csk_detailed_density(density, detail[k], h[k], u.light.y);
                    sum += density;
                }
            }
        } else {
            for (uint i = 0u; i < n; ++i) {
                vec3 q = p + u.sun.xyz * (crossing[c].x + (float(i) + 0.5) * ds);
                float q_alt = csk_relative_altitude(q, u.geometry.x);
                float h = height_fraction(q_alt);
                float density = base_density_at(q, q_alt, h);
                if (detailed && density > 0.0) density = detailed_density_at(q, q_alt, h, density);
                sum += density;
            }
        }
        optical_depth += sum * ds;
    }
    return optical_depth;
}

// The other layers' optical depth toward the sun from camera-relative point p (relative
// altitude rel_alt; 0.5.1: a deck above shadows the one below), read from the layer shadow map
// (CSK_FLAG_LAYER_MAP, the real-time presets on GPUs, 0.5.2) on the first cascade that holds
// p: each layer above p once (the map's line through p holds its whole crossing toward the
// sun, the sun being above p's horizon), a layer below p none (layers do not overlap). None
// where no cascade holds p (beyond 80 km across the sun's direction) or the sun is below p's
// horizon.
float mapped_other_layers(vec3 p, float rel_alt) {
    if (u.layer_shadow.x <= 0.0 || dot(csk_local_up(p, u.geometry.x), u.sun.xyz) <= 0.0) return 0.0;
    float margin = u.layer_shadow.y;
    for (int c = 0; c < int(u.layer_shadow.x); ++c) {
        vec2 uv = vec2(dot(u.layer_shadow_u[c].xyz, p) + u.layer_shadow_u[c].w,
                       dot(u.layer_shadow_v[c].xyz, p) + u.layer_shadow_v[c].w);
        if (any(lessThan(uv, vec2(margin))) || any(greaterThan(uv, vec2(1.0 - margin)))) continue;
        count_fetches(1u);
        count_rounds(1u);
        vec4 depths = textureLod(layer_shadow, vec3(uv, float(c)), 0.0);
        float optical_depth = 0.0;
        for (uint j = 0u; j < u.layer_count.x; ++j)
            if (j != g_layer_index && u.layers[j].x >= rel_alt) optical_depth += depths[j];
        return optical_depth;
    }
    return 0.0;
}

// The same, every crossing of the other layers marched (marched_layer_optical_depth; the
// `reference` preset, CPU implementations). Three decks took 1.98 times one deck's time on an
// H200 at 2560x1440 `high` (mean of 8 scenarios; errors against `reference` at 1280x720
// 0.96-3.53%), 1.18 times without the decks' shadows (0.5.0). Measured and rejected: the cheap
// density for these samples (1.78 times, errors 1.11-5.06%: too dark without the erosion); one
// sample every light distance (1.68 times) or at each crossing's middle (1.44 times), which
// fall between the dense lower part of a stratocumulus deck under a high sun
// (Layers.ADeckAboveShadowsTheDeckBelow); half the samples broke the `reference` preset's 1%
// against the CPU. The selected layer is selected again at the end.
float marched_other_layers(vec3 p) {
    uint own = g_layer_index;
    float optical_depth = 0.0;
    for (uint j = 0u; j < u.layer_count.x; ++j) {
        if (j == own) continue;
        select_layer(j);
        optical_depth += marched_layer_optical_depth(p);
    }
    select_layer(own);
    return u.medium.y * optical_depth;
}

// Optical depth from camera-relative point p toward the sun, as x the sample's own layer's and
// y what lies beyond it: x from `light_steps` midpoint samples over the light distance or to
// where the light ray leaves the layer if that is nearer (light_march_distance; the real-time
// presets' steps growing away from the point); y the planet's shadow (a depth no light
// crosses), with several layers the other layers' crossings (mapped_other_layers,
// marched_other_layers), and the thin high layer's where the light ray crosses it. The column
// incidence (sun_octaves_at) compares the own layer's part alone with the sample's column.
//
// With CSK_FLAG_BATCHED_FETCH the samples are taken CSK_LIGHT_BATCH at a time (4, or 8 with
// CSK_FLAG_LIGHT_BATCH_8), and every texture read of a batch (weather, base and detail noise
// of each sample) is issued before any result is used: a GPU then waits for one read latency
// per batch instead of up to three per sample, which is what bounds a long ray (the reads
// are independent of one another; only the work-efficient order made them wait). The result
// is the same: a sample beyond the layer's exit is read but not counted.

const float CSK_PLANET_SHADOW_DEPTH = 1e20;

// The light march's length from p inside the current layer: the light distance, or less
// where the light ray leaves the layer before it, so that a thin deck's few samples all fall
// inside it (0.5.4: three decks of 360-1850 m at 160x90 on lavapipe, `high` against
// `reference`: 1.26 / 3.28 / 1.82 / 3.85 / 2.87 / 1.48% on cumulus_ground, overcast_stratus,
// flight_through_layer, sunset_above, paper_view_20, cruise, against 1.33 / 4.65 / 1.99 / 3.85
// / 2.97 / 1.50% over the whole light distance; the 2.5 km layer's figures within 0.01%).
// The exit is taken along the local vertical (mu: the sun's cosine with p's up): over the at
// most few kilometres of a light march the sphere departs from that plane by d^2 / 2R (0.1 m
// at 1.2 km), and one division is what it costs (an exact crossing of both spheres made the
// cloud pass 5-7% slower on an H100).
float light_march_distance(float rel_alt, float mu) {
    float to_boundary = mu > 0.0 ? g_layer_top - rel_alt : g_layer_bottom - rel_alt;
    float exit = abs(mu) > 1e-6 ? to_boundary / mu : u.light.x;
    return clamp(exit, 1.0, u.light.x);
}

vec2 light_optical_depth(vec3 p, float rel_alt) {
    vec3 sun = u.sun.xyz;
    float rh_point = u.geometry.x + rel_alt;
    float mu = dot(csk_local_up(p, u.geometry.x), sun);
    float t0 = 0.0;
    float t1 = 0.0;
    if (mu < 0.0 && csk_sphere_crossings(mu, rh_point, u.geometry.w - rel_alt, t0, t1) && t0 > 0.0)
        return vec2(0.0, CSK_PLANET_SHADOW_DEPTH);
    uint steps = u.counts.z;
    // Each step u.light.w times longer than the one before (frame_setup.cpp's
    // light_step_growth: the real-time presets' few samples closer to the point; 1: uniform),
    // the steps summing to the light distance; each sample at its step's middle.
    float growth = u.light.w;
    float distance = light_march_distance(rel_alt, mu);
    float step_length = growth > 1.0 ? distance * (growth - 1.0) / (pow(growth, float(steps)) - 1.0)
                                     : distance / float(steps);
    float step_start = 0.0;
    float optical_depth = 0.0;
    uint fetches_before = g_fetches;
    if (has_flag(CSK_FLAG_BATCHED_FETCH)) {
        bool inside = true;
        for (uint first = 0u; first < steps && inside; first += CSK_LIGHT_BATCH) {
            count_rounds(1u);
            float h[CSK_LIGHT_BATCH];
            vec4 weather[CSK_LIGHT_BATCH];
            vec4 base[CSK_LIGHT_BATCH];
            vec4 detail[CSK_LIGHT_BATCH];
            float ds[CSK_LIGHT_BATCH];
            [[unroll]] for (uint k = 0u; k < CSK_LIGHT_BATCH; ++k) {
                ds[k] = step_length;
                vec3 q = p + sun * (step_start + 0.5 * step_length);
                step_start += step_length;
                step_length *= growth;
                float q_alt = csk_relative_altitude(q, u.geometry.x);
                h[k] = height_fraction(q_alt);
                weather[k] = vec4(0.0);
                base[k] = vec4(0.0);
                detail[k] = vec4(0.0);
                if (first + k < steps) { // the same for every ray: no divergence
                    weather[k] = weather_at(weather_uv(q));
                    base[k] = sample_3d(base_noise, base_uvw(q, q_alt));
                    if (has_flag(CSK_FLAG_LIGHT_DETAIL)) detail[k] = sample_3d(detail_noise, detail_uvw(q, q_alt));
                    count_fetches(weather_reads() + reads_3d() + (has_flag(CSK_FLAG_LIGHT_DETAIL) ? reads_3d() : 0u));
                }
            }
            [[unroll]] for (uint k = 0u; k < CSK_LIGHT_BATCH; ++k) {
                inside = inside && first + k < steps && h[k] > 0.0 && h[k] < 1.0;
                if (!inside) break;
                if (counting()) g_light_samples += 1u;
                float density = base_density_from(weather[k], base[k], h[k]);
                if (has_flag(CSK_FLAG_LIGHT_DETAIL) && density > 0.0)
                    density = csk_detailed_density(density, detail[k], h[k], u.light.y);
                optical_depth += density * ds[k];
            }
        }
    } else {
        for (uint i = 0u; i < steps; ++i) {
            float ds = step_length;
            vec3 q = p + sun * (step_start + 0.5 * ds);
            step_start += ds;
            step_length *= growth;
            float q_alt = csk_relative_altitude(q, u.geometry.x);
            float h = height_fraction(q_alt);
            if (h <= 0.0 || h >= 1.0) break;
            if (counting()) g_light_samples += 1u;
            float density = base_density_at(q, q_alt, h);
            if (has_flag(CSK_FLAG_LIGHT_DETAIL) && density > 0.0) density = detailed_density_at(q, q_alt, h, density);
            optical_depth += density * ds;
        }
    }
    float others = 0.0;
    if (has_flag(CSK_FLAG_SEVERAL_LAYERS)) // compiled out for one layer
        others = has_flag(CSK_FLAG_LAYER_MAP) ? mapped_other_layers(p, rel_alt) : marched_other_layers(p);
    // The thin high layer: a uniform branch.
    if (u.cirrus.y > 0.0) {
        if (has_flag(CSK_FLAG_LONG_SHORT)) {
            others += g_stretch_cirrus; // the stretch's (see g_stretch_cirrus)
        } else {
            others += cirrus_optical_depth_toward(p, sun);
            count_fetches(reads_3d());
            count_rounds(1u);
        }
    }
    if (counting()) g_light_fetches += g_fetches - fetches_before;
    return vec2(u.medium.y * optical_depth, others);
}

// The octaves of a sample whose optical depth toward the sun is tau (x its own layer's, y what
// lies beyond: light_optical_depth), with the column incidence (csk_sun_octaves_column; on
// unless CLOUDSKY_COLUMN_INCIDENCE=off): the column straight up is the sample's own, from its
// cheap density, coverage and type at height fraction h (csk_profile_column: no texture read),
// its own layer's cloud only, as the reference's is.
vec2 sun_octaves_at(vec2 tau, float cos_sun, float base_density, float coverage, float type, float h) {
    if (!has_flag(CSK_FLAG_COLUMN_INCIDENCE)) return csk_sun_octaves(tau.x + tau.y, cos_sun, u.medium.w, u.octaves);
    float column = u.medium.y * (g_layer_top - g_layer_bottom) *
                   csk_profile_column(base_density, coverage, type, h, u.light.y);
    return csk_sun_octaves_column(tau.x, tau.y, column, cos_sun, u.medium.w, u.octaves,
                                  csk_incidence_exponent(coverage));
}

// How much longer than a horizontal ray's the steps of a ray of vertical direction component
// dir_y are in layer k: `step_angle_scale` (u.march.w) for a layer at least
// CSK_ANGLE_SCALE_THICKNESS thick, none (1) in one CSK_ANGLE_SCALE_RAMP thinner or more, in
// between in proportion. A vertical ray crosses a layer in few steps, which the presets' scales
// were chosen for with their 2.5 km layer; in a thinner deck (its height gradient spans the
// deck) they leave a steep ray too few samples. 0.5.6, the three decks of METAR FEW012 SCT025
// BKN080 (360, 1250 and 1850 m), `high` on an H200 at 1280x720 against `reference`
// (cumulus_ground / overcast_stratus / flight_through_layer / sunset_above / paper_view_20 /
// cruise): 1.04 / 2.30 / 0.98 / 0.81 / 0.85 / 0.95% with the scale in proportion to the
// thickness (0.5.4-0.5.5), 0.94 / 1.29 / 0.82 / 0.76 / 0.76 / 0.83% with none, for 1-14%
// more time at 2560x1440 (docs/benchmarks.md). Earlier (2026-12-25, an H100): the full scale in
// every deck 1.18 / 3.52 / 0.87 / 1.52% (cumulus_ground, overcast_stratus, sunset_above, cruise).
const float CSK_ANGLE_SCALE_THICKNESS = 2500.0;
const float CSK_ANGLE_SCALE_RAMP = 500.0;
float layer_step_scale(uint k, float dir_y) {
    float thickness = u.layers[k].y - u.layers[k].x;
    float share = clamp((thickness - (CSK_ANGLE_SCALE_THICKNESS - CSK_ANGLE_SCALE_RAMP)) / CSK_ANGLE_SCALE_RAMP, 0.0, 1.0);
    float angle_scale = 1.0 + (u.march.w - 1.0) * share;
    return mix(1.0, angle_scale, abs(dir_y));
}

// Marches [t_start, t_stop] of the ray, accumulating into radiance and transmittance.
// Long steps cross empty space on the cheap density; the first long step that finds
// density is taken again with short steps, and `empty_samples_to_long` consecutive empty
// short samples return to long steps. In the far field (beyond 1 / u.speed.x) the long
// steps are longer in proportion to their distance (short steps keep their length).
// `depth_sum` accumulates each step's distance weighted by the opacity it adds.
// A part of a ray (`part_of_ray`, the sparse march's parts) does not know the transmittance x
// in front of it, on which the octaves' build-up depends: `radiance` gets the light of build-up
// b0 and `later` the sun's scattered light (per unit of sun colour) of b1 and b2, the
// coefficients of x and x^2 (csk_octave_buildup_terms), for the temporal pass to complete.
void march_segment(vec3 dir, float t_start, float t_stop, float step_scale, float jitter,
                   float cos_sun, bool part_of_ray, inout vec3 radiance, inout vec2 later,
                   inout float transmittance, inout uint steps, inout float depth_sum) {
    bool long_short = has_flag(CSK_FLAG_LONG_SHORT);
    bool short_mode = !long_short;
    float short_step = u.march.x * step_scale;
    float long_step = u.march.y * step_scale;
    uint empty = 0u;
    float t = t_start;
    // The first step is shortened by the jitter, so samples move but the whole segment is
    // still covered.
    float first_fraction = jitter;
    while (t < t_stop) {
        if (steps >= u.counts.x || transmittance < u.march.z) return;
        steps += 1u;
        if (counting()) g_steps += 1u;
        float far = short_mode ? 1.0 : max(1.0, t * u.speed.x);
        float dt = min((short_mode ? short_step : long_step) * far * first_fraction, t_stop - t);
        vec3 p = dir * (t + 0.5 * dt);
        float rel_alt = csk_relative_altitude(p, u.geometry.x);
        float h = height_fraction(rel_alt);
        float density;
        float coverage; // the weather's, for the octaves' build-up
        float type;     // and for the column incidence's profile
        vec4 detail = vec4(0.0);
        if (has_flag(CSK_FLAG_BATCHED_FETCH)) {
            // All of this sample's reads at once (see light_optical_depth).
            vec4 weather = weather_at(weather_uv(p));
            vec4 base = sample_3d(base_noise, base_uvw(p, rel_alt));
            if (short_mode) detail = sample_3d(detail_noise, detail_uvw(p, rel_alt));
            count_fetches(weather_reads() + reads_3d() + (short_mode ? reads_3d() : 0u));
            count_rounds(1u);
            density = base_density_from(weather, base, h);
            coverage = layer_coverage(weather);
            type = layer_type(weather);
        } else {
            density = base_density_at(p, rel_alt, h, coverage, type);
        }
        if (!short_mode) {
            if (density > 0.0) {
                short_mode = true; // step back: redo this stretch with short steps
                empty = 0u;
                continue;
            }
            t += dt;
            first_fraction = 1.0;
            continue;
        }
        float base_density = density;
        if (density > 0.0 || !has_flag(CSK_FLAG_CHEAP_FIRST))
            density = has_flag(CSK_FLAG_BATCHED_FETCH) ? csk_detailed_density(density, detail, h, u.light.y)
                                                       : detailed_density_at(p, rel_alt, h, density);
        if (density > 0.0) {
            float extinction = u.medium.y * density;
            vec2 tau = light_optical_depth(p, rel_alt);
            vec3 ambient = csk_ambient_radiance(density, h, u.ambient_top, u.ambient_bottom, u.medium.z);
            float before = transmittance;
            if (!part_of_ray) {
                float buildup = csk_octave_buildup(transmittance, transmittance * exp(-extinction * dt), coverage);
                vec2 octaves = sun_octaves_at(tau, cos_sun, base_density, coverage, type, h);
                float sun_scattering = octaves.x + octaves.y * buildup;
                vec3 source = csk_source_radiance(sun_scattering, u.sun_color.xyz, ambient);
                csk_integrate_step(radiance, transmittance, extinction, source, dt, has_flag(CSK_FLAG_ANALYTIC));
            } else {
                float step_transmittance = exp(-extinction * dt);
                vec2 octaves = sun_octaves_at(tau, cos_sun, base_density, coverage, type, h);
                vec3 buildup = csk_octave_buildup_terms(before, before * step_transmittance, coverage);
                vec3 source = csk_source_radiance(octaves.x + octaves.y * buildup.x, u.sun_color.xyz, ambient);
                // The light a unit source adds over the step (csk_integrate_step's weights).
                float weight = has_flag(CSK_FLAG_ANALYTIC) ? before * (1.0 - step_transmittance)
                                                           : before * step_transmittance * extinction * dt;
                radiance += weight * source;
                later += (weight * octaves.y) * buildup.yz;
                transmittance = before * step_transmittance;
            }
            depth_sum += (before - transmittance) * (t + 0.5 * dt);
            empty = 0u;
        } else if (long_short) {
            empty += 1u;
            if (empty >= u.counts.y) short_mode = false;
        }
        t += dt;
        first_fraction = 1.0;
    }
}

// ---- The thin high layer (csk_cirrus_*): one read where the ray crosses its altitude ----

// The distance at which the ray meets the thin high layer in front of the camera and before
// t_end, or -1 (none, or no such layer).
float cirrus_crossing(vec3 dir, float t_end) {
    if (u.cirrus.y <= 0.0) return -1.0;
    float near = 0.0;
    float far = 0.0;
    if (!csk_sphere_crossings(dir.y, u.geometry.x, u.cirrus.x, near, far)) return -1.0;
    float t = near > 0.0 ? near : far; // from below the sheet the far crossing, from above the near one
    return t > 0.0 && t < t_end ? t : -1.0;
}

// Composites the sheet at distance t over what the ray has gathered in front of it.
void cross_cirrus(vec3 dir, float t, float cos_sun, inout vec3 radiance, inout float transmittance,
                  inout float depth_sum) {
    vec3 p = dir * t;
    vec4 noise = sample_3d(base_noise, csk_cirrus_uvw(p.x, p.z, u.base_noise.xyz, u.base_noise.w));
    count_fetches(reads_3d());
    count_rounds(1u);
    float opacity = csk_cirrus_opacity(noise, u.cirrus.y);
    if (opacity <= 0.0) return;
    vec3 source = csk_cirrus_source(cos_sun, u.sun_color.xyz, u.ambient_top, u.ambient_bottom, u.medium.z);
    radiance += transmittance * opacity * source;
    depth_sum += transmittance * opacity * t;
    transmittance *= 1.0 - opacity;
}

// ---- The sparse march's parts: CSK_MARCH_PARTS invocations per ray, each marching a part ----

const uint CSK_MARCH_PARTS = ((CSK_SPEC_FLAGS & CSK_FLAG_MARCH_PARTS_MASK) >> CSK_FLAG_MARCH_PARTS_SHIFT) + 1u;

// Where the march's first steps start to grow: the far field's start with long steps; never
// with short steps only (march_segment).
float growth_start() {
    return has_flag(CSK_FLAG_LONG_SHORT) ? 1.0 / u.speed.x : 1e30;
}
// The first steps from the camera to distance t: `step` metres each up to growth_start(),
// longer in proportion to the distance beyond it.
float steps_to(float t, float step) {
    float far = growth_start();
    return t <= far ? t / step : (far / step) * (1.0 + log(t / far));
}
// The inverse: the distance after n steps.
float distance_after(float n, float step) {
    float far = growth_start();
    return n <= far / step ? n * step : far * exp(n * step / far - 1.0);
}

// The distance `n` long steps into the layer interval `seg`. Before the far field the march's
// steps lie on a regular grid (the first one `jitter` of a step long): the cut lands on it,
// so the parts together take the same steps as one invocation would.
float cut_at(vec2 seg, float n, float step, float jitter) {
    float t = distance_after(steps_to(seg.x, step) + n, step);
    if (t < growth_start()) t = seg.x + (jitter + max(round((t - seg.x) / step - jitter), 0.0)) * step;
    return clamp(t, seg.x, seg.y);
}

// A path is cut only where each part gets at least this many first steps: short paths
// (steep rays) cost little whole, and their parts would each restart the long/short logic.
const float CSK_PART_STEPS = 16.0;

// Part `part` of `parts` of the ray's path through the layer (the interval seg0, then seg1
// when `intervals` is 2), cut where the long steps from the path's start reach equal shares
// of the whole, into as many parts as give each CSK_PART_STEPS (the others are empty): the
// intervals clipped to the part (empty where x >= y), and each one's first step as a
// fraction of a step (the jitter where the part starts an interval, else 1).
void march_part(uint part, uint parts, int intervals, float step, float jitter, inout vec2 seg0, inout vec2 seg1,
                out vec2 first_fraction) {
    float n0 = steps_to(seg0.y, step) - steps_to(seg0.x, step);
    float n1 = intervals > 1 ? steps_to(seg1.y, step) - steps_to(seg1.x, step) : 0.0;
    float total = n0 + n1;
    parts = clamp(uint(total / CSK_PART_STEPS), 1u, parts);
    if (part >= parts) { // no share of this ray
        seg0 = vec2(seg0.y);
        seg1 = vec2(seg1.y);
        first_fraction = vec2(1.0);
        return;
    }
    // The same expression for a cut in both parts that meet there: the same float.
    float lo = total * float(part) / float(parts);
    float hi = total * float(part + 1u) / float(parts);
    bool first = part == 0u, last = part + 1u == parts;
    vec2 a = seg0, b = seg1;
    a.x = first ? seg0.x : lo >= n0 ? seg0.y : cut_at(seg0, lo, step, jitter);
    a.y = last || hi >= n0 ? seg0.y : cut_at(seg0, hi, step, jitter);
    b.x = lo <= n0 ? seg1.x : cut_at(seg1, lo - n0, step, jitter);
    b.y = last ? seg1.y : hi <= n0 ? seg1.x : cut_at(seg1, hi - n0, step, jitter);
    first_fraction = vec2(first ? jitter : 1.0, lo <= n0 ? jitter : 1.0);
    seg0 = a;
    seg1 = b;
}

// This invocation's cost (CSK_DEBUG_OUTPUT_MARCH_COST): steps, read rounds, fetches, 1.
vec4 march_cost() {
    return vec4(float(g_steps), float(g_rounds), float(g_fetches), 1.0);
}

// Without a temporal pattern the cost goes straight to the cloud image, at the invocation's
// place in dispatch order.
void store_march_cost() {
    uvec3 groups = gl_NumWorkGroups;
    uint group = gl_WorkGroupID.x + groups.x * (gl_WorkGroupID.y + groups.y * gl_WorkGroupID.z);
    uint index = group * (CSK_IMAGE_GROUP * CSK_IMAGE_GROUP) + gl_LocalInvocationIndex;
    if (index < u.extent.x * u.extent.y) imageStore(out_cloud, ivec2(index % u.extent.x, index / u.extent.x), march_cost());
}

// One pixel (with CSK_FLAG_TEMPORAL_MARCH: one march-image texel) at `target`.
void shade(uvec2 target) {
    uvec2 pixel = target;
    vec2 position = vec2(pixel) + 0.5; // where on the image the ray goes through
    if (has_flag(CSK_FLAG_TEMPORAL_MARCH)) {
        if (target.x >= u.extent.z || target.y >= u.extent.w) return;
        pixel = min(target * u.pattern.x + u.pattern.yz, u.extent.xy - 1u);
        // A resolution pattern marches the block's centre instead of one of its pixels.
        position = u.pattern.w != 0u ? (vec2(target) + 0.5) * float(u.pattern.x) : vec2(pixel) + 0.5;
    } else if (pixel.x >= u.extent.x || pixel.y >= u.extent.y) {
        return;
    }

    vec2 ndc = position / vec2(u.extent.xy) * 2.0 - 1.0;
    vec4 on_ray = u.world_from_clip * vec4(ndc, 0.5, 1.0);
    vec3 dir = normalize(on_ray.xyz / on_ray.w);
    vec3 sun = u.sun.xyz;

    float t_ground = csk_ground_distance(dir.y, u.geometry.x, u.geometry.w);
    float t_end = t_ground >= 0.0 ? min(t_ground, u.medium.x) : u.medium.x;
    // The host's geometry ends the ray (the pixel under the ray's position: a resolution
    // pattern's block centre reads the pixel there).
    ivec2 depth_pixel = min(ivec2(position), ivec2(u.extent.xy) - 1);
    float t_scene = csk_scene_distance(depth_pixel, ndc);
    bool geometry = t_scene < CSK_NO_SCENE;
    if (geometry) t_end = min(t_end, t_scene);

    vec3 radiance = vec3(0.0);
    vec2 later = vec2(0.0); // a part's light that waits for the transmittance in front (march_segment)
    float transmittance = 1.0;
    float depth_sum = 0.0;
    float layer_middle = -1.0; // where the ray crosses the layer, for rays that find no cloud
    if (has_flag(CSK_FLAG_CLOUDS)) {
        // Every layer's stretches of the ray (up to two each), nearest first.
        // The thin high layer is a stretch of no length, "layer" CSK_MAX_LAYERS.
        vec3 stretches[2 * CSK_MAX_LAYERS + 1]; // (from, to, layer)
        uint count = 0u;
        for (uint k = 0u; k < u.layer_count.x; ++k) {
            vec2 s0 = vec2(0.0);
            vec2 s1 = vec2(0.0);
            int n = csk_layer_segments(dir.y, u.geometry.x, u.layers[k].x, u.layers[k].y, t_end, s0, s1);
            if (n > 0) stretches[count++] = vec3(s0, float(k));
            if (n > 1) stretches[count++] = vec3(s1, float(k));
        }
        float t_cirrus = cirrus_crossing(dir, t_end);
        if (t_cirrus >= 0.0) stretches[count++] = vec3(t_cirrus, t_cirrus, float(CSK_MAX_LAYERS));
        for (uint i = 1u; i < count; ++i) // insertion sort of a handful
            for (uint j = i; j > 0u && stretches[j].x < stretches[j - 1u].x; --j) {
                vec3 swap = stretches[j];
                stretches[j] = stretches[j - 1u];
                stretches[j - 1u] = swap;
            }
        int segments = int(count);
        vec2 seg0 = count > 0u ? stretches[0].xy : vec2(0.0);
        vec2 seg1 = count > 1u ? stretches[1].xy : vec2(0.0);
        if (segments > 0) {
            layer_middle = 0.5 * (seg0.x + seg0.y);
            float step_scale = layer_step_scale(0u, dir.y);
            float jitter = 1.0;
            if (has_flag(CSK_FLAG_TEMPORAL_MARCH)) {
                // One offset per workgroup, moving each frame along a low-discrepancy sequence:
                // neighbouring rays sample alike (cache reuse), the history averages over frames.
                vec2 group = vec2(gl_WorkGroupID.xy);
                jitter = max(fract(u.temporal.w + 0.7548776662 * group.x + 0.5698402910 * group.y), 0.02);
            } else if (has_flag(CSK_FLAG_JITTER)) {
                jitter = max(float(csk_pcg3d(uvec3(pixel, u.counts.w)).x) * (1.0 / 4294967296.0), 0.02);
            }
            // The sparse march may share the ray among CSK_MARCH_PARTS invocations
            // (gl_GlobalInvocationID.z the part), each from transmittance 1; the temporal pass
            // composites them in order.
            vec2 first_fraction = vec2(jitter);
            const uint parts = has_flag(CSK_FLAG_TEMPORAL_MARCH) ? CSK_MARCH_PARTS : 1u;
            if (parts > 1u) {
                float grid = (has_flag(CSK_FLAG_LONG_SHORT) ? u.march.y : u.march.x) * step_scale;
                march_part(gl_GlobalInvocationID.z, parts, segments, grid, jitter, seg0, seg1, first_fraction);
            }
            float cos_sun = dot(dir, sun);
            uint steps = 0u;
            bool part_of_ray = parts > 1u;
            if (part_of_ray) {
                // One layer only (the context marches whole rays with several): its one or two
                // stretches, cut into parts.
                select_layer(0u);
                march_segment(dir, seg0.x, seg0.y, step_scale, first_fraction.x, cos_sun, part_of_ray, radiance,
                              later, transmittance, steps, depth_sum);
                if (segments > 1)
                    march_segment(dir, seg1.x, seg1.y, step_scale, first_fraction.y, cos_sun, part_of_ray, radiance,
                                  later, transmittance, steps, depth_sum);
            } else {
                for (uint i = 0u; i < count; ++i) {
                    uint layer = uint(stretches[i].z);
                    if (layer == CSK_MAX_LAYERS) {
                        cross_cirrus(dir, stretches[i].x, cos_sun, radiance, transmittance, depth_sum);
                        continue;
                    }
                    select_layer(layer);
                    step_scale = layer_step_scale(layer, dir.y);
                    if (u.cirrus.y > 0.0 && has_flag(CSK_FLAG_LONG_SHORT)) {
                        g_stretch_cirrus = cirrus_optical_depth_toward(dir * (0.5 * (stretches[i].x + stretches[i].y)), sun);
                        count_fetches(reads_3d());
                        count_rounds(1u);
                    }
                    march_segment(dir, stretches[i].x, stretches[i].y, step_scale, jitter, cos_sun, false, radiance,
                                  later, transmittance, steps, depth_sum);
                }
            }
            // The first part has nothing in front of it: its light is complete (x = 1).
            if (part_of_ray && gl_GlobalInvocationID.z == 0u) {
                radiance += u.sun_color.xyz * (later.x + later.y);
                later = vec2(0.0);
            }
        }
    } else {
        // No volumetric layer: the sky pipeline, every pixel every frame (no temporal pattern),
        // draws the thin high layer alone, one read where the ray crosses it.
        float t_cirrus = cirrus_crossing(dir, t_end);
        if (t_cirrus >= 0.0) cross_cirrus(dir, t_cirrus, dot(dir, sun), radiance, transmittance, depth_sum);
    }

    // The clouds fade into the haze at their representative distance (the opacity-weighted
    // mean of where they were met).
    vec2 screen_uv = position / vec2(u.extent.xy);
    float opacity = 1.0 - transmittance;
    if (opacity > 0.0) {
        vec4 aerial = aerial_at(screen_uv, depth_sum / opacity);
        radiance = csk_apply_aerial(radiance, opacity, aerial, u.sun.w);
        later *= aerial.w;
    }

    if (has_flag(CSK_FLAG_TEMPORAL_MARCH)) {
        float depth = opacity > 1e-4 ? depth_sum / opacity : layer_middle;
        // With the cost diagnostic the sample's place holds the march's cost (temporal.comp
        // lays it out in dispatch order).
        // Part z of the ray goes to column x + z (march width): temporal.comp's composite_sample.
        // The parts after the first keep the light that waits for the transmittance in front
        // where the first keeps the scene's distance.
        uint part = gl_GlobalInvocationID.z;
        ivec2 texel = ivec2(target.x + part * u.extent.z, target.y);
        imageStore(out_color, texel, has_flag(CSK_FLAG_MARCH_COST) ? march_cost() : vec4(radiance, opacity));
        vec2 distances = vec2(depth, t_scene) * (1.0 / CSK_MARCH_DISTANCE_UNIT);
        imageStore(out_cloud, texel, part == 0u ? vec4(distances, 0.0, 0.0) : vec4(distances.x, later, 0.0));
        return;
    }
    if (geometry && u.scene.z > 0.5) {
        // Over the host's scene. No cloud in front and no aerial perspective: its colour stays
        // exactly as it was.
        if (transmittance < 1.0 || u.atmosphere.z > 0.5) {
            vec4 scene = imageLoad(out_color, ivec2(pixel));
            vec3 hazed = csk_apply_aerial(scene.rgb, 1.0, aerial_at(screen_uv, t_scene), u.sun.w);
            imageStore(out_color, ivec2(pixel), vec4(hazed * transmittance + radiance, scene.a));
        }
    } else if (geometry) {
        imageStore(out_color, ivec2(pixel), vec4(radiance, 1.0)); // the host composites frame->cloud
    } else {
        vec3 background = sky_background(dir, sun, t_ground, screen_uv);
        imageStore(out_color, ivec2(pixel), vec4(background * transmittance + radiance, 1.0));
    }
    if (has_flag(CSK_FLAG_FETCH_COUNTS)) {
        imageStore(out_cloud, ivec2(pixel), vec4(float(g_fetches), float(g_light_fetches), float(g_steps),
                                                 float(g_light_samples)));
    } else if (has_flag(CSK_FLAG_CLOUD_DISTANCE)) {
        imageStore(out_cloud, ivec2(pixel), vec4(opacity > 0.0 ? depth_sum / opacity : 0.0, opacity, 0.0, 1.0));
    } else if (has_flag(CSK_FLAG_CLOUD_OUTPUT)) {
        imageStore(out_cloud, ivec2(pixel), vec4(radiance, 1.0 - transmittance));
    }
}

void main() {
    // One pixel (or march texel) an invocation. The sky alone is too little work for one: with
    // a sky tile (CSK_FLAG_SKY_TILE_*) the workgroup shades n x n tiles of 8x8 pixels, each
    // invocation the same pixel of every tile (neighbouring invocations, neighbouring pixels).
    const uint n = has_flag(CSK_FLAG_CLOUDS) ? 1u
                 : has_flag(CSK_FLAG_SKY_TILE_4) ? 4u
                 : has_flag(CSK_FLAG_SKY_TILE_2) ? 2u : 1u;
    uvec2 first = gl_WorkGroupID.xy * (n * CSK_IMAGE_GROUP) + gl_LocalInvocationID.xy;
    [[unroll]] for (uint i = 0u; i < n * n; ++i) shade(first + CSK_IMAGE_GROUP * uvec2(i % n, i / n));
    if (has_flag(CSK_FLAG_MARCH_COST) && !has_flag(CSK_FLAG_TEMPORAL_MARCH)) store_march_cost();
}
