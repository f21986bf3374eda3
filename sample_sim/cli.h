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
    bool vsync = true; // --no-vsync: present as fast as frames come (windowed)
    int view = 0;      // --view cockpit|chase|free: the windowed pilot's first camera (0, 1, 2)
    bool help = false;
    bool list_presets = false;
    bool list_params = false;
    bool validation = false; // --validation: Khronos validation layer; any message fails the run
    bool reference = false;  // --reference: the CPU reference renderer instead of the GPU
    uint32_t threads = 0;    // --threads: CPU threads of the reference renderer, 0 = all
    float reference_step_m = 0.0f;       // --reference-step: its view-ray step (0: the library's 8 m)
    float reference_light_step_m = 0.0f; // --reference-light-step: its light-ray step (0: 12 m)
    // --reference-terms, --reference-column-incidence, --reference-column-sky-dimming: the
    // reference's csk_reference_lighting (0: every term, the presets' models).
    uint32_t reference_terms = 0;
    float reference_column_incidence = 0.0f;
    float reference_column_sky_dimming = 0.0f;
    // --export-density PATH.vol: the density field of the last frame's world over --box
    // (world space, metres: min x,y,z then max x,y,z) at --voxel metres, as a Mitsuba 3
    // grid volume, sampled by the CPU reference at voxel centres; no image is rendered.
    std::string export_density;
    std::array<double, 6> export_box{};
    bool export_box_given = false;
    double export_voxel_m = 10.0;
    host::FrameRequest request;
    csk_settings settings{}; // the preset with every --set applied, validated
    std::string preset_name = "high";
    std::vector<std::string> outputs; // --out, repeatable: .exr or .png
    std::string stats_path;
    // --exposure: PNG radiance multiplier. 0.3 shows the physically based sky (about 1.5 at
    // the horizon for sun_intensity 20) and sunlit cloud (up to about 5) without clipping most.
    double exposure = 0.3;
    uint32_t frames_in_flight = 2;
    std::string device_filter;
    // --scene: "default" (the embedded scene), "none" (sky and clouds only), or a .gltf/.glb.
    std::string scene = "default";
    // Where the scene is placed (scene::place_scene): --scene-scale S (uniform, about the
    // world origin), --scene-ground (its lowest point on the ground, y = 0), then
    // --scene-offset X,Y,Z (metres).
    double scene_scale = 1.0;
    bool scene_on_ground = false;
    // --cloud-shadows on|off: cloudsky's cloud shadow map (csk_vk_cloud_shadow) lights the
    // scene and the planet ground (on by default).
    bool cloud_shadows = true;
    std::array<double, 3> scene_offset{0.0, 0.0, 0.0};
    // --weather: "default" (the seed's weather), or a .png/.exr weather image (R coverage, B
    // type), resampled to the map.
    std::string weather = "default";
    // --metar: a METAR report; its layer, wind and coverage are applied to `settings` (before
    // any --set, which may override them) and its weather map to `metar_texels`.
    std::string metar;
    bool metar_given = false; // --metar "" is a malformed report, not no report
    std::vector<uint8_t> metar_texels; // kWeatherMapSize^2 RGBA8 when --metar was given
    float weather_drift = 0.0f;        // --weather-drift: the map moves with this fraction of the wind
    // --flight: "default" (the embedded flight) or a .json file, loaded by main (exit status
    // 2 when it does not parse); empty: none. With a flight and no --frames, the whole flight.
    std::string flight;
    bool frames_given = false;
    // --out-sequence DIR: every frame of the run as DIR/frame_NNNNN.png.
    std::string out_sequence;
};

// The weather map size cloudsky-sim creates its context with (the library's default).
constexpr uint32_t kWeatherMapSize = 512;

enum class ParseStatus { Ok, BadArguments };

// Fills `options` from argv. On BadArguments, `error` names the argument and says why.
ParseStatus parse_command_line(int argc, const char* const* argv, Options* options, std::string* error);

// Text for --help, --list-presets and --list-params.
std::string usage_text();
std::string presets_text();
std::string params_text();

} // namespace sim
