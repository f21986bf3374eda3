/*
 * cloudsky: the CPU reference renderer.
 *
 * Renders the same cloud model as the GPU passes, in double precision on the CPU, with
 * very fine steps and none of the real-time shortcuts: the yardstick that validates the
 * GPU code and measures each preset's discretisation error. It evaluates the same density
 * field (the noise volumes and the default weather map are computed by the same formulas,
 * quantised to the same 8-bit texels, and filtered exactly as the GPU's trilinear sampler
 * does; a host's weather map is given as csk_reference_weather), the
 * same lighting, the same sky, from the same camera model. No Vulkan is involved.
 *
 * Of the settings it uses the look and the world (coverage ... seed, planet, periods,
 * light_distance_m, max_distance_m); the quality fields (steps, integrator, toggles) are
 * replaced by the converged march below.
 */
#ifndef CLOUDSKY_REFERENCE_H
#define CLOUDSKY_REFERENCE_H

#include "cloudsky.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct csk_reference_options {
    csk_structure_type type; /* 0 */
    const void* next;        /* NULL, a csk_reference_weather, a csk_reference_lighting (0.5.3), or both */
    float step_m;            /* view-ray step inside the layer, 0.05..100 m; 0 = 8 m */
    float light_step_m;      /* light-ray step, 0.05..100 m; 0 = 12 m */
    uint32_t threads;        /* worker threads, 0 = all hardware threads */
} csk_reference_options;

/*
 * The weather map to render instead of the seed's default one, chained to
 * csk_reference_options.next (type CSK_STRUCTURE_TYPE_REFERENCE_WEATHER): the host's map as it
 * gave it to csk_update_weather, whole (RGBA8 texels: R coverage, B type; map_size^2 texels,
 * rows along +Z), and the fraction of csk_set_weather_drift. The GPU renders the same when its
 * map holds these texels (and no transition runs).
 */
typedef struct csk_reference_weather {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_REFERENCE_WEATHER (required) */
    const void* next;        /* NULL, or csk_reference_layer_weather structs (0.5.1) */
    uint32_t map_size;       /* 256, 512, 1024, 2048 or 4096 */
    const uint8_t* texels;   /* map_size * map_size * 4 bytes */
    float drift;             /* 0..4, as csk_set_weather_drift */
} csk_reference_weather;

/*
 * A layer's own weather map (0.5.1), chained to csk_reference_weather.next (several, one per
 * layer at most, in any order; type CSK_STRUCTURE_TYPE_REFERENCE_LAYER_WEATHER): layer `layer`
 * reads these texels (same size and layout as csk_reference_weather's) instead of
 * csk_reference_weather's, like a GPU layer with a map of its own (csk_weather_layer). A layer
 * without one reads csk_reference_weather's map.
 */
typedef struct csk_reference_layer_weather {
    csk_structure_type type; /* CSK_STRUCTURE_TYPE_REFERENCE_LAYER_WEATHER (required) */
    const void* next;        /* NULL, or the next csk_reference_layer_weather */
    uint32_t layer;          /* 1..CSK_MAX_CLOUD_LAYERS */
    const uint8_t* texels;   /* map_size * map_size * 4 bytes */
} csk_reference_layer_weather;

/*
 * Which of the clouds' lighting terms a reference render draws, and its lighting models
 * (0.5.3), chained to csk_reference_options.next (type CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING):
 * the chain from options.next holds at most one csk_reference_weather (with its own
 * csk_reference_layer_weather structs on its next) and at most one csk_reference_lighting, in
 * either order (the lighting struct's next may be the weather; the weather's next holds layer
 * maps only). Without it: every term, the models of the GPU presets.
 *
 * `terms` selects the source light the clouds scatter toward the camera (0 = all of it): the
 * sun's (single scattering and the octaves) and the ambient (sky and ground) light. The
 * render is linear in its terms, so the cloud images (out_cloud) of each term alone sum to
 * the image of both when aerial_perspective is off (with it, each image holds the haze in
 * front of the clouds); the background behind the clouds is drawn unchanged. Each term can so
 * be scored against a path tracer lit by that light alone (bench/truth).
 *
 * The lighting models. Both use the optical depth straight up from a sample (its column):
 *  - column_incidence p (0.5.4: on in the presets, the real-time passes and here). 0 = the
 *    presets' model: p = c^3 at weather coverage c (0.5.5; 0.5.4: p = 1) and the column as
 *    the cloud pass estimates it, from the lit sample's own cheap density, coverage and cloud
 *    type followed up the type's height profile (so that the `reference` preset and this
 *    reference draw the same model);
 *    CSK_REFERENCE_COLUMN_INCIDENCE_OFF = off, the lighting of 0.5.3 and earlier; p in (0, 4]
 *    = the column marched through the layer at the light step, with exponent p (the model as
 *    tried in 0.5.3). The octaves beyond the first see the smaller of the optical depths
 *    toward the sun within the sample's own layer and up its column through that layer (the
 *    light that scattered several times came into the layer through the nearer of its sunlit
 *    side and its top), plus the optical depth beyond the layer toward the sun (other decks,
 *    the thin high layer), times mu^p, where mu = min(1, (column + 0.1) / (toward the sun
 *    within the layer + 0.1)): for a horizontal deck the sine of the sun's elevation, the flux
 *    a deck's top receives per unit of area, which the octaves (seeing a fraction of the
 *    optical depth toward the sun) leave out.
 *  - column_sky_dimming c (on trial, in this reference alone: 0 = off, 0..10; docs/lighting.md;
 *    its columns marched at the light step):
 *    the sky's share of the ambient light times the mean over five directions of the upper
 *    hemisphere (up, and four 30 degrees above the horizon) of 1 / (1 + c tau), tau the
 *    optical depth of the cloud along each through every layer, and the ground's share times
 *    1 / (1 + c tau_down) (straight down): the light of the sky and of the ground diffusing
 *    through the cloud between them and the sample, which the ambient levels (fitted on
 *    cumulus, lit around their sides) leave out under and inside decks.
 */
typedef enum csk_reference_term_bits {
    CSK_REFERENCE_TERM_SUN = 0x1,     /* the sun's light the clouds scatter (every octave) */
    CSK_REFERENCE_TERM_AMBIENT = 0x2, /* the sky's and the ground's light the clouds scatter */
    CSK_REFERENCE_TERM_BITS_MAX_ENUM = 0x7FFFFFFF
} csk_reference_term_bits;

/* csk_reference_lighting.column_incidence: the octaves without the column incidence (0.5.4). */
#define CSK_REFERENCE_COLUMN_INCIDENCE_OFF (-1.0f)

typedef struct csk_reference_lighting {
    csk_structure_type type;  /* CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING (required) */
    const void* next;         /* NULL, or the csk_reference_weather */
    uint32_t terms;           /* csk_reference_term_bits; 0 = every term */
    float column_incidence;   /* 0 = the presets'; (0, 4] marched; CSK_REFERENCE_COLUMN_INCIDENCE_OFF */
    float column_sky_dimming; /* 0..10; 0 = off */
} csk_reference_lighting;

/*
 * Renders width x height pixels of `frame` (camera_position, view_matrix,
 * projection_matrix, sun_direction, time_s; frame->view and the images are ignored and may
 * be NULL) with `settings`. Writes RGBA per pixel, rows top to bottom:
 *   out_color: final linear HDR radiance (alpha 1);
 *   out_cloud: premultiplied cloud radiance (RGB) and cloud opacity 1 - transmittance (A),
 *              optional (NULL).
 * Both arrays hold 4 * width * height floats. `options` may be NULL (defaults).
 * CSK_SUCCESS. On error it writes nothing and logs nothing (there is no context; see
 * csk_reference_last_error): CSK_ERROR_INVALID_ARGUMENT: settings, frame or out_color
 * NULL, the settings' wrong type or `next` chain, an options `next` chain other than one
 * csk_reference_weather (its own next NULL or csk_reference_layer_weather structs of layers
 * 1..4, each at most once) and one csk_reference_lighting (above), or its texels or a layer's
 * NULL, or a csk_reference_lighting's terms with a bit that is not a csk_reference_term_bits;
 * CSK_ERROR_OUT_OF_RANGE: the bad frames and settings csk_vk_cmd_render refuses (NaN
 * camera, singular matrices, invalid settings...), options outside their ranges, or a
 * csk_reference_weather map_size or drift outside its values, a csk_reference_lighting model
 * parameter outside its range or NaN; CSK_ERROR_SIZE_MISMATCH: a size
 * outside 1..16384.
 * Thread-safe; blocks until done.
 */
CSK_API csk_result csk_reference_render(const csk_settings* settings, const csk_frame* frame, uint32_t width,
                                        uint32_t height, const csk_reference_options* options, float* out_color,
                                        float* out_cloud);

/*
 * The cloud density of `frame`'s world at `count` world-space points (x, y, z in metres,
 * Y up: 3 * count doubles), as csk_reference_render marches it: the detailed density
 * before `absorption`, so the extinction there is absorption * density (1/m). The frame's
 * camera_position, sun and time_s place the layer, wind and weather exactly as for a
 * render (the matrices must pass the same checks; the images are ignored). For exporting
 * the field to other renderers (cloudsky-sim --export-density) and for tests.
 * CSK_SUCCESS; on error nothing is written (csk_reference_last_error):
 * CSK_ERROR_INVALID_ARGUMENT: settings or frame NULL, or points / out_density NULL with
 * count > 0, or the settings or options as for csk_reference_render; CSK_ERROR_OUT_OF_RANGE:
 * a point that is not finite (checked before the settings, frame and options), or what
 * csk_reference_render refuses of the settings, frame and options; CSK_ERROR_SIZE_MISMATCH:
 * count above 2^32. Thread-safe; blocks until done.
 */
CSK_API csk_result csk_reference_sample_density(const csk_settings* settings, const csk_frame* frame,
                                                const csk_reference_options* options, uint64_t count,
                                                const double* points, float* out_density);

/*
 * The sun's transmittance through the clouds at `count` world-space points (x, y, z in
 * metres, Y up: 3 * count doubles), the truth for the cloud shadow map
 * (csk_vk_cloud_shadow, cloudsky_vulkan.h): the whole line from each point toward the sun
 * through the cloud shell, marched in steps of options->light_step_m over the density
 * csk_reference_sample_density gives, exp(-absorption x its integral); 0 where the planet
 * stands between the point and the sun. Unlike the map it takes the sun as it is at any
 * elevation (the map raises it to CSK_CLOUD_SHADOW_MIN_SUN_Y). The frame as for
 * csk_reference_sample_density. CSK_SUCCESS; the errors of csk_reference_sample_density.
 * (0.4.2) Thread-safe; blocks until done.
 */
CSK_API csk_result csk_reference_sun_transmittance(const csk_settings* settings, const csk_frame* frame,
                                                   const csk_reference_options* options, uint64_t count,
                                                   const double* points, float* out_transmittance);

/* The message of the last failure of csk_reference_render, csk_reference_sample_density or
 * csk_reference_sun_transmittance on this thread ("" if none). */
CSK_API const char* csk_reference_last_error(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CLOUDSKY_REFERENCE_H */
