#include "frame_setup.h"

#include "model/atmosphere.h"
#include "model/cloud_model.hpp"

#include <glm/gtc/matrix_access.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>

namespace csk {

// csk_settings.cirrus_altitude_m of 0.
constexpr double kDefaultCirrusAltitude = 9000.0;
namespace {

// How much longer each step of the light march is than the one before (FrameUniforms
// light.w; clouds.comp's light_optical_depth): CSK_LIGHT_STEP_GROWTH for a march of at most
// CSK_LIGHT_STEP_GROWTH_MAX_STEPS samples (the real-time presets' 4-8), uniform steps for more
// (`reference`'s 48) and for the paper's integrator (its shader's uniform march). Few samples
// close to the point find the optical depth to the top of a deck, which the column incidence's
// ratio (column / toward the sun) is linear in: with 6 uniform 200 m steps `high`'s error
// against `reference` grew from 1.77% to 5.89% on overcast_stratus at 160x90 (lavapipe); with
// steps growing by 1.3 it is 1.50% (docs/lighting.md).
constexpr float CSK_LIGHT_STEP_GROWTH = 1.3f;
constexpr uint32_t CSK_LIGHT_STEP_GROWTH_MAX_STEPS = 8;
float light_step_growth(const csk_settings& s) {
    return s.light_steps <= CSK_LIGHT_STEP_GROWTH_MAX_STEPS && s.integrator != CSK_INTEGRATOR_PAPER
               ? CSK_LIGHT_STEP_GROWTH
               : 1.0f;
}

constexpr double kPi = 3.14159265358979323846;

bool all_finite(const float* values, int count) {
    for (int i = 0; i < count; ++i)
        if (!std::isfinite(values[i])) return false;
    return true;
}

glm::dmat4 to_dmat4(const float* m) {
    glm::dmat4 r;
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) r[c][row] = m[c * 4 + row];
    return r;
}

// The smallest length of c_x x + c_y y + c_0 over the screen square x, y in [-1, 1]: the
// minimum of a convex quadratic, at the unconstrained minimiser if it lies inside the
// square, else on one of its edges.
double shortest_over_screen(const glm::dvec3& cx, const glm::dvec3& cy, const glm::dvec3& c0) {
    // Along one edge: min over t in [-1, 1] of |a t + b|.
    auto edge = [](const glm::dvec3& a, const glm::dvec3& b) {
        const double aa = glm::dot(a, a);
        const double t = aa > 0.0 ? std::clamp(-glm::dot(a, b) / aa, -1.0, 1.0) : 0.0;
        return glm::length(a * t + b);
    };
    double shortest = std::min(std::min(edge(cy, c0 + cx), edge(cy, c0 - cx)),
                               std::min(edge(cx, c0 + cy), edge(cx, c0 - cy)));
    const double xx = glm::dot(cx, cx), xy = glm::dot(cx, cy), yy = glm::dot(cy, cy);
    const double det = xx * yy - xy * xy;
    if (det > 0.0) {
        const double bx = -glm::dot(cx, c0), by = -glm::dot(cy, c0);
        const double x = (bx * yy - by * xy) / det, y = (by * xx - bx * xy) / det;
        if (std::fabs(x) <= 1.0 && std::fabs(y) <= 1.0) shortest = std::min(shortest, glm::length(cx * x + cy * y + c0));
    }
    return shortest;
}

} // namespace

double wrap_period(double x, double period) {
    double w = x - period * std::floor(x / period);
    return (w >= period || w < 0.0) ? 0.0 : w;
}

csk_result compute_frame_geometry(const csk_frame& frame, const csk_settings& s, FrameGeometry* out,
                                  Problem* problem, double weather_drift) {
    auto fail = [&](csk_result r, csk_log_id id, const char* message) {
        if (problem) {
            problem->id = id;
            std::snprintf(problem->message, sizeof problem->message, "%s", message);
        }
        return r;
    };
    const double* cam = frame.camera_position;
    if (!std::isfinite(cam[0]) || !std::isfinite(cam[1]) || !std::isfinite(cam[2]))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_NOT_FINITE, "frame.camera_position is not finite");
    if (!all_finite(frame.view_matrix, 16))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_NOT_FINITE, "frame.view_matrix is not finite");
    if (!all_finite(frame.projection_matrix, 16))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_NOT_FINITE, "frame.projection_matrix is not finite");
    if (!all_finite(frame.sun_direction, 3))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_NOT_FINITE, "frame.sun_direction is not finite");
    if (!std::isfinite(frame.time_s))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_NOT_FINITE, "frame.time_s is not finite");

    glm::dvec3 sun(frame.sun_direction[0], frame.sun_direction[1], frame.sun_direction[2]);
    double sun_length = glm::length(sun);
    if (!(sun_length > 1e-6))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_DEGENERATE, "frame.sun_direction has zero length");

    // World-from-clip without the camera translation: rays start at the origin.
    glm::dmat4 view = to_dmat4(frame.view_matrix);
    glm::dmat3 rotation(view);
    double rotation_det = glm::determinant(rotation);
    if (!(std::fabs(rotation_det) > 1e-9) || !std::isfinite(rotation_det))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_DEGENERATE, "frame.view_matrix has a singular rotation");
    glm::dmat4 projection = to_dmat4(frame.projection_matrix);
    double projection_det = glm::determinant(projection);
    if (!(std::fabs(projection_det) > 1e-30) || !std::isfinite(projection_det))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_DEGENERATE, "frame.projection_matrix is singular");
    glm::dmat4 world_from_clip = glm::dmat4(glm::inverse(rotation)) * glm::inverse(projection);
    // Every corner of the screen must give a finite ray direction, and w must have one sign
    // at all four: w is linear across the screen, so it then cannot reach zero inside it.
    double first_w = 0.0;
    for (int corner = 0; corner < 4; ++corner) {
        glm::dvec4 ndc((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0, 0.5, 1.0);
        glm::dvec4 h = world_from_clip * ndc;
        glm::dvec3 d = glm::dvec3(h) / h.w;
        if (corner == 0) first_w = h.w;
        if (!std::isfinite(h.w) || std::fabs(h.w) < 1e-30 || !std::isfinite(glm::length(d)) ||
            glm::length(d) < 1e-30 || (h.w > 0.0) != (first_w > 0.0))
            return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_DEGENERATE,
                        "frame.projection_matrix gives no view ray somewhere on the screen");
    }
    // The ray's xyz (w has one sign) is linear across the screen, c_x x + c_y y + c_0. Where
    // it comes near zero relative to its terms, the GPU's single-precision product is all
    // rounding and the pixel's direction is noise or NaN (found by fuzz_frame: a projection
    // whose rays all lie on one line, zero at the screen centre).
    const glm::dvec3 cx(world_from_clip[0]), cy(world_from_clip[1]);
    const glm::dvec3 c0(world_from_clip * glm::dvec4(0.0, 0.0, 0.5, 1.0));
    const double term_size = glm::length(cx) + glm::length(cy) + glm::length(c0);
    if (!(shortest_over_screen(cx, cy, c0) > 1e-5 * term_size))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_DEGENERATE,
                    "frame.projection_matrix gives a zero-length view ray somewhere on the screen");

    const double radius = s.planet_radius_m;
    const double altitude = cam[1];
    if (radius + altitude < 0.5 * radius)
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_FRAME_DEGENERATE,
                    "frame.camera_position is deep inside the planet (altitude below -radius/2)");

    FrameGeometry& g = *out;
    g.world_from_clip = world_from_clip;
    g.sun = sun / sun_length;
    g.rh = radius + altitude;
    g.delta_bottom = double(s.layer_bottom_m) - altitude;
    g.delta_top = double(s.layer_top_m) - altitude;
    g.delta_ground = -altitude;

    // Noise moves with the wind; offsets wrap by each volume's tile size, in double.
    const double wind_angle = double(s.wind_direction_deg) * kPi / 180.0;
    const double period = s.world_period_m;
    const double base_tile = period / s.base_noise_tiles;
    const double detail_tile = period / s.detail_noise_tiles;
    // Fold everything into one period first, so that huge coordinates keep their digits.
    const double wind_x = wrap_period(std::sin(wind_angle) * s.wind_speed_mps * frame.time_s, period);
    const double wind_z = wrap_period(-std::cos(wind_angle) * s.wind_speed_mps * frame.time_s, period);
    const double cam_x = wrap_period(cam[0], period);
    const double cam_z = wrap_period(cam[2], period);
    g.base_offset = glm::dvec3(wrap_period(cam_x - wind_x, base_tile), wrap_period(altitude, base_tile),
                               wrap_period(cam_z - wind_z, base_tile));
    g.detail_offset = glm::dvec3(wrap_period(cam_x - wind_x, detail_tile), wrap_period(altitude, detail_tile),
                                 wrap_period(cam_z - wind_z, detail_tile));
    g.base_frequency = 1.0 / base_tile;
    g.detail_frequency = 1.0 / detail_tile;
    // The map drifts with a fraction of the wind (csk_set_weather_drift): the same wrapped
    // displacement, scaled, folded into one period again.
    const double drift_x = wrap_period(std::sin(wind_angle) * s.wind_speed_mps * weather_drift * frame.time_s, period);
    const double drift_z = wrap_period(-std::cos(wind_angle) * s.wind_speed_mps * weather_drift * frame.time_s, period);
    g.weather_offset = glm::dvec2(wrap_period(cam_x - drift_x, period), wrap_period(cam_z - drift_z, period));
    g.weather_frequency = 1.0 / period;
    // Each layer at its own place in the weather map (in double, wrapped: the first layer's
    // offset is exactly weather_offset).
    CloudLayer layers[CSK_MAX_CLOUD_LAYERS];
    g.layer_count = cloud_layers(s, layers);
    for (uint32_t k = 0; k < g.layer_count; ++k) {
        FrameGeometry::Layer& l = g.layers[k];
        l.delta_bottom = layers[k].bottom_m - altitude;
        l.delta_top = layers[k].top_m - altitude;
        l.coverage = layers[k].coverage;
        l.type = layers[k].type;
        l.number = layers[k].number;
        l.weather_offset = layers[k].weather_shift_x == 0.0 && layers[k].weather_shift_z == 0.0
                               ? g.weather_offset
                               : glm::dvec2(wrap_period(g.weather_offset.x + layers[k].weather_shift_x * period, period),
                                            wrap_period(g.weather_offset.y + layers[k].weather_shift_z * period, period));
    }
    g.cirrus_coverage = s.cirrus_coverage;
    g.cirrus_delta = double(s.cirrus_altitude_m > 0.0f ? s.cirrus_altitude_m : kDefaultCirrusAltitude) - altitude;
    return CSK_SUCCESS;
}

FrameLight frame_light(const FrameGeometry& g, const csk_settings& s) {
    FrameLight f;
    const double camera_altitude = -g.delta_ground;
    // The light of every layer is the first existing one's (the settings' first layer when
    // none exists): the sun's colour and the sky's irradiance change little between decks.
    const double delta_bottom = g.layer_count > 0 ? g.layers[0].delta_bottom : g.delta_bottom;
    const double delta_top = g.layer_count > 0 ? g.layers[0].delta_top : g.delta_top;
    const double layer_middle = camera_altitude + 0.5 * (delta_bottom + delta_top);
    f.sky = sky_light(g.sun, double(s.sun_intensity), layer_middle);
    f.sky_model = s.ambient_model == CSK_AMBIENT_MODEL_SKY;
    if (f.sky_model)
        model::csk_ambient_levels(f.sky.sky_irradiance_layer,
                                  f.sky.sun_at_ground * std::max(g.sun.y, 0.0) + f.sky.sky_irradiance_ground,
                                  double(s.ground_albedo), double(s.ambient), f.top, f.bottom);
    f.camera_radius = model::csk_atmo_camera_radius(camera_altitude);
    f.aerial_range = std::clamp(double(s.max_distance_m), 1000.0, kAerialMaxRange);
    f.aerial = s.aerial_perspective == CSK_TOGGLE_ON;
    return f;
}

csk_result setup_frame(const csk_frame& frame, const csk_settings& s, uint32_t width, uint32_t height,
                       FrameSetup* out, Problem* problem, double weather_drift, uint32_t weather_maps) {
    FrameGeometry g;
    csk_result r = compute_frame_geometry(frame, s, &g, problem, weather_drift);
    if (r != CSK_SUCCESS) return r;

    gpu::FrameUniforms& u = out->uniforms;
    u = gpu::FrameUniforms{};
    u.world_from_clip = glm::mat4(g.world_from_clip);
    out->clip_from_world = glm::inverse(g.world_from_clip);
    u.pattern = glm::uvec4(1, 0, 0, 0);
    // The layers, and their envelope (the first layer's settings when none exists).
    double envelope_bottom = g.delta_bottom, envelope_top = g.delta_top;
    for (uint32_t k = 0; k < g.layer_count; ++k) {
        const FrameGeometry::Layer& l = g.layers[k];
        envelope_bottom = k == 0 ? l.delta_bottom : std::min(envelope_bottom, l.delta_bottom);
        envelope_top = k == 0 ? l.delta_top : std::max(envelope_top, l.delta_top);
        u.layers[k] = glm::vec4(float(l.delta_bottom), float(l.delta_top), float(l.coverage), float(l.type));
        u.layer_weather[k] = glm::vec4(float(l.weather_offset.x), float(l.weather_offset.y),
                                       float(weather_map_of_layer(l.number, weather_maps)), 0.0f);
    }
    u.layer_count = glm::uvec4(g.layer_count, 0, 0, 0);
    u.cirrus = glm::vec4(float(g.cirrus_delta), float(g.cirrus_coverage), 0.0f, 0.0f);
    if (g.cirrus_coverage > 0.0) { // the temporal pass's envelope takes the sheet in
        envelope_bottom = g.layer_count > 0 ? std::min(envelope_bottom, g.cirrus_delta - 1.0) : g.cirrus_delta - 1.0;
        envelope_top = g.layer_count > 0 ? std::max(envelope_top, g.cirrus_delta + 1.0) : g.cirrus_delta + 1.0;
    }
    u.geometry = glm::vec4(float(g.rh), float(envelope_bottom), float(envelope_top), float(g.delta_ground));
    u.sun = glm::vec4(glm::vec3(g.sun), s.sun_intensity);
    u.medium = glm::vec4(s.max_distance_m, s.absorption, s.ambient, s.phase_g);
    u.base_noise = glm::vec4(glm::vec3(g.base_offset), float(g.base_frequency));
    u.detail_noise = glm::vec4(glm::vec3(g.detail_offset), float(g.detail_frequency));
    u.weather = glm::vec4(float(g.weather_offset.x), float(g.weather_offset.y), float(g.weather_frequency), s.coverage);
    u.march = glm::vec4(s.short_step_m, s.long_step_m, s.min_transmittance, s.step_angle_scale);
    u.light = glm::vec4(s.light_distance_m, s.erosion, 0.0f, light_step_growth(s));
    u.octaves = glm::vec4(s.octave_attenuation, s.octave_extinction, s.octave_eccentricity, float(s.scattering_octaves));
    const FrameLight light = frame_light(g, s);
    u.ambient_top = glm::vec4(glm::vec3(light.top), light.sky_model ? 1.0f : 0.0f);
    u.ambient_bottom = glm::vec4(glm::vec3(light.bottom), 0.0f);
    const glm::dvec3 ground_sky = light.sky.sky_irradiance_ground / model::CSK_ATMO_PI;
    u.atmosphere = glm::vec4(float(light.camera_radius), float(light.aerial_range), light.aerial ? 1.0f : 0.0f,
                             float((ground_sky.x + ground_sky.y + ground_sky.z) / 3.0));
    u.sun_color = glm::vec4(glm::vec3(light.sky.sun_at_layer), 0.0f);
    u.sun_ground = glm::vec4(glm::vec3(light.sky.sun_at_ground),
                             float(model::csk_horizon_from_nadir(light.camera_radius)));
    const glm::uvec3 seed_hash = model::csk_pcg3d(
        glm::uvec3(s.seed, uint32_t(frame.frame_index), uint32_t(frame.frame_index >> 32)));
    u.counts = glm::uvec4(s.max_steps, s.empty_samples_to_long, s.light_steps, seed_hash.x);
    u.extent = glm::uvec4(width, height, 0, 0);
    u.speed = glm::vec4(1.0f / s.far_step_distance_m, 0.0f, 0.0f, 0.0f);

    // Values beyond single precision (a camera 1e39 m up, a degenerate projection) would
    // reach the GPU as infinities: refuse them here.
    const float* words = reinterpret_cast<const float*>(&u);
    const size_t float_count = offsetof(gpu::FrameUniforms, counts) / sizeof(float);
    for (size_t i = 0; i < float_count; ++i)
        if (!std::isfinite(words[i])) {
            if (problem) {
                problem->id = CSK_LOG_ID_FRAME_DEGENERATE;
                std::snprintf(problem->message, sizeof problem->message,
                              "frame values exceed single precision on the GPU (camera too far out, or "
                              "a projection too extreme)");
            }
            return CSK_ERROR_OUT_OF_RANGE;
        }

    uint32_t flags = 0;
    // The thin high layer alone needs no march: the sky pipeline draws it (clouds.comp).
    if (g.layer_count > 0) flags |= CSK_FLAG_CLOUDS;
    if (g.layer_count > 1) flags |= CSK_FLAG_SEVERAL_LAYERS;
    if (s.long_short_steps == CSK_TOGGLE_ON) flags |= CSK_FLAG_LONG_SHORT;
    if (s.cheap_sample_first == CSK_TOGGLE_ON) flags |= CSK_FLAG_CHEAP_FIRST;
    if (s.light_detail == CSK_TOGGLE_ON) flags |= CSK_FLAG_LIGHT_DETAIL;
    if (s.jitter == CSK_TOGGLE_ON) flags |= CSK_FLAG_JITTER;
    if (s.integrator == CSK_INTEGRATOR_ANALYTIC) flags |= CSK_FLAG_ANALYTIC;
    if (s.exact_filtering == CSK_TOGGLE_ON) flags |= CSK_FLAG_EXACT_FILTER;
    // Without clouds nothing is marched: of the march's choices only the filtering of the sky's
    // tables is left, so every such frame shares one pipeline (fewer to compile).
    if (!(flags & CSK_FLAG_CLOUDS)) flags &= CSK_FLAG_EXACT_FILTER;
    out->flags = flags;
    return CSK_SUCCESS;
}

void setup_scene(const csk_frame& frame, bool composite, FrameSetup* setup) {
    // The depth the projection writes at view-space z (the camera looks along -z): compare a
    // near and a far point to tell standard from reversed Z.
    const float* p = frame.projection_matrix;
    auto depth_at = [p](double z) { return (double(p[10]) * z + double(p[14])) / (double(p[11]) * z + double(p[15])); };
    const bool reversed = depth_at(-1000.0) < depth_at(-10.0);
    setup->uniforms.scene = glm::vec4(reversed ? 0.0f : 1.0f, reversed ? -1.0f : 1.0f, composite ? 1.0f : 0.0f, 0.0f);
    setup->flags |= CSK_FLAG_SCENE;
}

namespace {

// Whether the last frame's history may be used for this one.
bool history_valid(const csk_frame& frame, const csk_settings& s, bool usable, const TemporalHistory& h) {
    const glm::dvec3 camera(frame.camera_position[0], frame.camera_position[1], frame.camera_position[2]);
    const bool cut = (frame.flags & CSK_FRAME_RESET_HISTORY) != 0;
    return usable && !cut && h.has_previous && h.prev_seed == s.seed &&
           glm::length(camera - h.prev_camera) <= kHistoryMaxMove &&
           std::fabs(frame.time_s - h.prev_time) <= kHistoryMaxTimeJump;
}

} // namespace

uint32_t temporal_block(const csk_frame& frame, const csk_settings& s, uint32_t block, bool usable,
                        const TemporalHistory& history, const FrameSetup& setup) {
    // A fast turn moves the image by pixels a frame, and a pixel marched once per 16 frames
    // then shows little but its neighbours' estimate: while the turn alone moves the image by
    // more than a pixel a frame, march one pixel in 2x2 instead.
    if (history_valid(frame, s, usable, history) && block > 2) {
        const glm::dmat4 world_from_clip = glm::inverse(setup.clip_from_world);
        double moved = 0.0;
        const double points[5][2] = {{0.0, 0.0}, {-0.9, -0.9}, {0.9, -0.9}, {-0.9, 0.9}, {0.9, 0.9}};
        for (const auto& ndc : points) {
            const glm::dvec4 on_ray = world_from_clip * glm::dvec4(ndc[0], ndc[1], 0.5, 1.0);
            const glm::dvec3 dir = glm::dvec3(on_ray) / on_ray.w;
            const glm::dvec4 prev = history.prev_clip_from_world * glm::dvec4(dir, 0.0);
            if (!(prev.w > 0.0)) {
                moved = 1e9;
                break;
            }
            const double dx = (prev.x / prev.w - ndc[0]) * 0.5 * setup.uniforms.extent.x;
            const double dy = (prev.y / prev.w - ndc[1]) * 0.5 * setup.uniforms.extent.y;
            moved = std::max(moved, std::sqrt(dx * dx + dy * dy));
        }
        if (moved > 1.0) block = 2;
    }
    return block;
}

void setup_temporal(const csk_frame& frame, const csk_settings& s, uint32_t block, bool usable,
                    TemporalHistory* h, FrameSetup* setup) {
    // Interleaved (Bayer) order: consecutive frames march pixels far apart in the block.
    static const uint8_t kBayer2[4] = {0, 2, 3, 1};
    static const uint8_t kBayer4[16] = {0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5};
    const glm::dvec3 camera(frame.camera_position[0], frame.camera_position[1], frame.camera_position[2]);
    const bool valid = history_valid(frame, s, usable, *h);
    if (!valid) h->frames_since_reset = 0;

    const uint32_t cells = block * block;
    const uint32_t phase = uint32_t(h->frames_since_reset % cells);
    uint32_t index = 0;
    for (uint32_t i = 0; i < cells; ++i)
        if ((block == 2 ? kBayer2[i] : kBayer4[i]) == phase) index = i;
    gpu::FrameUniforms& u = setup->uniforms;
    const bool resolution = s.temporal_pattern == CSK_TEMPORAL_PATTERN_HALF_RESOLUTION ||
                            s.temporal_pattern == CSK_TEMPORAL_PATTERN_QUARTER_RESOLUTION;
    u.pattern = resolution ? glm::uvec4(block, 0, 0, 1) : glm::uvec4(block, index % block, index / block, 0);
    u.extent.z = (u.extent.x + block - 1) / block;
    u.extent.w = (u.extent.y + block - 1) / block;

    // A point that is at p (relative to this camera) now was at p - wind * dt, which the last
    // camera saw at p + (camera - last camera) - wind * dt.
    const double wind_angle = double(s.wind_direction_deg) * kPi / 180.0;
    const glm::dvec3 wind(std::sin(wind_angle) * s.wind_speed_mps, 0.0, -std::cos(wind_angle) * s.wind_speed_mps);
    const glm::dvec3 shift = valid ? camera - h->prev_camera - wind * (frame.time_s - h->prev_time) : glm::dvec3(0.0);
    glm::dmat4 translate(1.0);
    translate[3] = glm::dvec4(shift, 1.0);
    u.prev_clip_from_world = glm::mat4(h->prev_clip_from_world * translate);

    // Each pixel's n-th own sample gets weight 1/n (counted per pixel on the GPU), down to
    // this floor, so a still camera averages its samples.
    const double weight = s.temporal_new_weight;
    const double jitter = std::fmod(0.5 + 0.6180339887498949 * double(h->frames_since_reset % 1000003), 1.0);
    u.temporal = glm::vec4(float(weight), valid ? 1.0f : 0.0f, 1.25f, float(jitter));

    h->has_previous = true;
    h->prev_clip_from_world = setup->clip_from_world;
    h->prev_camera = camera;
    h->prev_time = frame.time_s;
    h->prev_seed = s.seed;
    h->frames_since_reset += 1;
}

} // namespace csk
