// The sample's weather inputs: weather images (--weather) and METAR reports (--metar), turned
// into a whole weather map for csk_update_weather. Pure CPU; the CLI tests and the fuzzers
// use it too.
#pragma once

#include <cloudsky/cloudsky.h>

#include <cstdint>
#include <string>
#include <vector>

namespace sim {

// Reads PATH.png or PATH.exr as a weather image (R coverage 0..1, B cloud type 0..1, G
// reserved; any size; an EXR without B has type 0.5) and resamples it, bilinearly and
// periodically, to map_size x map_size RGBA8 texels (4 bytes each, rows of +Z). false, with
// `error` naming the file and what is wrong (not an image, NaN or out-of-range texels).
bool load_weather_image(const std::string& path, uint32_t map_size, std::vector<uint8_t>* texels, std::string* error);

// Parses `report` and applies it (cloudsky_metar.h): fills `settings` (layer, wind, coverage)
// and a map_size^2 RGBA8 map. false with `error` on a malformed report.
bool weather_from_metar(const std::string& report, uint32_t map_size, csk_settings* settings,
                        std::vector<uint8_t>* texels, std::string* error);

} // namespace sim
