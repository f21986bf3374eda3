// Turns a csk_frame and the effective settings into the cloud pass's uniforms. All world
// coordinates stay in double here; the GPU receives only camera-relative values and
// offsets wrapped by their periods (docs/architecture.md, "Precision at world scale").
// Pure CPU code: unit-tested without a GPU.
#pragma once

#include "api/settings.h"
#include "csk_shader_interface.h"
#include "model/atmosphere.h"

#include <glm/glm.hpp>

#include <cloudsky/cloudsky.h>

namespace csk {

// The frame's geometry in double precision, camera-relative: what the GPU receives as
// floats, and what the CPU reference renderer uses directly.
struct FrameGeometry {
    glm::dmat4 world_from_clip{1.0}; // (ndc.x, ndc.y, 0.5, 1) -> a point on the view ray
    glm::dvec3 sun{0.0, 1.0, 0.0};   // unit vector toward the sun
    double rh = 0.0;                 // planet radius + camera altitude
    double delta_bottom = 0.0, delta_top = 0.0, delta_ground = 0.0; // altitudes - camera altitude
    glm::dvec3 base_offset{0.0}, detail_offset{0.0}; // added to (x, relative altitude, z)
    double base_frequency = 0.0, detail_frequency = 0.0; // 1 / tile size
    glm::dvec2 weather_offset{0.0};                      // added to (x, z)
    double weather_frequency = 0.0;                      // 1 / world period
    // The volumetric layers that exist (csk_settings' first, layer2..layer4), camera-relative:
    // altitudes - camera altitude, coverage multiplier, type (< 0: the map's), weather offset
    // (the first layer's is weather_offset). delta_bottom / delta_top above are the first
    // layer's settings (the light of the frame is evaluated there).
    struct Layer {
        double delta_bottom = 0.0, delta_top = 0.0, coverage = 0.0, type = -1.0;
        glm::dvec2 weather_offset{0.0};
        uint32_t number = 1; // the settings' layer (1..4): which weather map it reads
    };
    uint32_t layer_count = 0;
    Layer layers[CSK_MAX_LAYERS];
    // The thin high layer: its altitude - camera altitude, its coverage (0: none).
    double cirrus_delta = 0.0, cirrus_coverage = 0.0;
};

// The farthest the aerial-perspective volume reaches (m): the horizon from 10 km up.
constexpr double kAerialMaxRange = 400000.0;

// The light of the frame: the sky's (sun colour at the layer and the ground, irradiances),
// the ambient levels at the layer's top and base (csk_ambient_radiance; the ambient model
// sky's, unused with the paper's), and the sky's camera radius and aerial range.
struct FrameLight {
    SkyLight sky;
    bool sky_model = false;
    glm::dvec3 top{0.0}, bottom{0.0};
    double camera_radius = 0.0, aerial_range = 0.0;
    bool aerial = false;
};
FrameLight frame_light(const FrameGeometry& g, const csk_settings& effective);

// Validates the numeric content of `frame` and computes its geometry.
// `weather_drift`: the fraction of the wind at which the weather map moves
// (csk_set_weather_drift).
csk_result compute_frame_geometry(const csk_frame& frame, const csk_settings& effective, FrameGeometry* out,
                                  Problem* problem, double weather_drift = 0.0);

struct FrameSetup {
    gpu::FrameUniforms uniforms{};
    uint32_t flags = 0; // CSK_FLAG_* of the cloud pass (without CSK_FLAG_CLOUD_OUTPUT)
    glm::dmat4 clip_from_world{1.0}; // camera-relative world point -> clip, in double
};

// What a view remembers of its last temporal frame, for reprojection and resets.
struct TemporalHistory {
    bool has_previous = false;
    glm::dmat4 prev_clip_from_world{1.0}; // camera-relative at the last camera
    glm::dvec3 prev_camera{0.0};
    double prev_time = 0.0;
    uint32_t prev_seed = 0;
    uint64_t frames_since_reset = 0;
};

// The camera may move this far, and time jump this much, between two frames before the
// history is dropped as unrelated (CSK_FRAME_RESET_HISTORY does it explicitly).
constexpr double kHistoryMaxMove = 1000.0; // m
constexpr double kHistoryMaxTimeJump = 2.0; // s

// The block size this frame marches with a pattern of `block` x `block` pixels: 2 instead of
// 4 while the camera turns by more than a pixel a frame (the history does not depend on it).
// `usable` as for setup_temporal. Changes nothing.
uint32_t temporal_block(const csk_frame& frame, const csk_settings& effective, uint32_t block, bool usable,
                        const TemporalHistory& history, const FrameSetup& setup);

// Fills the temporal fields of `setup` (already made by setup_frame for this frame) for the
// `block` x `block` pixels temporal_block chose: which pixel of each block is marched, the
// march image size, the reprojection from this camera into the last frame's clip space
// (moved back by the wind), the new-sample weight and whether the history is valid. `usable`
// is false when the view's history images cannot be trusted (just created, layouts
// unproven). Then records this frame in `history`.
void setup_temporal(const csk_frame& frame, const csk_settings& effective, uint32_t block, bool usable,
                    TemporalHistory* history, FrameSetup* setup);

// Validates the numeric content of `frame` (camera, matrices, sun, time) and computes the
// uniforms for an output of width x height, in a context of `weather_maps` weather maps
// (csk_vk_layer_weather_create_info). On error fills `problem`.
csk_result setup_frame(const csk_frame& frame, const csk_settings& effective, uint32_t width,
                       uint32_t height, FrameSetup* out, Problem* problem, double weather_drift = 0.0,
                       uint32_t weather_maps = 1);

// Marks `setup` as bounded by the host's depth image (CSK_FLAG_SCENE) and fills the
// uniforms that read it: which depth value means "no geometry" and which way depth runs,
// both read from the frame's projection (standard or reversed Z); and whether the colour
// image holds the host's scene to composite over (`composite`).
void setup_scene(const csk_frame& frame, bool composite, FrameSetup* setup);

// x - period * floor(x / period), in [0, period).
double wrap_period(double x, double period);

} // namespace csk
