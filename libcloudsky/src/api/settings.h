// Settings validation shared by the C API and the context.
#pragma once

#include <cloudsky/cloudsky.h>

namespace csk {

// The first problem found, for the log and for csk_settings_validate's message.
struct Problem {
    csk_log_id id = CSK_LOG_ID_NONE;
    char message[256] = "";
};

// Checks every field; on success writes the effective values (zeros of [0 = preset]
// fields replaced by the preset's values, enums resolved) to `effective` if non-null.
csk_result validate_settings(const csk_settings* in, csk_settings* effective, Problem* problem);

// True for the partial-zero trap: a struct with some [look] fields set and neither sun nor
// ambient light (a zeroed struct filled in part), which renders a black sky. The context
// warns (CSK_LOG_ID_SETTINGS_LOOK_PARTIAL); the settings are valid all the same.
bool look_partially_zeroed(const csk_settings& in);
constexpr const char* kLookPartiallyZeroed =
    "%s: sun_intensity and ambient are 0 while other [look] fields are set: the clouds and sky get no light "
    "(a zeroed csk_settings filled in part? CSK_SETTINGS_INIT(preset) keeps the preset's look)";

// One volumetric cloud layer of effective settings (the first, then layer2..layer4 that
// exist): altitudes (m), the coverage multiplier, the cloud type replacing the map's (< 0:
// the map's, the first layer), and the offset of its weather, in world periods.
struct CloudLayer {
    double bottom_m = 0.0, top_m = 0.0, coverage = 0.0, type = -1.0;
    double weather_shift_x = 0.0, weather_shift_z = 0.0;
    uint32_t number = 1; // which of the settings' layers: 1 (layer_*) .. 4 (layer4_*)
};
// The weather map (0-based array layer of the weather images) that layer `number` (1..4)
// reads in a context of `map_count` maps (csk_vk_layer_weather_create_info).
inline uint32_t weather_map_of_layer(uint32_t number, uint32_t map_count) {
    return number <= map_count ? number - 1 : 0;
}

// The layers of `effective` that exist (coverage > 0), the first layer first; their count.
uint32_t cloud_layers(const csk_settings& effective, CloudLayer out[CSK_MAX_CLOUD_LAYERS]);

} // namespace csk
