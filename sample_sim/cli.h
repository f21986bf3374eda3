// cloudsky-sim's command line (a contract that scripts rely on: extend, never rename).
// Parsing is pure: no GPU, no output; fuzzed and unit-tested.
#pragma once

#include "host/cloud_session.h"

#include <cloudsky/cloudsky.h>

#include <string>
#include <utility>
#include <vector>

namespace sim {

struct Options {
    bool headless = false;
    bool help = false;
    bool list_presets = false;
    bool list_params = false;
    bool validation = false; // --validation: Khronos validation layer; any message fails the run
    bool reference = false;  // --reference: the CPU reference renderer instead of the GPU
    uint32_t threads = 0;    // --threads: CPU threads of the reference renderer, 0 = all
    host::FrameRequest request;
    csk_settings settings{}; // the preset with every --set applied, validated
    std::string preset_name = "high";
    std::vector<std::string> outputs; // --out, repeatable: .exr or .png
    std::string stats_path;
    double exposure = 1.0;
    uint32_t frames_in_flight = 2;
    std::string device_filter;
    // --scene: "default" (the embedded scene), "none" (sky and clouds only), or a .gltf/.glb.
    std::string scene = "default";
};

enum class ParseStatus { Ok, BadArguments };

// Fills `options` from argv. On BadArguments, `error` names the argument and says why.
ParseStatus parse_command_line(int argc, const char* const* argv, Options* options, std::string* error);

// Text for --help, --list-presets and --list-params.
std::string usage_text();
std::string presets_text();
std::string params_text();

} // namespace sim
