// Writing frames: OpenEXR with the channel contract of cloudsky-sim, and tone-mapped PNG.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sim {

// EXR channels (a contract): R,G,B final linear HDR; cloud.R, cloud.G, cloud.B premultiplied
// cloud radiance; cloud.A = 1 - cloud transmittance; Z metres to the scene surface (+inf
// where none). All 32-bit float. Returns false and fills `error` on failure.
bool write_exr(const std::string& path, uint32_t width, uint32_t height, const std::vector<float>& color_rgba,
               const std::vector<float>& cloud_rgba, const std::vector<float>& depth, std::string* error);

// An EXR read back: every channel as 32-bit float, row-major, top row first.
struct ExrImage {
    uint32_t width = 0, height = 0;
    std::map<std::string, std::vector<float>> channels;
};

// Reads every channel of an EXR file (the tests read cloudsky-sim's output with it). false
// with `error` naming the file on failure.
bool read_exr(const std::string& path, ExrImage* out, std::string* error);

// sRGB PNG of the colour, exposure-scaled and ACES-tone-mapped.
bool write_png(const std::string& path, uint32_t width, uint32_t height, const std::vector<float>& color_rgba,
               double exposure, std::string* error);

// The tone map used for PNGs (exposure-scaled linear radiance to display sRGB, 0..1).
float tone_map_channel(float linear, double exposure);

} // namespace sim
