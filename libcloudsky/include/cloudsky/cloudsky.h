/*
 * cloudsky: real-time volumetric clouds and sky for Vulkan engines.
 *
 * This header is plain C99 and does not include vulkan.h; the Vulkan-specific
 * parts (context creation, image descriptions, command recording) are in
 * cloudsky_vulkan.h.
 *
 * Conventions used throughout
 * - Every exported name starts with csk_ / CSK_.
 * - Every call returns a csk_result: CSK_SUCCESS (0), a positive status, or a
 *   negative error; each function's comment lists the codes it can return. On an
 *   error nothing changed and nothing was recorded. Errors are also reported, with a
 *   stable message ID, through the log callback given at context creation (calls
 *   without a context cannot log; their comment says so).
 * - Structs start with `type` (a csk_structure_type, or 0 for the struct's own
 *   type) and `next` (a chain of extension structs, each starting with the same two
 *   fields: csk_chain_header). The rule is the same everywhere: a chained struct whose
 *   type this library version does not define as an extension of the struct it hangs
 *   from is refused with CSK_ERROR_INVALID_ARGUMENT (CSK_LOG_ID_UNKNOWN_STRUCTURE).
 *   The extension structs this version defines are named where they chain (csk_frame.next,
 *   csk_vk_context_create_info.next, csk_view_create_info.next, and
 *   csk_reference_options.next in cloudsky_reference.h); every other `next` must be NULL.
 * - Versions: the host passes CSK_HEADER_VERSION at context creation. Before 1.0,
 *   struct layouts may change between minor versions, so the library accepts only
 *   headers of its own major.minor; from 1.0 on, headers of the same major and a
 *   minor no newer than the library's. Anything else: CSK_ERROR_INCOMPATIBLE_VERSION.
 * - Units: metres, seconds, radians, unless a field's name says otherwise
 *   (`_deg` for degrees, `_m` for metres, `_mps` for metres per second, `_ms`).
 * - World axes: Y is up. Yaw and azimuths are measured in the horizontal plane from
 *   -Z toward +X.
 * - Threads. Free functions without a context (csk_get_version,
 *   csk_result_to_string, csk_settings_*, csk_preset_*, csk_param_*) are thread-safe.
 *   Calls on one context may come from any threads, concurrently, with one rule:
 *   calls that name the same view (csk_vk_cmd_render with frame->view, csk_view_resize,
 *   csk_view_destroy) must not overlap each other. So each view can be recorded by
 *   its own thread in parallel with the others (they share a lock only for a few
 *   microseconds per frame), while any thread reads timings (csk_view_get_timings,
 *   csk_view_get_frame_timings), memory usage or settings, or changes settings.
 *   csk_context_destroy must not overlap any other call on the context. The log
 *   callback may be called from several threads at once.
 */
#ifndef CLOUDSKY_H
#define CLOUDSKY_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- export macro -------------------------------------------------------- */
#if defined(CSK_SHARED_LIBRARY)
#if defined(_WIN32)
#if defined(CSK_BUILDING_LIBRARY)
#define CSK_API __declspec(dllexport)
#else
#define CSK_API __declspec(dllimport)
#endif
#else
#define CSK_API __attribute__((visibility("default")))
#endif
#else
#define CSK_API
#endif

/* ---- versions ------------------------------------------------------------ */
/* Packed like VK_MAKE_API_VERSION without the variant: major 7 bits, minor 10, patch 12. */
#define CSK_MAKE_VERSION(major, minor, patch)                                                      \
    ((((uint32_t)(major)) << 22U) | (((uint32_t)(minor)) << 12U) | ((uint32_t)(patch)))
#define CSK_VERSION_MAJOR(version) (((uint32_t)(version) >> 22U) & 0x7FU)
#define CSK_VERSION_MINOR(version) (((uint32_t)(version) >> 12U) & 0x3FFU)
#define CSK_VERSION_PATCH(version) ((uint32_t)(version)&0xFFFU)

/* 0.2.1 extends 0.2.0 (nothing renamed or removed): csk_vk_scene (the host's depth, chained
 * to csk_frame), CSK_TEMPORAL_PATTERN_HALF_RESOLUTION / _QUARTER_RESOLUTION,
 * CSK_LOG_ID_ENVIRONMENT_OVERRIDE. A 0.2.0 library refuses a chained csk_vk_scene
 * (CSK_LOG_ID_UNKNOWN_STRUCTURE) and the new patterns (CSK_LOG_ID_UNKNOWN_ENUM_VALUE).
 * 0.2.2 extends 0.2.1: the weather API (csk_update_weather, csk_get_weather_state,
 * csk_set_weather_drift; csk_vk_cmd_update_weather and csk_vk_weather_map_create_info in
 * cloudsky_vulkan.h; csk_reference_weather in cloudsky_reference.h), the METAR helper (cloudsky_metar.h), their log IDs and the
 * "weather_update" timing. No struct of 0.2.1 changed.
 * 0.3.0 appends the lighting fields to csk_settings (scattering_octaves ... ground_albedo,
 * csk_ambient_model) and adds csk_reference_sample_density; nothing is renamed or removed,
 * but csk_settings grew, so 0.2 hosts must be rebuilt (the library refuses their headers).
 * 0.4.0 appends the speed fields to csk_settings (far_step_distance_m, march_segments) and
 * the diagnostics CSK_DEBUG_OUTPUT_MARCH_COST and _CLOUD_DISTANCE; nothing is renamed or
 * removed, but csk_settings grew, so 0.3 hosts must be rebuilt.
 * 0.4.1 extends 0.4.0 (no struct changed): see the change list in docs/architecture.md's
 * Versions section. In short: csk_view_timings_create_info and CSK_NOT_AVAILABLE (timings of
 * the last frames_kept frames, no ERROR log for a frame no longer held), deterministic frames
 * (CSK_FRAME_RESET_HISTORY required after a drop), CSK_FRAME_AFTER_PREPARE, same-slot frames
 * in one command buffer refused, unknown frame flags refused, CSK_SETTINGS_INIT and
 * CSK_PRESET_VALUE, log IDs 41-46, csk_vk_memory_request's allocator fields (appended),
 * temporal images made at view creation and resize, the weather staging by the first
 * update, host geometry honoured to 16,000 km.
 * 0.4.2 extends 0.4.1 (no struct changed): the cloud shadow map (csk_vk_cloud_shadow_create_info
 * chained to csk_view_create_info, csk_vk_view_get_cloud_shadow, cloudsky_shadow.glsl, the
 * "cloud_shadow" timing, CSK_LOG_ID_NO_CLOUD_SHADOW), csk_reference_sun_transmittance.
 * 0.5.0 appends the further cloud layers to csk_settings (layer2_bottom_m ... layer4_type,
 * CSK_MAX_CLOUD_LAYERS) and the thin high layer (cirrus_coverage, cirrus_altitude_m), and has
 * csk_metar_apply fill the layers from reports of several decks;
 * nothing is renamed or removed, but csk_settings grew, so 0.4 hosts must be rebuilt.
 * 0.5.1 extends 0.5.0 (no struct changed): weather maps of their own for the layers
 * (csk_vk_layer_weather_create_info chained to csk_vk_context_create_info, csk_weather_layer
 * chained to a weather update, csk_reference_layer_weather, CSK_LOG_ID_WEATHER_NO_LAYER_MAP), and
 * a deck above, and the thin high layer, shadow what lies below them.
 * 0.5.2 extends 0.5.1 (no struct changed): with several layers the real-time presets read the
 * decks above a point from a layer shadow map that each view makes (its time is part of the
 * "cloud_shadow" timing; CLOUDSKY_LAYER_SHADOW_MAP), and a view's cloud shadow map shadows
 * the aerial perspective too (light shafts; CLOUDSKY_LIGHT_SHAFTS; cloudsky_vulkan.h).
 * 0.5.3 extends 0.5.2 (no struct changed): csk_reference_lighting (cloudsky_reference.h), which
 * has the CPU reference draw the sun's or the ambient lighting term alone and try lighting
 * models, CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING; CLOUDSKY_COLUMN_INCIDENCE=on in the
 * environment (read when a context is created; off by default) has the cloud pass try the
 * first of them, the column incidence (docs/lighting.md).
 * 0.5.4 extends 0.5.3 (no struct changed): the column incidence is the presets' lighting, in
 * the cloud pass and the reference alike (CLOUDSKY_COLUMN_INCIDENCE=off and
 * CSK_REFERENCE_COLUMN_INCIDENCE_OFF draw 0.5.3's octaves): an overcast deck seen from above
 * under a low sun is no longer 2-3x too bright (docs/lighting.md); the light march ends where
 * its ray leaves the layer, and with at most 8 samples (the real-time presets) its steps grow
 * 1.3x each, so that the presets keep their error against `reference`. Images change; no call
 * does.
 * 0.5.5 extends 0.5.4 (no struct changed): the column incidence's exponent follows the weather
 * coverage, p c^3 (a broken deck takes the sun through its gaps and its cells' sides too, not
 * through a flat top alone): the truth set's broken stratocumulus deck 0.74-0.85 of its truth
 * in 0.5.4, 0.95-1.06 now (docs/lighting.md). Images change; no call does.
 * 0.5.6 extends 0.5.5 (no struct changed): a layer under 2 km thick does not lengthen its steep
 * rays' steps (step_angle_scale below; 2-2.5 km in proportion): three thin decks' error against
 * `reference` falls to about the single layer's (docs/benchmarks.md). Images change for layers
 * under 2.5 km thick; no call changes. On a CPU device (lavapipe) a march that could pass the
 * implementation's loop cap (the `reference` preset) is batched, so that its long rays are no
 * longer cut short (docs/validation.md). */
#define CSK_HEADER_VERSION_MAJOR 0
#define CSK_HEADER_VERSION_MINOR 5
#define CSK_HEADER_VERSION_PATCH 6
/* The version of the headers the host compiled against; pass it at context creation. */
#define CSK_HEADER_VERSION                                                                          \
    CSK_MAKE_VERSION(CSK_HEADER_VERSION_MAJOR, CSK_HEADER_VERSION_MINOR, CSK_HEADER_VERSION_PATCH)

/* The version of the library that is linked (CSK_MAKE_VERSION packing). Never fails. */
CSK_API uint32_t csk_get_version(void);

/* ---- results ------------------------------------------------------------- */
typedef enum csk_result {
    CSK_SUCCESS = 0,
    /* Not an error: the data asked for is not available yet (e.g. GPU timings of a
     * frame the GPU has not finished). */
    CSK_NOT_READY = 1,
    /* Not an error (0.4.1): the data asked for will never be available (e.g. GPU timings of
     * a frame older than those the view keeps, or of a frame that was dropped). */
    CSK_NOT_AVAILABLE = 2,
    /* A pointer that must not be NULL was NULL, or a struct's type tag is wrong. */
    CSK_ERROR_INVALID_ARGUMENT = -1,
    /* A numeric field is NaN, infinite or outside its documented range. */
    CSK_ERROR_OUT_OF_RANGE = -2,
    /* An image format the library cannot write or read for this purpose. */
    CSK_ERROR_UNSUPPORTED_FORMAT = -3,
    /* Image dimensions disagree with the view, or are zero or too large. */
    CSK_ERROR_SIZE_MISMATCH = -4,
    /* The host's Vulkan device lacks a feature or limit the library needs. */
    CSK_ERROR_UNSUPPORTED_DEVICE = -5,
    /* The host compiled against headers of another major version. */
    CSK_ERROR_INCOMPATIBLE_VERSION = -6,
    /* A call out of order (e.g. a frame index that does not increase). */
    CSK_ERROR_INVALID_STATE = -7,
    /* CSK_ERROR_OUT_OF_HOST_MEMORY: CPU memory (the host's csk_allocator, or malloc) ran out.
     * CSK_ERROR_OUT_OF_DEVICE_MEMORY: GPU memory (vkAllocateMemory or the host's
     * csk_vk_memory_callbacks) ran out. */
    CSK_ERROR_OUT_OF_HOST_MEMORY = -8,
    CSK_ERROR_OUT_OF_DEVICE_MEMORY = -9,
    /* A Vulkan call failed for another reason; the log message names it. */
    CSK_ERROR_VULKAN = -10,
    CSK_RESULT_MAX_ENUM = 0x7FFFFFFF
} csk_result;

/* A static, human-readable name of a result ("CSK_ERROR_OUT_OF_RANGE"). Never NULL. */
CSK_API const char* csk_result_to_string(csk_result result);

/* ---- struct type tags ---------------------------------------------------- */
typedef enum csk_structure_type {
    CSK_STRUCTURE_TYPE_DEFAULT = 0, /* accepted in place of the struct's own type */
    CSK_STRUCTURE_TYPE_SETTINGS = 1,
    CSK_STRUCTURE_TYPE_VIEW_CREATE_INFO = 2,
    CSK_STRUCTURE_TYPE_FRAME = 3,
    CSK_STRUCTURE_TYPE_TIMINGS = 4,
    CSK_STRUCTURE_TYPE_MEMORY_USAGE = 5,
    CSK_STRUCTURE_TYPE_WEATHER_UPDATE = 6,
    CSK_STRUCTURE_TYPE_WEATHER_STATE = 7,
    CSK_STRUCTURE_TYPE_REFERENCE_WEATHER = 8, /* csk_reference_weather (cloudsky_reference.h) */
    /* csk_view_timings_create_info, chained to csk_view_create_info.next (0.4.1) */
    CSK_STRUCTURE_TYPE_VIEW_TIMINGS_CREATE_INFO = 9,
    /* csk_weather_layer, chained to csk_weather_update.next or csk_vk_weather_image_update.next (0.5.1) */
    CSK_STRUCTURE_TYPE_WEATHER_LAYER = 10,
    /* csk_reference_layer_weather, chained to csk_reference_weather.next (0.5.1) */
    CSK_STRUCTURE_TYPE_REFERENCE_LAYER_WEATHER = 11,
    /* csk_reference_lighting (cloudsky_reference.h, 0.5.3) */
    CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING = 12,
    CSK_STRUCTURE_TYPE_VK_CONTEXT_CREATE_INFO = 100,
    CSK_STRUCTURE_TYPE_VK_IMAGE = 101,
    CSK_STRUCTURE_TYPE_VK_SCENE = 102, /* csk_vk_scene, chained to csk_frame.next */
    /* csk_vk_weather_map_create_info, chained to csk_vk_context_create_info.next */
    CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO = 103,
    CSK_STRUCTURE_TYPE_VK_WEATHER_IMAGE_UPDATE = 104,
    /* csk_vk_cloud_shadow_create_info, chained to csk_view_create_info.next (0.4.2) */
    CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW_CREATE_INFO = 105,
    CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW = 106, /* csk_vk_cloud_shadow (0.4.2) */
    /* csk_vk_layer_weather_create_info, chained to csk_vk_context_create_info.next (0.5.1) */
    CSK_STRUCTURE_TYPE_VK_LAYER_WEATHER_CREATE_INFO = 107,
    CSK_STRUCTURE_TYPE_MAX_ENUM = 0x7FFFFFFF
} csk_structure_type;

/* The first two fields of every struct: how `next` chains are read. */
typedef struct csk_chain_header {
    csk_structure_type type;
    const void* next;
} csk_chain_header;

/* ---- logging ------------------------------------------------------------- */
typedef enum csk_log_level {
    CSK_LOG_LEVEL_ERROR = 1,
    CSK_LOG_LEVEL_WARNING = 2,
    CSK_LOG_LEVEL_INFO = 3,
    CSK_LOG_LEVEL_MAX_ENUM = 0x7FFFFFFF
} csk_log_level;

/* Stable message IDs: tests and hosts match on these, never on message text.
 * New IDs are appended; existing values never change. */
typedef enum csk_log_id {
    CSK_LOG_ID_NONE = 0,
    CSK_LOG_ID_NULL_POINTER = 1,           /* a required pointer or handle is NULL */
    CSK_LOG_ID_WRONG_STRUCTURE_TYPE = 2,   /* a struct's type tag is not the expected one */
    CSK_LOG_ID_INCOMPATIBLE_VERSION = 3,   /* header major version differs from the library */
    CSK_LOG_ID_SETTING_NOT_FINITE = 4,     /* a settings field is NaN or infinite */
    CSK_LOG_ID_SETTING_OUT_OF_RANGE = 5,   /* a settings field is outside its range */
    CSK_LOG_ID_SETTING_INCONSISTENT = 6,   /* fields disagree (e.g. layer top below bottom) */
    CSK_LOG_ID_UNKNOWN_ENUM_VALUE = 7,     /* an enum field holds an undefined value */
    CSK_LOG_ID_FRAME_NOT_FINITE = 8,       /* camera, matrices, sun or time hold NaN/inf */
    CSK_LOG_ID_FRAME_DEGENERATE = 9,       /* zero-length sun vector, singular projection */
    CSK_LOG_ID_FRAME_INDEX_NOT_INCREASING = 10,
    CSK_LOG_ID_IMAGE_SIZE_MISMATCH = 11,   /* an image's size differs from the view's */
    CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT = 12,
    CSK_LOG_ID_IMAGE_MISSING_USAGE = 13,   /* an image lacks a usage flag the library needs */
    CSK_LOG_ID_IMAGE_BAD_LAYOUT = 14,      /* a layout the library cannot take or leave */
    CSK_LOG_ID_VIEW_SIZE_OUT_OF_RANGE = 15,
    CSK_LOG_ID_VIEW_OF_OTHER_CONTEXT = 16, /* a view used with a context it was not made from */
    CSK_LOG_ID_DEVICE_MISSING_FEATURE = 17,
    CSK_LOG_ID_VULKAN_CALL_FAILED = 18,
    CSK_LOG_ID_OUT_OF_HOST_MEMORY = 19,
    CSK_LOG_ID_OUT_OF_DEVICE_MEMORY = 20,
    CSK_LOG_ID_FUNCTION_NOT_LOADED = 21,   /* a Vulkan entry point could not be loaded */
    CSK_LOG_ID_UNKNOWN_PARAMETER = 22,     /* unused: csk_param_* have no context and never log */
    CSK_LOG_ID_CONTEXT_CREATED = 23,       /* info: device name, memory */
    CSK_LOG_ID_UNKNOWN_STRUCTURE = 24,     /* a `next` chain holds a struct type not defined for it */
    /* An image's layout needs a usage flag the image was not declared with: */
    CSK_LOG_ID_LAYOUT_NEEDS_SAMPLED_USAGE = 25,          /* SHADER_READ_ONLY / READ_ONLY_OPTIMAL */
    CSK_LOG_ID_LAYOUT_NEEDS_COLOR_ATTACHMENT_USAGE = 26, /* COLOR_ATTACHMENT / ATTACHMENT_OPTIMAL */
    CSK_LOG_ID_LAYOUT_NEEDS_TRANSFER_SRC_USAGE = 27,     /* TRANSFER_SRC_OPTIMAL */
    CSK_LOG_ID_LAYOUT_NEEDS_TRANSFER_DST_USAGE = 28,     /* TRANSFER_DST_OPTIMAL */
    CSK_LOG_ID_LAYOUT_NEEDS_SYNCHRONIZATION2 = 29, /* READ_ONLY/ATTACHMENT_OPTIMAL below Vulkan 1.3 */
    CSK_LOG_ID_IMAGE_ACCESS_NOT_IN_STAGE = 30, /* an access flag no stage of the stage mask performs */
    CSK_LOG_ID_IMAGE_STAGE_NOT_ON_QUEUE = 31,  /* a stage the context's queue family lacks */
    CSK_LOG_ID_HOST_MEMORY_CALLBACK = 32,      /* the host's device-memory callback broke its contract */
    CSK_LOG_ID_TIMINGS_NOT_HELD = 33,          /* unused since 0.4.1 (CSK_NOT_AVAILABLE is not logged) */
    CSK_LOG_ID_ENVIRONMENT_OVERRIDE = 34,      /* a CLOUDSKY_* diagnostic environment variable was
                                                * applied (info) or ignored (warning) */
    CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP = 35,  /* an update's region is empty or leaves the map */
    CSK_LOG_ID_WEATHER_DATA_TOO_SMALL = 36,     /* data_bytes or row pitch too small for the region */
    CSK_LOG_ID_WEATHER_TEXEL_OUT_OF_RANGE = 37, /* a float texel is NaN, infinite or outside 0..1 */
    CSK_LOG_ID_WEATHER_UPDATE_TOO_LARGE = 38,   /* more bytes than one frame's staging holds */
    CSK_LOG_ID_WEATHER_STAGING_FULL = 39,       /* the staging ring is full until the GPU catches up */
    CSK_LOG_ID_WEATHER_TRANSITION = 40,         /* a transition's duration is NaN, negative or too long */
    /* 0.4.1: a frame whose per-frame slot an unfinished frame of the view recorded into the
     * same command buffer still uses (two frames frames_in_flight apart in one command buffer) */
    CSK_LOG_ID_FRAME_SLOT_IN_USE = 41,
    CSK_LOG_ID_UNKNOWN_FLAGS = 42,        /* 0.4.1: a flags field holds a bit this version does not define */
    CSK_LOG_ID_NO_SUCH_QUEUE_FAMILY = 43, /* 0.4.1: queue_family_index names no family (was 17) */
    CSK_LOG_ID_SAME_IMAGE_TWICE = 44,     /* 0.4.1: frame->color and frame->cloud are one image (was 14) */
    /* 0.4.1, a warning: settings with some [look] fields set and sun_intensity and ambient 0
     * (a zeroed struct filled in part: no light; CSK_SETTINGS_INIT keeps the preset's) */
    CSK_LOG_ID_SETTINGS_LOOK_PARTIAL = 45,
    /* 0.4.1: CSK_FRAME_AFTER_PREPARE on a frame whose command buffer is not the last prepare's */
    CSK_LOG_ID_NOT_AFTER_PREPARE = 46,
    /* csk_vk_view_get_cloud_shadow on a view made without a csk_vk_cloud_shadow_create_info (0.4.2) */
    CSK_LOG_ID_NO_CLOUD_SHADOW = 47,
    /* 0.5.1: a weather update addresses a layer that has no map of its own, or a layer
     * outside 1..CSK_MAX_CLOUD_LAYERS */
    CSK_LOG_ID_WEATHER_NO_LAYER_MAP = 48,
    CSK_LOG_ID_MAX_ENUM = 0x7FFFFFFF
} csk_log_id;

/* Called synchronously from the calling thread. `message` is valid only during the call. */
typedef void (*csk_log_fn)(void* user_data, csk_log_level level, csk_log_id id,
                           const char* message);

/* Host memory for the library's own CPU-side objects. Both functions or neither.
 * `alignment` is a power of two no larger than 64. */
typedef struct csk_allocator {
    void* user_data;
    void* (*allocate)(void* user_data, size_t size, size_t alignment);
    void (*free)(void* user_data, void* pointer);
} csk_allocator;

/* ---- settings ------------------------------------------------------------ */
typedef enum csk_preset {
    CSK_PRESET_DEFAULT = 0, /* = CSK_PRESET_HIGH */
    CSK_PRESET_REFERENCE = 1, /* tiny steps, many light steps: the accuracy yardstick */
    CSK_PRESET_ULTRA = 2,
    CSK_PRESET_HIGH = 3,
    CSK_PRESET_MEDIUM = 4,
    CSK_PRESET_LOW = 5,
    CSK_PRESET_PAPER = 6, /* the configuration of Loboda et al. 2025 (docs/presets.md) */
    CSK_PRESET_COUNT_ = 7,
    CSK_PRESET_MAX_ENUM = 0x7FFFFFFF
} csk_preset;

/* Three-state switches: 0 takes the preset's choice. */
typedef enum csk_toggle {
    CSK_TOGGLE_DEFAULT = 0,
    CSK_TOGGLE_OFF = 1,
    CSK_TOGGLE_ON = 2,
    CSK_TOGGLE_MAX_ENUM = 0x7FFFFFFF
} csk_toggle;

/* How scattering is accumulated over one march step. */
typedef enum csk_integrator {
    CSK_INTEGRATOR_DEFAULT = 0,
    /* The paper's equations 3-4: rectangle rule with the end-of-step transmittance. */
    CSK_INTEGRATOR_PAPER = 1,
    /* Energy-conserving: scattering integrated analytically over the step. */
    CSK_INTEGRATOR_ANALYTIC = 2,
    CSK_INTEGRATOR_MAX_ENUM = 0x7FFFFFFF
} csk_integrator;

/* The ambient (sky and ground) light inside the clouds. */
typedef enum csk_ambient_model {
    CSK_AMBIENT_MODEL_DEFAULT = 0,
    /* The paper's equation 2: L_ambient (1 - e^-density), the same everywhere; grey. */
    CSK_AMBIENT_MODEL_PAPER = 1,
    /* Physically motivated: the irradiance of the sky the library draws (its colour and
     * brightness for this sun), strongest at the layer's top and falling toward its base,
     * where the light reflected by the ground (ground_albedo) comes in from below; `ambient`
     * scales it (1 = the sky as drawn). docs/lighting.md. */
    CSK_AMBIENT_MODEL_SKY = 2,
    CSK_AMBIENT_MODEL_MAX_ENUM = 0x7FFFFFFF
} csk_ambient_model;

/* Which pixels the march covers each frame, and whether a history carries the rest. */
typedef enum csk_temporal_pattern {
    CSK_TEMPORAL_PATTERN_DEFAULT = 0,
    /* Every pixel marched every frame, no history: each frame stands alone (reference, paper). */
    CSK_TEMPORAL_PATTERN_OFF = 1,
    /* One pixel of each 2x2 block per frame (1/4 of the rays), in an interleaved order; the
     * others are reprojected from the view's history, clamped to the new samples around them. */
    CSK_TEMPORAL_PATTERN_QUARTER = 2,
    /* One pixel of each 4x4 block per frame (1/16 of the rays), likewise. */
    CSK_TEMPORAL_PATTERN_SIXTEENTH = 3,
    /* Half resolution per axis: one ray through the centre of each 2x2 block every frame
     * (1/4 of the rays), upsampled bilinearly and averaged over frames in the history. Detail
     * finer than the blocks is lost, but every pixel is refreshed every frame: no pattern
     * cycle to wait for after a cut or in fast motion. */
    CSK_TEMPORAL_PATTERN_HALF_RESOLUTION = 4,
    /* Quarter resolution per axis: likewise per 4x4 block (1/16 of the rays). */
    CSK_TEMPORAL_PATTERN_QUARTER_RESOLUTION = 5,
    CSK_TEMPORAL_PATTERN_MAX_ENUM = 0x7FFFFFFF
} csk_temporal_pattern;

/* Diagnostic outputs written to frame->cloud instead of the cloud radiance. */
typedef enum csk_debug_output {
    CSK_DEBUG_OUTPUT_DEFAULT = 0, /* = NONE */
    CSK_DEBUG_OUTPUT_NONE = 1,
    /* Per pixel: R texture fetches in all, G of them in the light march, B march steps,
     * A light-march samples (float counts). A filtered sample counts 1; with
     * exact_filtering each texel read counts. For cost heat maps and fetch-rate figures. */
    CSK_DEBUG_OUTPUT_FETCH_COUNTS = 2,
    /* The cloud march's cost, per invocation in dispatch order, for cost models: frame->cloud's
     * texels in row-major order (texel i at (i % width, i / width)) hold the march dispatch's
     * invocations, workgroup after workgroup (in order of their linear index), each
     * workgroup's 64 invocations by local index (8x8 workgroups). Per invocation: R march
     * steps, G dependent texture-read rounds (the reads a step or a light-march batch issues
     * together count once: the chain a GPU waits through), B texture fetches (as
     * FETCH_COUNTS' R), A 1 (0 in texels past the last invocation). With a temporal pattern
     * it is the sparse march's dispatch and frame->color shows the sky and scene without
     * cloud; without one, every pixel's, and invocations past width x height texels (the idle
     * tail of a partial last row of workgroups) are not written. bench/ turns it into
     * warp-iterations, critical path and waves (docs/cost-model.md). */
    CSK_DEBUG_OUTPUT_MARCH_COST = 3,
    /* Per pixel: R the cloud's distance from the camera in metres (the mean of the distances
     * where its opacity was met, weighted by the opacity each added; 0 where there is no
     * cloud), G its opacity, B 0, A 1. Marches every pixel (no temporal pattern). For
     * figures by distance (the far field's error) and hosts' own depth effects. */
    CSK_DEBUG_OUTPUT_CLOUD_DISTANCE = 4,
    CSK_DEBUG_OUTPUT_MAX_ENUM = 0x7FFFFFFF
} csk_debug_output;

/*
 * Every parameter of the renderer. A zeroed struct with only `preset` set (even
 * `preset` may be 0) is a complete request for that preset: it renders exactly what
 * csk_settings_default(preset) renders. Three kinds of field:
 *  [0 = preset]  zero takes the preset's value (quality, world, absorption).
 *  [look]        physical quantities for which zero is a meaningful value (coverage 0
 *                means no cloud, ambient 0 no ambient light). They are taken as given,
 *                with two exceptions: when every [look] field is zero, they all take
 *                the preset's values (that is the zeroed struct); and a [look] field
 *                holding CSK_PRESET_VALUE takes the preset's value (0.4.1). To change a
 *                few fields of a preset, start from CSK_SETTINGS_INIT(preset) (every
 *                field the preset's) or from csk_settings_default() / csk_get_settings().
 *                A zeroed struct with only some [look] fields set gives the others 0 (no
 *                sun, no ambient: a black sky), which the context logs as a warning
 *                (CSK_LOG_ID_SETTINGS_LOOK_PARTIAL).
 *  [enum]        0 takes the preset's choice.
 * Ranges are inclusive; NaN and infinities are refused. csk_param_*() lists the
 * same fields with their names, units, ranges and defaults at run time.
 */
typedef struct csk_settings {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_SETTINGS or 0 */
    const void* next;        /* NULL */
    csk_preset preset;       /* [enum] which preset fills the defaults; 0 = CSK_PRESET_HIGH */

    /* --- the look [look] (absorption: [0 = preset]) -------------------- */
    float coverage;           /* multiplier on the weather map's coverage, 0..4; 0 = no cloud */
    float absorption;         /* [0 = preset] extinction per metre at density 1 (alpha), 0..1e4 1/m */
    float erosion;            /* strength of the detail noise's edge erosion, 0..1 */
    float ambient;            /* ambient light, 0..1e4: with CSK_AMBIENT_MODEL_PAPER the radiance
                               * L_ambient (relative units); with _SKY a multiplier on the sky's
                               * light (1 = as drawn) */
    float sun_intensity;      /* sun radiance L_sun, 0..1e5 (relative units) */
    float phase_g;            /* Henyey-Greenstein anisotropy, -0.999..0.999 */
    float layer_bottom_m;     /* cloud layer bottom altitude, 0..1e5 m */
    float wind_speed_mps;     /* noise scroll speed, 0..1000 m/s */
    float wind_direction_deg; /* direction the wind blows toward, from -Z toward +X, 0..360 */
    uint32_t seed;            /* noise and default weather seed, any value */

    /* --- world [0 = preset] -------------------------------------------- */
    float layer_top_m;         /* cloud layer top altitude, at least bottom + 1 m, ..1e5 m */
    float planet_radius_m;     /* 1e4..1e12 m; the largest values are effectively a flat slab */
    float world_period_m;      /* extent of the (periodic) weather map, 1e3..1e7 m */
    uint32_t base_noise_tiles;   /* base noise repeats per world period, 1..65536 */
    uint32_t detail_noise_tiles; /* detail noise repeats per world period, 1..1048576 */
    float light_distance_m;    /* length of the light (shadow) march toward the sun, 1..1e5 m */
    float max_distance_m;      /* clouds farther from the camera are not marched, 100..1e7 m */

    /* --- quality [0 = preset] ------------------------------------------ */
    csk_integrator integrator;
    float short_step_m;            /* step length inside clouds, 0.1..1e4 m */
    float long_step_m;             /* step length through empty space, 0.1..1e5 m */
    csk_toggle long_short_steps;   /* off: every step is a short step */
    uint32_t empty_samples_to_long; /* consecutive empty short samples before long steps, 1..1e6 */
    float step_angle_scale;        /* vertical rays step this many times longer, 1..64, in a layer
                                      at least 2.5 km thick; in one under 2 km not at all (a thin
                                      deck's cloud spans its depth), in between in proportion:
                                      1 + (scale - 1) x (thickness - 2 km) / 0.5 km (0.5.6) */
    csk_toggle cheap_sample_first; /* off: always evaluate the detailed density */
    float min_transmittance;       /* a ray stops below this transmittance, 1e-9..0.5 */
    uint32_t max_steps;            /* steps per ray at most, 1..1e6 */
    uint32_t light_steps;          /* samples of the light march, 1..1024 (0.5.4: over
                                    * light_distance_m or to where the light ray leaves the
                                    * layer if nearer; with at most 8 of them each step 1.3x the
                                    * one before, else uniform; the paper integrator's uniform) */
    csk_toggle light_detail;       /* on: the light march uses the detailed density */
    csk_toggle jitter;             /* on: per-pixel random start offset of the march */
    csk_toggle exact_filtering;    /* on: trilinear filtering in the shader at full float
                                    * precision (8 texel reads per 3D sample) instead of the
                                    * sampler's hardware filter, whose 8-bit weights bias
                                    * thin, distant cloud; for validation (docs/validation.md) */

    /* --- diagnostics [0 = preset] --------------------------------------- */
    csk_debug_output debug_output; /* what frame->cloud receives; default: the cloud image.
                                    * FETCH_COUNTS and CLOUD_DISTANCE march every pixel (no
                                    * temporal pattern); MARCH_COST keeps the pattern */

    /* --- temporal [0 = preset] ------------------------------------------ */
    csk_temporal_pattern temporal_pattern;
    /* Weight of a pixel's new sample against its history, 0.01..1: low converges further
     * for a still camera, high follows change faster (the neighbourhood clamp bounds ghosting
     * either way). The weight starts at 1 after a reset and falls to this floor. */
    float temporal_new_weight;

    /* --- lighting [0 = preset] (0.3) ------------------------------------ */
    /* Multiple scattering approximated by octaves (Wrenninge et al. 2013): octave i carries
     * octave_attenuation^i of the sun's scattered light, sees octave_extinction^i of the
     * optical depth toward the sun and scatters with anisotropy phase_g *
     * octave_eccentricity^i; the octaves after the first are weighted by how far they have
     * built up: the square of the cloud's opacity in front of the point, plus the weather's
     * coverage there to the fourth power times that opacity (none on the surface the viewer
     * sees). Since 0.5.4 they came into the point's layer through the nearer of its sunlit
     * side and its top (the column incidence): they see the smaller of the optical depths
     * toward the sun and straight up through the layer, times the share of the sun's flux a
     * deck's top receives per unit of area (about the sine of the sun's elevation inside a
     * wide deck), to the power c^3 for weather coverage c (since 0.5.5: broken cloud takes the
     * sun in through its gaps too; CLOUDSKY_COLUMN_INCIDENCE=off in the environment leaves the
     * incidence out, as 0.5.3 did).
     * 1 octave is single scattering alone (the paper's model). The presets' values (4 octaves,
     * 1.0, 0.15, 0.35) are fitted to a path tracer's multiple scattering (docs/lighting.md). */
    uint32_t scattering_octaves; /* 1..8 */
    float octave_attenuation;    /* 0.001..1 */
    float octave_extinction;     /* 0.001..1 */
    float octave_eccentricity;   /* 0.001..1 */
    csk_ambient_model ambient_model;
    float ground_albedo;         /* ground reflectance that lights the clouds' base (ambient SKY), 0.001..1 */
    /* on: distant clouds, the ground and the host's scene fade into the atmosphere's haze
     * (a per-view aerial-perspective volume of the sky, docs/lighting.md); off: seen as if
     * through vacuum, and the host's scene pixels without cloud in front stay exactly as given. */
    csk_toggle aerial_perspective;

    /* --- speed [0 = preset] (0.4) ----------------------------------------- */
    /* The far field: beyond this distance from the camera the march's long steps (through
     * empty space) grow in proportion to the distance, a long step at twice this distance
     * being twice as long, so that the cost of a grazing ray stops growing with its length
     * (about ln(length / distance) more long steps instead of length / long_step). Steps
     * inside cloud keep their length: stretching them, or thinning the light march, cost far
     * more accuracy than time (docs/cost-model.md). 100..1e7 m; at max_distance_m or beyond
     * it has no effect (reference, paper). */
    float far_step_distance_m;
    /* Invocations that share each ray of the sparse march (the 4x4 temporal patterns), 1..4:
     * the ray's path through the layer is cut into this many parts of equal long-step count,
     * marched in parallel from full transmittance and composited in order (L0 + T0 L1 + ...),
     * so that the longest rays stop setting the march's time. The parts' early stops do not
     * see each other (the far ones march behind opaque cloud), and each part may take
     * max_steps; with long_short_steps off and no far field the image is the one part's. 1:
     * one invocation per ray. CPU implementations (VK_PHYSICAL_DEVICE_TYPE_CPU), which run
     * invocations one after another and gain nothing from the parts, march whole rays. */
    uint32_t march_segments;

    /* --- more cloud layers [look] (0.5.0) ------------------------------------
     * Up to three volumetric layers besides the one above (layer_bottom_m .. layer_top_m,
     * `coverage`, the weather map's type), marched in the same pass: layer N (2..4) exists
     * when layerN_coverage > 0, between layerN_bottom_m and layerN_top_m (at least 1 m
     * apart), with coverage multiplier layerN_coverage (0..4) on the weather map's coverage
     * and cloud type layerN_type (0 stratus, 0.5 stratocumulus, 1 cumulus) in place of the
     * map's. Every layer reads the one weather map, each at its own offset (layer N shifted by
     * (0.31, 0.57) x (N - 1) world periods), so that decks do not repeat one another's cells;
     * since 0.5.1 a layer may have a map of its own (csk_vk_layer_weather_create_info,
     * csk_weather_layer: "the weather map" below).
     * Layers that exist must not overlap (CSK_LOG_ID_SETTING_INCONSISTENT); one of coverage 0
     * costs nothing. Since 0.5.1 a sample's light march crosses the other layers too, so a
     * deck above shadows the one below (each crossing sampled at the light march's step, at
     * most light_steps samples; the sky's light under a deck is not dimmed), and the cloud
     * shadow map shadows the ground through all of them. Since 0.5.2, with long_short_steps
     * on (every preset but `reference`) and on GPUs (not VK_PHYSICAL_DEVICE_TYPE_CPU), the
     * decks above a point are read from the view's layer shadow map instead: each layer's
     * optical depth toward the sun on lines parallel to it, in cascades of 10, 40 and 160 km
     * around the camera (256 texels a side, 16 samples a layer's crossing, one cascade made
     * every second frame, all of them again on the frame after a change of a setting the
     * clouds' density depends on, a weather update, CSK_FRAME_RESET_HISTORY or frames with one
     * layer); points beyond it (80 km across the sun's direction), or with the
     * sun below their horizon, get no shadow of the other layers (the `reference` preset and
     * CPU implementations march them as before). 1.5 MB of GPU memory a view (in
     * csk_memory_usage's gpu_view_bytes); its time is part of the "cloud_shadow" timing. The
     * environment variable CLOUDSKY_LAYER_SHADOW_MAP=on|off, read when a context is created,
     * forces it on or off on any device.
     * Zero everywhere (the default of every preset): the single layer. With more than one
     * layer the sparse march marches whole rays (march_segments counts as 1). */
    float layer2_bottom_m, layer2_top_m, layer2_coverage, layer2_type;
    float layer3_bottom_m, layer3_top_m, layer3_coverage, layer3_type;
    float layer4_bottom_m, layer4_top_m, layer4_coverage, layer4_type;
    /* A thin high layer (cirrus, cirrostratus) [look] (0.5.0): a lit sheet of fibrous ice
     * cloud at cirrus_altitude_m (0..30000 m; 0 = 9000 m), drawn where a view ray crosses that
     * altitude: its opacity from a streaked 2D pattern of the base noise, at most 0.5, over
     * cirrus_coverage of the sky (0..1; 0: none, and no cost), lit by the sun (forward-
     * scattering ice, Henyey-Greenstein g 0.7) and the ambient of the layers' top. One texture
     * read per pixel that crosses it (and, since 0.5.1, one per stretch of a ray through a
     * layer below it, one per sample with long_short_steps off: it shadows the decks below,
     * and the ground through the cloud shadow map). With
     * it the sparse march marches whole rays (march_segments counts as 1). */
    float cirrus_coverage;
    float cirrus_altitude_m;
} csk_settings;

/* The volumetric layers csk_settings can describe (the first and layer2..layer4). */
#define CSK_MAX_CLOUD_LAYERS 4u

/* In a [look] float field: "the preset's value" (0.4.1). Outside every field's range, so a
 * 0.4.0 library refuses it (CSK_ERROR_OUT_OF_RANGE) rather than misreading it. */
#define CSK_PRESET_VALUE (-3.0e38f)

/* An initialiser for csk_settings that leaves every field to `preset` (0.4.1): the [look]
 * fields CSK_PRESET_VALUE (the seed 0, every preset's), every other field 0. Set afterwards
 * only the fields to change; 0 then means 0 in a [look] field (no sun, no ambient):
 *     csk_settings s = CSK_SETTINGS_INIT(CSK_PRESET_LOW);
 *     s.coverage = 0.5f;     (the rest is `low`'s)
 * C99 and C++ alike; every field is named, so -Wmissing-field-initializers stays quiet. */
#define CSK_SETTINGS_INIT(preset)                                                                  \
    {                                                                                              \
        CSK_STRUCTURE_TYPE_SETTINGS, NULL, (csk_preset)(preset), /* coverage */ CSK_PRESET_VALUE,   \
            /* absorption */ 0.0f, /* erosion */ CSK_PRESET_VALUE, /* ambient */ CSK_PRESET_VALUE,  \
            /* sun_intensity */ CSK_PRESET_VALUE, /* phase_g */ CSK_PRESET_VALUE,                   \
            /* layer_bottom_m */ CSK_PRESET_VALUE, /* wind_speed_mps */ CSK_PRESET_VALUE,           \
            /* wind_direction_deg */ CSK_PRESET_VALUE, /* seed */ 0u, /* world */ 0.0f, 0.0f, 0.0f, \
            0u, 0u, 0.0f, 0.0f, /* quality */ CSK_INTEGRATOR_DEFAULT, 0.0f, 0.0f,                   \
            CSK_TOGGLE_DEFAULT, 0u, 0.0f, CSK_TOGGLE_DEFAULT, 0.0f, 0u, 0u, CSK_TOGGLE_DEFAULT,      \
            CSK_TOGGLE_DEFAULT, CSK_TOGGLE_DEFAULT, CSK_DEBUG_OUTPUT_DEFAULT,                       \
            CSK_TEMPORAL_PATTERN_DEFAULT, 0.0f, /* lighting */ 0u, 0.0f, 0.0f, 0.0f,                \
            CSK_AMBIENT_MODEL_DEFAULT, 0.0f, CSK_TOGGLE_DEFAULT, /* speed */ 0.0f, 0u,              \
            /* layers 2..4 */ CSK_PRESET_VALUE, CSK_PRESET_VALUE, CSK_PRESET_VALUE, CSK_PRESET_VALUE,  \
            CSK_PRESET_VALUE, CSK_PRESET_VALUE, CSK_PRESET_VALUE, CSK_PRESET_VALUE, CSK_PRESET_VALUE,  \
            CSK_PRESET_VALUE, CSK_PRESET_VALUE, CSK_PRESET_VALUE, /* cirrus */ CSK_PRESET_VALUE,     \
            CSK_PRESET_VALUE                                                                       \
    }

/* The complete parameter set of `preset` (CSK_PRESET_DEFAULT = CSK_PRESET_HIGH).
 * CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: out_settings is NULL; CSK_ERROR_OUT_OF_RANGE:
 * `preset` is not a csk_preset value. No logging (no context). */
CSK_API csk_result csk_settings_default(csk_preset preset, csk_settings* out_settings);

/* Checks every field and writes the effective values (defaults filled in) to
 * `out_effective` when it is not NULL. Without a context, no logging; the first problem
 * is described in `message` (valid until the next call on this thread) when it is not
 * NULL. CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: settings is NULL, a wrong `type`, or a
 * `next` chain; CSK_ERROR_OUT_OF_RANGE: a field is NaN, infinite, outside its range,
 * an unknown enum value, or fields disagree (layer top not 1 m above the bottom). */
CSK_API csk_result csk_settings_validate(const csk_settings* settings, csk_settings* out_effective,
                                         const char** message);

/* Preset names: "reference", "ultra", "high", "medium", "low", "paper"; NULL for a value
 * that is not a preset (CSK_PRESET_DEFAULT gives "high"). */
CSK_API const char* csk_preset_name(csk_preset preset);
/* CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT for a NULL pointer or an unknown name. */
CSK_API csk_result csk_preset_from_name(const char* name, csk_preset* out_preset);

/* ---- parameter reflection: the settings fields by name --------------------
 * For command lines, UIs and bindings. Names are the field names above.
 * Enum fields (preset, integrator, toggles) are presented as numbers: see
 * `description`. None of these calls logs. */
typedef enum csk_param_kind {
    CSK_PARAM_KIND_FLOAT = 1,
    CSK_PARAM_KIND_UINT = 2,
    CSK_PARAM_KIND_ENUM = 3,
    CSK_PARAM_KIND_MAX_ENUM = 0x7FFFFFFF
} csk_param_kind;

typedef struct csk_param_info {
    const char* name;        /* snake_case field name */
    const char* unit;        /* "m", "1/m", "deg", "m/s", "" */
    const char* description; /* one line */
    csk_param_kind kind;
    double min_value, max_value; /* inclusive range of valid values */
    double default_value;        /* the value in csk_settings_default(CSK_PRESET_DEFAULT) */
    int zero_is_default;         /* 1: [0 = preset] or [enum], 0: [look] */
} csk_param_info;

/* The number of fields; indices are 0..count-1. */
CSK_API uint32_t csk_param_count(void);
/* CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: out_info is NULL; CSK_ERROR_OUT_OF_RANGE: index. */
CSK_API csk_result csk_param_get_info(uint32_t index, csk_param_info* out_info);
/* CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: a NULL pointer or no field of that name. */
CSK_API csk_result csk_param_find(const char* name, uint32_t* out_index);
/* Reads or writes one field of `settings` by index. Setting checks only that the value is
 * representable (finite; whole and 0..2^32-1 for integer and enum fields); the range check
 * is csk_settings_validate's. CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: a NULL pointer;
 * CSK_ERROR_OUT_OF_RANGE: the index, or a value that is not representable. */
CSK_API csk_result csk_param_get(const csk_settings* settings, uint32_t index, double* out_value);
CSK_API csk_result csk_param_set(csk_settings* settings, uint32_t index, double value);

/* ---- the context ----------------------------------------------------------
 * Holds what every view shares: pipelines, noise volumes, the weather map.
 * Created by csk_vk_context_create() (cloudsky_vulkan.h). */
typedef struct csk_context csk_context;

/* Validates, then applies from the next recorded frame on; the frames already recorded
 * keep the settings they were recorded with. A new `seed` regenerates the noise and
 * weather (recorded by csk_vk_cmd_prepare or the next frame); a preset switch that keeps
 * the seed regenerates nothing. On error nothing changes. CSK_SUCCESS (with a warning,
 * CSK_LOG_ID_SETTINGS_LOOK_PARTIAL, when some [look] fields are set and sun_intensity and
 * ambient are 0); CSK_ERROR_INVALID_ARGUMENT (context or settings NULL, wrong type, a `next`
 * chain); CSK_ERROR_OUT_OF_RANGE: as csk_settings_validate. Errors are logged with the log ID
 * of the problem (CSK_LOG_ID_SETTING_*, _UNKNOWN_ENUM_VALUE...), except a NULL context. */
CSK_API csk_result csk_set_settings(csk_context* context, const csk_settings* settings);
/* The effective settings (every default filled in). CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT
 * for a NULL pointer (not logged). */
CSK_API csk_result csk_get_settings(const csk_context* context, csk_settings* out_settings);

/* Destroys the context. The host must make sure the GPU no longer uses anything the
 * context or its views recorded (e.g. vkDeviceWaitIdle, or the fences of every
 * submission that carried a cloudsky recording), and that no other call on the context
 * runs. Views still alive are destroyed here. NULL is ignored. */
CSK_API void csk_context_destroy(csk_context* context);

/* ---- views ---------------------------------------------------------------
 * A view holds what belongs to one camera: per-frame parameters and descriptor sets,
 * timestamp queries, a completion marker, and (later) temporal history. Several views
 * share one context; a second view costs one view's resources. */
typedef struct csk_view csk_view;

typedef struct csk_view_create_info {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VIEW_CREATE_INFO or 0 */
    /* NULL, or a chain of a csk_view_timings_create_info and a csk_vk_cloud_shadow_create_info
     * (cloudsky_vulkan.h, 0.4.2), each at most once, in either order */
    const void* next;
    uint32_t width, height;  /* output size in pixels, 1..16384 each */
} csk_view_create_info;

/* How many of the view's last recorded frames keep their GPU timings (see "timings and
 * memory" below), chained to csk_view_create_info.next (type
 * CSK_STRUCTURE_TYPE_VIEW_TIMINGS_CREATE_INFO, 0.4.1). Without it: CSK_DEFAULT_FRAMES_KEPT. */
#define CSK_DEFAULT_FRAMES_KEPT 64u
#define CSK_MAX_FRAMES_KEPT 65536u
typedef struct csk_view_timings_create_info {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_VIEW_TIMINGS_CREATE_INFO (required) */
    const void* next;        /* NULL */
    /* 0..CSK_MAX_FRAMES_KEPT; 0 = CSK_DEFAULT_FRAMES_KEPT; below frames_in_flight counts as
     * frames_in_flight. About 160 bytes of CPU memory per frame. */
    uint32_t frames_kept;
} csk_view_timings_create_info;

/* CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT (NULL pointers, wrong type, a `next` chain other
 * than the two structs above, one struct twice, a memory callback that broke its contract:
 * CSK_LOG_ID_HOST_MEMORY_CALLBACK); CSK_ERROR_OUT_OF_RANGE: frames_kept above
 * CSK_MAX_FRAMES_KEPT, a csk_vk_cloud_shadow_create_info field outside its range
 * (CSK_LOG_ID_SETTING_OUT_OF_RANGE); CSK_ERROR_SIZE_MISMATCH: width or height outside 1..16384
 * (CSK_LOG_ID_VIEW_SIZE_OUT_OF_RANGE); CSK_ERROR_UNSUPPORTED_DEVICE: no memory type for one of
 * the view's resources; CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_ERROR_OUT_OF_DEVICE_MEMORY,
 * CSK_ERROR_VULKAN. Errors are logged, except a NULL context. *out_view is NULL on error. */
CSK_API csk_result csk_view_create(csk_context* context, const csk_view_create_info* info,
                                   csk_view** out_view);
/* Changes the view's output size (a window resize). Later frames must pass images of the
 * new size; the temporal history restarts (its images are made anew by the next frame);
 * frame indices go on increasing. The host must have
 * waited for every frame of this view it submitted (their fences); other views may go on
 * recording and rendering meanwhile. With a temporal pattern in the settings it makes the
 * view's temporal images anew (device memory is allocated here and at view creation, not while
 * frames are recorded, unless the settings switch to a pattern later). CSK_SUCCESS;
 * CSK_ERROR_INVALID_ARGUMENT: view is NULL (not logged); CSK_ERROR_SIZE_MISMATCH: width or
 * height outside 1..16384 (nothing changes; CSK_LOG_ID_VIEW_SIZE_OUT_OF_RANGE);
 * CSK_ERROR_OUT_OF_DEVICE_MEMORY, CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_ERROR_VULKAN,
 * CSK_ERROR_UNSUPPORTED_DEVICE (no memory type), CSK_ERROR_INVALID_ARGUMENT (a memory callback
 * that broke its contract: CSK_LOG_ID_HOST_MEMORY_CALLBACK): the temporal images could not be
 * made (the size has changed; the next frame tries again, failing the same way if memory is
 * still short). */
CSK_API csk_result csk_view_resize(csk_view* view, uint32_t width, uint32_t height);
/* Destroys the view. The host must have waited for every frame of this view it submitted;
 * the context's other views are unaffected and may record meanwhile. NULL is ignored. */
CSK_API void csk_view_destroy(csk_view* view);

/* ---- one frame ----------------------------------------------------------- */
struct csk_vk_image; /* cloudsky_vulkan.h */

typedef struct csk_frame {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_FRAME or 0 */
    const void* next;        /* NULL, or a csk_vk_scene (cloudsky_vulkan.h): the host's depth */
    csk_view* view;
    /* Strictly increasing per view (gaps allowed). frame_index % frames_in_flight selects
     * the per-frame resources, so before recording frame N the host must have waited
     * (fence) for every submitted frame of this view with an index <= N - frames_in_flight.
     * With gaps, this follows the index, not the host's own slot counter. */
    uint64_t frame_index;
    double camera_position[3]; /* world position in metres, Y up; any magnitude */
    /* World-to-view rotation, column-major 4x4 (the host's view matrix; its translation is
     * ignored: the position above is the camera's). View space: +X right, +Y up, looking -Z.
     * Required: an all-zero matrix is refused (CSK_ERROR_OUT_OF_RANGE). */
    float view_matrix[16];
    /* View-to-clip, column-major 4x4, Vulkan clip space (y down, depth 0..1); reversed and
     * infinite depth are fine. Only its inverse is used, to build view rays. A perspective
     * with vertical fov f and aspect a: [0]=1/(a*tan(f/2)), [5]=-1/tan(f/2), [10]=0,
     * [11]=-1, [14]=near (reversed, infinite far), others 0. A singular matrix is refused. */
    float projection_matrix[16];
    float sun_direction[3]; /* toward the sun, world space, normalised by the library; not 0 */
    double time_s;          /* simulation time in seconds, drives the wind; any magnitude */
    /* Output, required: linear HDR radiance, alpha 1. Without a scene (see `next`): sky and
     * clouds over everything. With a csk_vk_scene that composites: it holds the host's
     * rendered scene on entry, and cloudsky composites over it in place (scene *
     * transmittance + cloud where the depth has geometry, sky and clouds where it has none). */
    const struct csk_vk_image* color;
    /* Optional output: cloud in-scattered radiance premultiplied (RGB) and cloud opacity
     * 1 - transmittance (A), in front of the scene's geometry when there is a scene. NULL
     * when not wanted. An RGBA8 image clamps radiance to 0..1. */
    const struct csk_vk_image* cloud;
    /* CSK_FRAME_* bits; 0 for none. Other bits are refused (CSK_LOG_ID_UNKNOWN_FLAGS). */
    uint32_t flags;
} csk_frame;

/* The camera cut to an unrelated view (a new scene, a replay jump, a teleport): the
 * temporal history is dropped and this frame is built from its own samples only. The view
 * also drops it by itself when the camera moves more than 1 km or time jumps more than 2 s
 * between two frames, and after csk_view_resize or a change of seed.
 *
 * Deterministic frames (0.4.1): a frame's image is a function of the sequence of calls
 * (settings, weather, frames and their flags) alone, never of how far the GPU has got when it
 * is recorded: each frame takes the view's last recorded frame as run. So after dropping a
 * recorded frame (its command buffer reset or freed unsubmitted), set this flag on the view's
 * next frame: it then rebuilds the history's images from scratch. Without it that frame
 * reprojects a history one frame older than it assumes (clamped to the new samples), and if
 * the dropped frame was the view's first with a temporal pattern, reads images that were never
 * put in the layout it uses. */
#define CSK_FRAME_RESET_HISTORY 0x1u

/* This frame is recorded into the same command buffer as the context's last
 * csk_vk_cmd_prepare, after it (0.4.1): it relies on that prepare's generation instead of
 * recording it again (prepare at the top of a frame's own command buffer). Should the command
 * buffer be dropped, the prepare and the frame go together and the next recordings generate
 * again. A frame with this flag whose command buffer is not the one the context's last
 * csk_vk_cmd_prepare call recorded into is refused (CSK_ERROR_INVALID_STATE,
 * CSK_LOG_ID_NOT_AFTER_PREPARE). Without it such a frame records the generation a second time
 * (correct, only slower: lavapipe 1-3 s once, a GPU about 0.5 ms). */
#define CSK_FRAME_AFTER_PREPARE 0x2u

/* ---- the weather map -------------------------------------------------------
 * The weather map is a square of texels (512 x 512, or the size chosen at context creation
 * with csk_vk_weather_map_create_info) that covers one world period (world_period_m) and
 * repeats: texel (x, y) covers world x in [x, x + 1) * period / size and world z likewise
 * in y, offset by the drift (csk_set_weather_drift). Each texel holds R coverage 0..1, G
 * reserved (keep 0), B cloud type (0 stratus, 0.5 stratocumulus, 1 cumulus); the settings'
 * `coverage` multiplies R. It starts as the default weather of the seed; once the host has
 * updated it, it is the host's: a new seed regenerates the noise but not the map.
 *
 * Updates are staged without waiting: the call converts and copies the texels into a
 * staging ring of host-visible memory (its size in csk_get_weather_state, and in
 * csk_get_memory_usage's gpu_weather_bytes), and the next recording of the context (any
 * view's csk_vk_cmd_render, or csk_vk_cmd_prepare) records the upload, so the update takes
 * effect from the next recorded frame on. Rules:
 *  - The recording that carries an update must be submitted (a dropped command buffer
 *    loses the updates it carried), and recordings must be submitted in the order they
 *    were recorded (two views recorded on two threads: submit in recording order or in one
 *    batch).
 *  - Staging space is reused once the recording that carried it has executed (read from a
 *    completion marker, never waited for). A ring holds frames_in_flight + 1 frames'
 *    worth; an update that finds no room returns CSK_NOT_READY and changes nothing: record
 *    and submit a frame, then try again. It never blocks.
 *  - One update may hold at most staging_bytes_per_frame bytes after conversion (4 bytes
 *    per texel); larger ones are refused with CSK_ERROR_SIZE_MISMATCH: split them into
 *    regions, or raise staging_bytes_per_frame at context creation.
 *  - A refused update changes nothing: the weather stays exactly as it was.
 *
 * Layers (0.5.1). Every volumetric layer reads a map (layer N shifted by (0.31, 0.57) x (N - 1)
 * world periods, see csk_settings.layer2_bottom_m). By default the context has one map and
 * every layer reads it. A context created with csk_vk_layer_weather_create_info has
 * map_count maps: layer N reads map N when N <= map_count, else map 1. An update with no
 * csk_weather_layer chained replaces its region in every map (all layers see it, as in
 * 0.5.0); with one, in layer N's map only (the other layers keep theirs). Every map starts as
 * the seed's default weather; transitions, drift and host ownership (csk_weather_state) are
 * the context's, shared by all its maps.
 */
typedef enum csk_weather_format {
    /* 4 bytes per texel: R coverage, G reserved, B type, A ignored, each value / 255. */
    CSK_WEATHER_FORMAT_RGBA8_UNORM = 1,
    /* 16 bytes per texel (4 floats): the same channels, R, G and B each finite and 0..1
     * (A is ignored); stored rounded to 8 bits. */
    CSK_WEATHER_FORMAT_RGBA32_FLOAT = 2,
    CSK_WEATHER_FORMAT_MAX_ENUM = 0x7FFFFFFF
} csk_weather_format;

typedef struct csk_weather_update {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_WEATHER_UPDATE or 0 */
    const void* next;        /* NULL, or a csk_weather_layer (0.5.1) */
    /* The region of the map replaced, in texels: 1 <= width, x + width <= map size, and
     * likewise y, height (rows; y grows with world z). */
    uint32_t x, y, width, height;
    csk_weather_format format;
    /* The region's texels, row after row: texel (i, j) of the region starts at byte
     * j * row_pitch_bytes + i * texel size. */
    const void* texels;
    size_t row_pitch_bytes; /* 0: width * texel size (tightly packed); else at least that */
    /* How many bytes may be read at `texels`: at least (height - 1) * pitch + width * texel
     * size. A smaller value is refused (CSK_LOG_ID_WEATHER_DATA_TOO_SMALL). */
    size_t data_bytes;
    /* 0: the region changes at once (in a running transition, both its start and its target
     * state change). Above 0: a transition of this many seconds (of csk_frame.time_s, up to
     * 1e6): the map blends from the weather of the frame this update lands in to the weather
     * with this region replaced, reaching it at that frame's time_s + transition_s. A new
     * transition while one runs starts from the blend of the moment (nothing jumps); updates
     * landing in one frame together form one transition, the last one's duration. */
    double transition_s;
} csk_weather_update;

/* Chained to csk_weather_update.next or csk_vk_weather_image_update.next (0.5.1): the update
 * replaces its region in this layer's map alone. Refused (CSK_ERROR_OUT_OF_RANGE,
 * CSK_LOG_ID_WEATHER_NO_LAYER_MAP) when layer is outside 1..CSK_MAX_CLOUD_LAYERS or above the
 * context's map_count (that layer reads map 1, which an update without this struct replaces). */
typedef struct csk_weather_layer {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_WEATHER_LAYER (required) */
    const void* next;        /* NULL */
    uint32_t layer;          /* 1 (layer_bottom_m .. layer_top_m) .. 4 (layer4_*) */
} csk_weather_layer;

/* Stages one update (see above). CSK_SUCCESS; CSK_NOT_READY: the staging ring has no room
 * (or holds 256 updates) until the GPU finishes earlier recordings (nothing changed; retry
 * after a frame; a warning, CSK_LOG_ID_WEATHER_STAGING_FULL); CSK_ERROR_INVALID_ARGUMENT: a
 * NULL pointer (texels included), wrong type, a `next` chain other than one csk_weather_layer,
 * an unknown format (CSK_LOG_ID_UNKNOWN_ENUM_VALUE); CSK_ERROR_OUT_OF_RANGE: the chained layer
 * has no map of its own (CSK_LOG_ID_WEATHER_NO_LAYER_MAP), a float texel NaN, infinite or
 * outside 0..1 (CSK_LOG_ID_WEATHER_TEXEL_OUT_OF_RANGE, the message names it), transition_s
 * NaN, negative or above 1e6 (CSK_LOG_ID_WEATHER_TRANSITION); CSK_ERROR_SIZE_MISMATCH: the
 * region is empty or leaves the map (CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP), data_bytes or the
 * pitch is too small (CSK_LOG_ID_WEATHER_DATA_TOO_SMALL), or more than staging_bytes_per_frame
 * (CSK_LOG_ID_WEATHER_UPDATE_TOO_LARGE); CSK_ERROR_OUT_OF_DEVICE_MEMORY,
 * CSK_ERROR_OUT_OF_HOST_MEMORY, CSK_ERROR_VULKAN, CSK_ERROR_UNSUPPORTED_DEVICE (no
 * host-visible memory type), CSK_ERROR_INVALID_ARGUMENT (a memory callback that broke its
 * contract: CSK_LOG_ID_HOST_MEMORY_CALLBACK): the first update could not allocate the staging
 * ring (through the host's memory callbacks when given; nothing changed, try again later).
 * Errors are logged, except a NULL context. Any thread. */
CSK_API csk_result csk_update_weather(csk_context* context, const csk_weather_update* update);

/* The map moves with the settings' wind (wind_speed_mps, wind_direction_deg) at this
 * fraction of its speed: 0 keeps it still (the default, the paper's static map), 1 moves the
 * weather with the wind that scrolls the noise, so fronts drift over the ground. Applies
 * from the next recorded frame; the map's texels stay where they are, its placement moves
 * (world x = texel x * period / size + fraction * wind_x * time_s). CSK_SUCCESS;
 * CSK_ERROR_INVALID_ARGUMENT: context NULL (not logged); CSK_ERROR_OUT_OF_RANGE: NaN or
 * outside 0..4 (CSK_LOG_ID_SETTING_OUT_OF_RANGE). */
CSK_API csk_result csk_set_weather_drift(csk_context* context, float wind_fraction);

typedef struct csk_weather_state {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_WEATHER_STATE or 0 */
    const void* next;        /* NULL */
    uint32_t map_size;       /* texels per side */
    /* The transition as of the last recorded frame: 1 while one runs (its end not reached
     * at that frame's time_s), and the blend from its start (0) to its target (1) there.
     * No transition: running 0, blend 1. */
    uint32_t transition_running;
    float blend;
    double transition_start_s, transition_end_s; /* of the last transition; 0, 0 before any */
    float drift;                      /* csk_set_weather_drift's fraction */
    uint64_t staging_bytes;           /* the ring's size; 0 until the first csk_update_weather */
    uint64_t staging_bytes_per_frame; /* the most one update may hold */
    uint64_t staging_bytes_in_use;    /* staged or not yet executed */
    uint64_t updates_staged;          /* accepted by csk_update_weather, in all */
    uint64_t updates_recorded;        /* recorded into a command buffer, in all */
    uint32_t host_owned;              /* 1 once an update replaced the default weather */
} csk_weather_state;

/* CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: a NULL pointer, wrong type or a `next` chain
 * (not logged). Any thread. */
CSK_API csk_result csk_get_weather_state(const csk_context* context, csk_weather_state* out_state);

/* ---- timings and memory --------------------------------------------------- */
#define CSK_MAX_PASSES 8

typedef struct csk_pass_timing {
    /* static string: "noise", "weather", "weather_update", "sky_tables" (the sky's shared
     * LUTs, with the noise), "sky" (the view's sky-view LUT and aerial volume, since 0.3: timed
     * every frame, recomputed only when the sun, the camera's altitude, orientation or
     * projection changed; near 0 ms otherwise), "clouds", "temporal" */
    const char* name;
    double gpu_ms;    /* GPU time between the pass's timestamps */
} csk_pass_timing;

typedef struct csk_timings {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_TIMINGS or 0 */
    const void* next;        /* NULL */
    uint64_t frame_index;    /* the frame these timings belong to */
    uint32_t pass_count;     /* only the passes that were recorded in that frame */
    csk_pass_timing passes[CSK_MAX_PASSES];
    double total_gpu_ms; /* first timestamp to last */
} csk_timings;

/* Timings are read from GPU queries without waiting. A view keeps the timings of its last
 * frames_kept recorded frames (csk_view_timings_create_info; 64 by default): a frame's
 * timings become readable once the GPU has finished it, and stay readable until frames_kept
 * newer frames of the view have been recorded. The queries of a frame are reused by the
 * frame frames_in_flight later; its timings are read from them at the latest then (the host
 * has waited for it by that rule), so a frame that had not finished by then (dropped, or
 * never submitted) has none. The passes a frame recorded are listed (a frame that carried the noise
 * generation lists "noise", "weather" and "sky_tables"; generation recorded by csk_vk_cmd_prepare is
 * not timed). Both calls may run on any thread, also while another thread records the
 * view. Neither logs CSK_NOT_READY, CSK_NOT_AVAILABLE or a NULL pointer; a wrong type or a
 * `next` chain of out_timings is logged (CSK_LOG_ID_WRONG_STRUCTURE_TYPE, _UNKNOWN_STRUCTURE). */

/* The newest finished frame of `view`. CSK_SUCCESS; CSK_NOT_READY: no recorded frame has
 * finished yet, or the queue family has no timestamps; CSK_ERROR_INVALID_ARGUMENT: a NULL
 * pointer, wrong type or a `next` chain. */
CSK_API csk_result csk_view_get_timings(const csk_view* view, csk_timings* out_timings);

/* The timings of frame `frame_index` of `view`, e.g. after waiting for its fence, or from a
 * reader thread that polls each frame in turn. CSK_SUCCESS; CSK_NOT_READY: the frame is
 * recorded but not finished on the GPU, or not recorded yet (an index above the view's
 * newest), or the queue family has no timestamps; CSK_NOT_AVAILABLE (since 0.4.1; 0.4.0
 * returned CSK_ERROR_OUT_OF_RANGE and logged CSK_LOG_ID_TIMINGS_NOT_HELD): the view holds no
 * timings of that frame and never will (older than its last frames_kept frames, an index it
 * skipped, or a frame that had not finished when its queries were reused: dropped or never
 * submitted); CSK_ERROR_INVALID_ARGUMENT: a NULL pointer, wrong type or a `next` chain. */
CSK_API csk_result csk_view_get_frame_timings(const csk_view* view, uint64_t frame_index,
                                              csk_timings* out_timings);

typedef struct csk_memory_usage {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_MEMORY_USAGE or 0 */
    const void* next;        /* NULL */
    uint64_t gpu_bytes;         /* every device-memory allocation of the context and its views */
    uint64_t gpu_noise_bytes;   /* noise volumes (and, since 0.3, the sky's shared tables) */
    uint64_t gpu_weather_bytes; /* weather maps and their staging ring */
    uint64_t gpu_view_bytes;    /* per-view resources, all views */
    uint64_t host_bytes;        /* CPU memory the library holds for this context */
    /* Device-memory allocations (VkDeviceMemory objects, or calls of the host's
     * csk_vk_memory_callbacks) the context and its views hold now. */
    uint32_t gpu_allocation_count;
} csk_memory_usage;

/* CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: a NULL pointer (not logged), wrong type or a `next`
 * chain (logged: CSK_LOG_ID_WRONG_STRUCTURE_TYPE, _UNKNOWN_STRUCTURE). */
CSK_API csk_result csk_get_memory_usage(const csk_context* context, csk_memory_usage* out_usage);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CLOUDSKY_H */
