// The presets: each a complete parameter set. docs/presets.md explains every choice, and
// for `paper` which section of Loboda et al. 2025 it comes from.
#include "presets.h"

namespace csk {
namespace {

// The look and the world, shared by every preset but `paper`'s layer and planet.
void fill_common(csk_settings& s) {
    s.coverage = 1.0f;
    s.absorption = 0.02f;
    s.erosion = 0.35f;
    s.sun_intensity = 20.0f;
    s.phase_g = 0.5f;
    s.layer_bottom_m = 1500.0f;
    s.layer_top_m = 4000.0f;
    s.wind_speed_mps = 10.0f;
    s.wind_direction_deg = 90.0f;
    s.seed = 0;
    s.planet_radius_m = 6371000.0f;
    s.world_period_m = 65536.0f;
    s.base_noise_tiles = 16;    // 4096 m per tile: 32 m texels
    s.detail_noise_tiles = 128; // 512 m per tile: 16 m texels
    s.light_distance_m = 1200.0f;
    s.max_distance_m = 150000.0f;
    s.integrator = CSK_INTEGRATOR_ANALYTIC;
    s.long_short_steps = CSK_TOGGLE_ON;
    s.cheap_sample_first = CSK_TOGGLE_ON;
    s.exact_filtering = CSK_TOGGLE_OFF;
    s.debug_output = CSK_DEBUG_OUTPUT_NONE;
    s.temporal_pattern = CSK_TEMPORAL_PATTERN_SIXTEENTH;
    s.temporal_new_weight = 0.1f;
    // Lighting: fitted to Mitsuba 3's multiple scattering of the same density
    // (bench/truth/truth.py, docs/lighting.md).
    s.ambient = 1.0f; // the sky's light as drawn
    s.ambient_model = CSK_AMBIENT_MODEL_SKY;
    s.ground_albedo = 0.15f;
    s.scattering_octaves = 4;
    s.octave_attenuation = 1.0f;
    s.octave_extinction = 0.15f;
    s.octave_eccentricity = 0.35f;
    s.aerial_perspective = CSK_TOGGLE_ON;
    s.far_step_distance_m = 1e7f; // no far field: every step as long as near the camera
    s.march_segments = 1;
}

struct QualityRow {
    float short_step_m, long_step_m;
    uint32_t empty_samples_to_long;
    float step_angle_scale, min_transmittance;
    uint32_t max_steps, light_steps;
    csk_toggle long_short, light_detail, jitter;
};

void fill_quality(csk_settings& s, const QualityRow& q) {
    s.short_step_m = q.short_step_m;
    s.long_step_m = q.long_step_m;
    s.empty_samples_to_long = q.empty_samples_to_long;
    s.step_angle_scale = q.step_angle_scale;
    s.min_transmittance = q.min_transmittance;
    s.max_steps = q.max_steps;
    s.light_steps = q.light_steps;
    s.long_short_steps = q.long_short;
    s.light_detail = q.light_detail;
    s.jitter = q.jitter;
}

} // namespace

csk_preset resolve_preset(csk_preset preset) {
    return preset == CSK_PRESET_DEFAULT ? CSK_PRESET_HIGH : preset;
}

bool preset_values(csk_preset preset, csk_settings* out) {
    preset = resolve_preset(preset);
    if (preset < CSK_PRESET_REFERENCE || preset > CSK_PRESET_PAPER) return false;
    csk_settings s{};
    s.type = CSK_STRUCTURE_TYPE_SETTINGS;
    s.preset = preset;
    fill_common(s);
    const csk_toggle on = CSK_TOGGLE_ON, off = CSK_TOGGLE_OFF;
    switch (preset) {
    case CSK_PRESET_REFERENCE: // fine uniform steps, no shortcuts that change the result
        fill_quality(s, {10.0f, 10.0f, 8, 1.0f, 1e-4f, 40000, 48, off, on, off});
        // The sampler's filter weights have 8 bits: a bias of up to 0.015 in the opacity
        // of thin cloud seen at the horizon (docs/validation.md).
        s.exact_filtering = on;
        s.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF; // each frame stands alone
        break;
    case CSK_PRESET_ULTRA:
        fill_quality(s, {40.0f, 160.0f, 6, 2.0f, 0.005f, 768, 8, on, on, on});
        s.temporal_pattern = CSK_TEMPORAL_PATTERN_QUARTER;
        s.far_step_distance_m = 80000.0f;
        break;
    case CSK_PRESET_HIGH:
        fill_quality(s, {60.0f, 240.0f, 5, 3.0f, 0.01f, 384, 6, on, on, on});
        // Long steps beyond 50 km grow with the distance: at 160x90 (lavapipe, 32 frames) the
        // horizon views' critical path 29-32% shorter for at most +0.2% of cloud error (from
        // 30 km: 37-46% shorter for up to +1.5%); docs/cost-model.md.
        s.far_step_distance_m = 50000.0f;
        // Whole rays (0.5): on an H200 at 2560x1440 the march of 0.5 takes 0.61-1.05 ms with
        // whole rays against 1.00-1.48 ms with four parts a ray (7.5 ms on paper_view_level),
        // at the same error (1920x1080: within 0.04%); bench/results/h200/whole_rays_*. 0.4's
        // four parts were faster on an H100 with 0.4's shader (docs/benchmarks.md).
        s.march_segments = 1;
        break;
    case CSK_PRESET_MEDIUM:
        fill_quality(s, {90.0f, 320.0f, 4, 3.0f, 0.02f, 256, 5, on, on, on});
        s.far_step_distance_m = 40000.0f;
        break;
    case CSK_PRESET_LOW:
        fill_quality(s, {140.0f, 480.0f, 3, 4.0f, 0.04f, 160, 4, on, on, on});
        s.far_step_distance_m = 30000.0f;
        break;
    case CSK_PRESET_PAPER:
        // Section 4: "all cloud examples were rendered using a cloud layer thickness of
        // 15 km"; section 3.2: long/short steps, empty-sample counter, angle-scaled steps,
        // cheap-then-expensive samples; section 3.1: equations 3-4 (rectangle rule), march
        // until transmittance reaches (nearly) 0; no temporal reuse, full resolution; the
        // paper's slab is flat (the infinite-radius limit).
        s.layer_top_m = s.layer_bottom_m + 15000.0f;
        s.planet_radius_m = 1e12f;
        s.integrator = CSK_INTEGRATOR_PAPER;
        fill_quality(s, {50.0f, 200.0f, 5, 2.0f, 1e-3f, 1024, 6, on, on, off});
        s.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF;
        // Equations 1-2: single scattering and a constant ambient term.
        s.scattering_octaves = 1;
        s.ambient_model = CSK_AMBIENT_MODEL_PAPER;
        s.ambient = 1.2f;
        s.aerial_perspective = CSK_TOGGLE_OFF;
        break;
    default:
        return false;
    }
    *out = s;
    return true;
}

const char* preset_name(csk_preset preset) {
    switch (resolve_preset(preset)) {
    case CSK_PRESET_REFERENCE: return "reference";
    case CSK_PRESET_ULTRA: return "ultra";
    case CSK_PRESET_HIGH: return "high";
    case CSK_PRESET_MEDIUM: return "medium";
    case CSK_PRESET_LOW: return "low";
    case CSK_PRESET_PAPER: return "paper";
    default: return nullptr;
    }
}

} // namespace csk
