// Binding indices, specialization flags and uniform layouts shared by the GLSL passes
// and the C++ library, compiled as both, so the CPU and GPU sides cannot drift.
// Every uniform member is a vec4, uvec4 or mat4 so std140 and C++ layouts agree.
#ifndef CSK_SHADER_INTERFACE_H
#define CSK_SHADER_INTERFACE_H

#ifdef __cplusplus
#include <glm/glm.hpp>
#include <cstdint>
namespace csk {
#define CSK_CONST constexpr uint32_t
#else
#define CSK_CONST const uint
#endif

// Workgroup sizes.
CSK_CONST CSK_NOISE_GROUP = 4;  // 4x4x4 for the 3D noise volumes
CSK_CONST CSK_IMAGE_GROUP = 8;  // 8x8 for 2D images

// Noise / weather generation: set 0.
CSK_CONST CSK_BINDING_GEN_TARGET = 0; // storage image written

// Cloud pass: set 0.
CSK_CONST CSK_BINDING_FRAME_UNIFORMS = 0; // uniform buffer, dynamic offset per frame slot
CSK_CONST CSK_BINDING_BASE_NOISE = 1;     // sampler3D, 128^3 RGBA8
CSK_CONST CSK_BINDING_DETAIL_NOISE = 2;   // sampler3D, 32^3 RGBA8
CSK_CONST CSK_BINDING_WEATHER = 3;        // sampler2DArray (a map per layer), RGBA8: R coverage, B type
CSK_CONST CSK_BINDING_OUT_COLOR = 4;      // storage image: final linear HDR
CSK_CONST CSK_BINDING_OUT_CLOUD = 5;      // storage image: premultiplied cloud, A opacity
CSK_CONST CSK_BINDING_SCENE_DEPTH = 6;    // sampler2D: the host's depth (a stand-in without a scene)
CSK_CONST CSK_BINDING_WEATHER_TARGET = 7; // sampler2D, RGBA8: a running weather transition's target

// Temporal pass: set 0. Binding 0 is the frame parameters, 4 and 5 the host's images, as
// in the cloud pass.
CSK_CONST CSK_BINDING_MARCH_COLOR = 1;  // sampler2D: this frame's samples, premultiplied + opacity
CSK_CONST CSK_BINDING_MARCH_DEPTH = 2;  // sampler2D: their representative distance (m) in R
CSK_CONST CSK_BINDING_HISTORY_IN = 3;   // sampler2D: last frame's result, linear filtering
CSK_CONST CSK_BINDING_HISTORY_OUT = 6;  // storage image rgba16f: this frame's result
CSK_CONST CSK_BINDING_SAMPLES_IN = 7;   // sampler2D rgba8: R = own samples in each history pixel / 255
CSK_CONST CSK_BINDING_SAMPLES_OUT = 8;  // storage image rgba8: the same, this frame
CSK_CONST CSK_BINDING_TEMPORAL_SCENE_DEPTH = 9; // sampler2D: the host's depth, as in the cloud pass

// The sky's tables, read by the cloud and temporal passes (linear filtering, clamped), in
// GENERAL layout: the transmittance LUT (shared), the view's sky-view LUT and aerial-
// perspective volume (csk_atmosphere.glsl).
CSK_CONST CSK_BINDING_SKY_TRANSMITTANCE = 10;
CSK_CONST CSK_BINDING_SKY_VIEW = 11;
CSK_CONST CSK_BINDING_SKY_AERIAL = 12;
// The view's cloud shadow map (sampler2DArray, GENERAL; a stand-in without one), read by the
// cloud and temporal passes for the ground's sunlight (FrameUniforms shadow_from_camera).
CSK_CONST CSK_BINDING_CLOUD_SHADOW = 13;
// The view's layer shadow map (sampler2DArray, GENERAL; the cloud shadow stand-in without one),
// read by the cloud pass for the other layers' optical depth toward the sun (FrameUniforms
// layer_shadow_u / _v; 0.5.2).
CSK_CONST CSK_BINDING_LAYER_SHADOW = 14;
// The aerial volume's share from the sun's light scattered once (sampler3D, rgb; 0.5.2), which
// the cloud shadow map takes away where clouds shadow the air: the light shafts.
CSK_CONST CSK_BINDING_SKY_AERIAL_SUN = 15;
// The view's light-shaft volume (sampler3D, R: the sunlit fraction of the air from the camera
// to each slice of the aerial volume's depths; 0.5.2), made each frame from the cloud shadow map.
CSK_CONST CSK_BINDING_SKY_SHAFTS = 16;

// The cloud shadow pass (shaders/cloud_shadow.comp): set 0 holds the frame parameters and the
// noise and weather bindings as in the cloud pass, and the map it writes (storage
// image2DArray rgba16f); a push-constant block (ShadowPush) says which cascade.
CSK_CONST CSK_BINDING_SHADOW_MAP = 4;
// The light-shaft pass (light_shafts.comp, 0.5.2) in the same layout: the frame parameters,
// the map read (CSK_BINDING_CLOUD_SHADOW) and the volume written: storage image3D rgba16f,
// columns^2 x CSK_AERIAL_SIZE, CSK_SHAFT_COLUMNS columns on GPUs, CSK_SHAFT_COLUMNS_CPU on CPU
// implementations (lavapipe: 64 columns took 90-150 ms a frame, more than a small view's clouds).
CSK_CONST CSK_BINDING_SHAFT_VOLUME = 8;
CSK_CONST CSK_SHAFT_COLUMNS = 64;
CSK_CONST CSK_SHAFT_COLUMNS_CPU = 16;
CSK_CONST CSK_MAX_SHADOW_CASCADES = 4;
// Volumetric cloud layers a frame marches at most (csk_settings: the first, layer2..layer4).
CSK_CONST CSK_MAX_LAYERS = 4;

// The atmosphere pass (shaders/atmosphere_*.comp): set 0, storage images rgba16f, and a
// push-constant block (AtmospherePush).
CSK_CONST CSK_BINDING_ATMO_TRANSMITTANCE = 0;
CSK_CONST CSK_BINDING_ATMO_MULTISCATTERING = 1;
CSK_CONST CSK_BINDING_ATMO_SKY_VIEW = 2;
CSK_CONST CSK_BINDING_ATMO_AERIAL = 3; // 3D
CSK_CONST CSK_BINDING_ATMO_AERIAL_SUN = 4; // 3D: the aerial volume's single-scattered sun (0.5.2)
CSK_CONST CSK_TRANSMITTANCE_WIDTH = 256;
CSK_CONST CSK_TRANSMITTANCE_HEIGHT = 64;
CSK_CONST CSK_MULTISCATTERING_SIZE = 32;
CSK_CONST CSK_SKY_VIEW_WIDTH = 192;
CSK_CONST CSK_SKY_VIEW_HEIGHT = 108;
CSK_CONST CSK_AERIAL_SIZE = 32;
// Steps of each table's marches (the CPU reference takes the same).
CSK_CONST CSK_TRANSMITTANCE_STEPS = 100;
CSK_CONST CSK_MULTISCATTERING_STEPS = 20;
CSK_CONST CSK_SKY_VIEW_STEPS = 30;
CSK_CONST CSK_AERIAL_STEPS_PER_SLICE = 4;

// Bits of the cloud pass's specialization constant 0 (CSK_SPEC_FLAGS).
CSK_CONST CSK_FLAG_CLOUDS = 1u;            // 0: sky only (nothing to march)
CSK_CONST CSK_FLAG_LONG_SHORT = 2u;        // adaptive long/short steps
CSK_CONST CSK_FLAG_CHEAP_FIRST = 4u;       // detail noise only where the base density > 0
CSK_CONST CSK_FLAG_LIGHT_DETAIL = 8u;      // light march uses the detailed density
CSK_CONST CSK_FLAG_JITTER = 16u;           // random start offset per pixel
CSK_CONST CSK_FLAG_ANALYTIC = 32u;         // energy-conserving step integration
CSK_CONST CSK_FLAG_CLOUD_OUTPUT = 64u;     // write the cloud image
CSK_CONST CSK_FLAG_FETCH_COUNTS = 128u;    // the cloud image receives fetch counts (diagnostic)
CSK_CONST CSK_FLAG_EXACT_FILTER = 256u;    // trilinear filtering in the shader, float weights
CSK_CONST CSK_FLAG_TEMPORAL_MARCH = 512u;  // march one pixel per pattern block into the march images
CSK_CONST CSK_FLAG_BATCHED_FETCH = 1024u;  // issue a sample's texture reads together (GPUs; same result)
CSK_CONST CSK_FLAG_SCENE = 2048u;          // the host's depth bounds the rays; composite over its colour
CSK_CONST CSK_FLAG_SKY_TILE_2 = 4096u;     // without clouds an invocation shades 2x2 pixels
CSK_CONST CSK_FLAG_SKY_TILE_4 = 8192u;     // ... or 4x4 (neither: one pixel; Context::sky_tile)
CSK_CONST CSK_FLAG_MARCH_COST = 16384u;    // the march's cost per invocation (CSK_DEBUG_OUTPUT_MARCH_COST)
CSK_CONST CSK_FLAG_CLOUD_DISTANCE = 32768u; // the cloud image receives distance and opacity (diagnostic)
CSK_CONST CSK_FLAG_LIGHT_BATCH_8 = 65536u;  // a batched light march reads 8 samples at once (else 4)
CSK_CONST CSK_FLAG_STAGED_SAMPLES = 131072u; // temporal pass: a workgroup's samples in shared memory (GPUs)
// Bits 18-19: the sparse march's parts per ray minus one (csk_settings.march_segments; a 4x4
// pattern only), in both passes. A constant, not a frame parameter: CPU implementations run
// both sides of a branch on a buffer value, and every sample read would composite four parts.
CSK_CONST CSK_FLAG_MARCH_PARTS_SHIFT = 18u;
CSK_CONST CSK_FLAG_MARCH_PARTS_MASK = 3u << 18u;
// More than one volumetric layer (0.5.1): the light march crosses the other layers. A
// constant, so that a single layer's pipeline holds none of that code (lavapipe's results
// changed with the mere presence of its loops, and a GPU pays registers for it).
CSK_CONST CSK_FLAG_SEVERAL_LAYERS = 1u << 20u;
// The cloud shadow pass writes a layer shadow map (each volumetric layer's optical depth on
// lines perpendicular to a plane normal to the sun, one layer a channel) instead of the
// cloud shadow map: cloud_shadow.comp's pipelines only (0.5.2).
CSK_CONST CSK_FLAG_LAYER_DEPTHS = 1u << 21u;
// The cloud pass reads the decks above a point from the layer shadow map (with
// CSK_FLAG_SEVERAL_LAYERS; 0.5.2): a pipeline of its own, without the code that marches them
// (which, merely present, made the whole march 20-30% slower on an H200).
CSK_CONST CSK_FLAG_LAYER_MAP = 1u << 22u;
// The column incidence (0.5.4's lighting; CLOUDSKY_COLUMN_INCIDENCE=off turns it off): the octaves
// beyond the first from the optical depth straight up too (csk_sun_octaves_column).
CSK_CONST CSK_FLAG_COLUMN_INCIDENCE = 1u << 23u;

// Noise volume sizes (texels per side) and the default weather map size (the context may
// choose another: csk_vk_weather_map_create_info; the CPU reference renders this one).
CSK_CONST CSK_BASE_NOISE_SIZE = 128;
CSK_CONST CSK_DETAIL_NOISE_SIZE = 32;
CSK_CONST CSK_WEATHER_SIZE = 512;

#ifdef __cplusplus
namespace gpu {
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;

struct GenPushConstants {
    uvec4 size_seed; // x, y, z size, seed
};

// The atmosphere pass's per-view constants.
struct AtmospherePush {
    // xyz: unit vector toward the sun (camera-local, y up); w: the camera's radius on the
    // sky's sphere (csk_atmo_camera_radius).
    vec4 sun_radius;
    // x: the aerial-perspective volume's range (m); yzw: unused.
    vec4 aerial;
    // The view's (ndc.x, ndc.y, 0.5, 1) -> a point on the view ray, camera-relative.
    mat4 world_from_clip;
};
static_assert(sizeof(AtmospherePush) == 96, "AtmospherePush must fit the guaranteed 128 push-constant bytes");

// One cascade of the cloud shadow map (cloud_shadow.comp): each texel (i, j) is the line
// through plane.xyz + (((i, j) + 0.5) / n - 0.5) * plane.w along x and z, parallel to sun.xyz.
//
// With CSK_FLAG_LAYER_DEPTHS (a layer shadow map, 0.5.2) the plane is perpendicular to the sun
// instead: texel (i, j) is the line through plane.xyz + (((i, j) + 0.5) / n - 0.5) * plane.w
// along axis_u.xyz and axis_v.xyz, parallel to sun.xyz, from axis_u.w metres behind the plane
// (or from its point nearest the planet's centre, if that is nearer) toward the sun.
struct ShadowPush {
    vec4 plane;   // xyz: the cascade's centre on its plane, camera-relative; w: its side (m)
    vec4 sun;     // xyz: unit vector toward the sun (elevation at least CSK_SHADOW_MIN_SUN_Y); w: steps
    vec4 axis_u;  // layer shadow map: xyz the plane's u axis (unit, normal to sun); w: the reach behind it (m)
    vec4 axis_v;  // layer shadow map: xyz the plane's v axis; w unused
    uvec4 cascade; // x: the layer written; y: texels per side n; zw: unused
};
static_assert(sizeof(ShadowPush) == 80, "ShadowPush must fit the guaranteed 128 push-constant bytes");

struct FrameUniforms {
#elif defined(CSK_FRAME_PARAMS_IN_STORAGE_BUFFER)
// CPU Vulkan implementations constant-fold uniform-buffer values that steer branches into
// a new shader variant (lavapipe's "inlined uniforms"), i.e. a recompile every frame; a
// storage buffer avoids that. GPUs keep the faster uniform buffer (docs/architecture.md).
layout(std430, set = 0, binding = CSK_BINDING_FRAME_UNIFORMS) readonly buffer FrameUniforms {
#else
layout(std140, set = 0, binding = CSK_BINDING_FRAME_UNIFORMS) uniform FrameUniforms {
#endif
    // Maps (ndc.x, ndc.y, 0.5, 1) to a point on the view ray, camera-relative world space.
    mat4 world_from_clip;
    // x: planet radius + camera altitude (m); y: the lowest layer bottom - camera altitude;
    // z: the highest layer top - camera altitude (the layers' envelope; `layers` has each);
    // w: ground (altitude 0) - camera altitude.
    vec4 geometry;
    // xyz: unit vector toward the sun; w: sun radiance.
    vec4 sun;
    // x: max march distance (m); y: absorption (1/m); z: ambient radiance; w: phase g.
    vec4 medium;
    // xyz: base noise offset (m) added to (x, altitude - camera altitude, z);
    // w: base noise frequency (1 / tile size in m).
    vec4 base_noise;
    // Same for the detail noise.
    vec4 detail_noise;
    // xy: weather offset (m) added to (x, z); z: 1 / world period (m); w: coverage multiplier.
    vec4 weather;
    // x: short step (m); y: long step (m); z: min transmittance; w: step angle scale.
    vec4 march;
    // x: light march distance (m); y: erosion; z: the blend of a running weather
    // transition toward its target map (0: the weather map alone); w: how much longer each
    // light step is than the one before (1: uniform; frame_setup.cpp's light_step_growth).
    vec4 light;
    // x: max steps; y: empty samples before long steps; z: light steps; w: jitter seed.
    uvec4 counts;
    // xy: output size in pixels; zw: march image size (temporal pattern: one per block).
    uvec4 extent;
    // Temporal: maps a point relative to the current camera (moved back by the wind since
    // the last frame) to the last frame's clip space.
    mat4 prev_clip_from_world;
    // x: least weight of a new sample; y: 1 when the history is valid; z: clip box width in
    // standard deviations; w: this frame's march jitter base, 0..1.
    vec4 temporal;
    // x: pattern block size k (1, 2, 4); yz: this frame's marched pixel within each block;
    // w: 1 for the resolution patterns (the ray through each block's centre, every frame).
    uvec4 pattern;
    // The host's depth (CSK_FLAG_SCENE): x: the depth of "no geometry" (the far plane: 1, or
    // 0 with reversed Z); y: +1 when depth grows with distance, -1 when it falls (reversed);
    // z: 1 when the colour image holds the host's scene (composite over it), 0: black.
    vec4 scene;
    // Multiple-scattering octaves (csk_sun_scattering): x attenuation a, y extinction b,
    // z eccentricity c, w the number of octaves (1: single scattering).
    vec4 octaves;
    // The ambient light (csk_ambient_radiance): rgb at the layer's top, w 1 for the ambient
    // model sky (0: the paper's, L_ambient = medium.z); and rgb at its base.
    vec4 ambient_top;
    vec4 ambient_bottom;
    // The sky: x the camera's radius on the sky's sphere; y the aerial-perspective range (m);
    // z 1 when aerial perspective is applied; w the sky's irradiance of the ground / pi.
    // sun_color: the sun's radiance at the cloud layer (through the atmosphere), rgb;
    // sun_ground: at the ground (0 below the horizon); w the horizon's angle above the nadir
    // (csk_horizon_from_nadir of atmosphere.x, where the sky-view LUT's rows split).
    vec4 atmosphere;
    vec4 sun_color;
    vec4 sun_ground;
    // The speed settings (0.4): x the far field's inverse distance (1/m: a long step at distance
    // t is max(1, t x) times its length, csk_settings.far_step_distance_m); yzw unused.
    vec4 speed;
    // The view's cloud shadow map (CSK_BINDING_CLOUD_SHADOW), for the sun on the ground: per
    // cascade, camera-relative point -> (u, v, distance along the sun line, 1) as
    // csk_vk_cloud_shadow.shadow_from_camera; shadow x: the cascades (0: no map, no shadow),
    // y: the margin in texture coordinates; z: 1 when the map shadows the air too (the light
    // shafts, 0.5.2: CLOUDSKY_LIGHT_SHAFTS); w unused.
    mat4 shadow_from_camera[CSK_MAX_SHADOW_CASCADES];
    vec4 shadow;
    // The volumetric layers (0.5), layer_count.x of them (0 with no cloud): per layer x its
    // bottom - camera altitude, y its top - camera altitude, z its coverage multiplier, w its
    // cloud type (< 0: the weather map's); layer_weather xy its weather offset (m, added to
    // (x, z) like `weather.xy`, which is the first layer's), z the array layer of the weather
    // images it reads (0.5.1: a map of its own, or 0).
    vec4 layers[CSK_MAX_LAYERS];
    vec4 layer_weather[CSK_MAX_LAYERS];
    uvec4 layer_count;
    // The thin high layer (0.5): x its altitude - camera altitude, y its coverage (0: none);
    // zw unused (its pattern uses base_noise's offset and frequency).
    vec4 cirrus;
    // The view's layer shadow map (CSK_BINDING_LAYER_SHADOW, 0.5.2), for a deck's shadow on the
    // decks below: per cascade, a camera-relative point p's texture coordinates are
    // (dot(layer_shadow_u[c].xyz, p) + layer_shadow_u[c].w, dot(layer_shadow_v[c].xyz, p) +
    // layer_shadow_v[c].w); channel k of its texel is layer k's optical depth on the point's
    // line toward the sun. layer_shadow x: the cascades (0: no map, the march samples the other
    // layers), y: the margin in texture coordinates; zw unused.
    vec4 layer_shadow_u[CSK_MAX_SHADOW_CASCADES];
    vec4 layer_shadow_v[CSK_MAX_SHADOW_CASCADES];
    vec4 layer_shadow;
#ifdef __cplusplus
};
static_assert(sizeof(FrameUniforms) == 6 * 64 + 40 * 16, "FrameUniforms must stay std140-compatible");
} // namespace gpu
} // namespace csk
#else
} u;
#endif

#endif // CSK_SHADER_INTERFACE_H
