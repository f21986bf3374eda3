#include "cli.h"

#include "weather_io.h"

#include <cloudsky/cloudsky_reference.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace sim {
namespace {

// A whole-string, finite number.
bool parse_number(const char* text, double* out) {
    if (!text || !*text) return false;
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(text, &end);
    if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v)) return false;
    *out = v;
    return true;
}

// `count` comma-separated finite numbers, nothing else.
bool parse_numbers(const char* text, double* out, size_t count) {
    const std::string s(text ? text : "");
    size_t start = 0;
    for (size_t k = 0; k < count; ++k) {
        const size_t comma = s.find(',', start);
        const bool last = k + 1 == count;
        if (last != (comma == std::string::npos)) return false;
        const std::string part = s.substr(start, last ? std::string::npos : comma - start);
        if (!parse_number(part.c_str(), &out[k])) return false;
        start = comma + 1;
    }
    return true;
}

bool parse_triple(const char* text, std::array<double, 3>* out) {
    return parse_numbers(text, out->data(), 3);
}

bool ends_with(const std::string& s, const char* suffix) {
    const size_t n = std::strlen(suffix);
    return s.size() > n && s.compare(s.size() - n, n, suffix) == 0;
}

// Enum parameters also take their names: on/off/default, paper/analytic, preset names.
bool parse_param_value(const char* name, const char* text, double* out) {
    if (parse_number(text, out)) return true;
    const std::string v(text ? text : "");
    if (v == "default") { *out = 0; return true; }
    if (std::strcmp(name, "integrator") == 0) {
        if (v == "paper") { *out = CSK_INTEGRATOR_PAPER; return true; }
        if (v == "analytic") { *out = CSK_INTEGRATOR_ANALYTIC; return true; }
        return false;
    }
    if (std::strcmp(name, "preset") == 0) {
        csk_preset p;
        if (csk_preset_from_name(v.c_str(), &p) != CSK_SUCCESS) return false;
        *out = p;
        return true;
    }
    uint32_t index;
    csk_param_info info{};
    if (csk_param_find(name, &index) == CSK_SUCCESS && csk_param_get_info(index, &info) == CSK_SUCCESS &&
        info.kind == CSK_PARAM_KIND_ENUM) {
        if (v == "off") { *out = CSK_TOGGLE_OFF; return true; }
        if (v == "on") { *out = CSK_TOGGLE_ON; return true; }
    }
    return false;
}

} // namespace

ParseStatus parse_command_line(int argc, const char* const* argv, Options* o, std::string* error) {
    *o = Options{};
    o->request.width = 1280;
    o->request.height = 720;
    o->request.camera = {0.0, 350.0, 0.0};
    o->request.pose = {0.0, 8.0, 60.0};
    o->request.sun_azimuth_deg = 35.0;
    o->request.sun_elevation_deg = 25.0;
    std::vector<std::pair<std::string, std::string>> sets;

    auto bad = [&](const std::string& message) {
        *error = message;
        return ParseStatus::BadArguments;
    };
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i] ? argv[i] : "";
        const bool has_value = i + 1 < argc && argv[i + 1];
        const char* value = has_value ? argv[i + 1] : nullptr;
        auto need_value = [&]() { return has_value; };
        auto number = [&](double lo, double hi, double* out) -> bool {
            double v;
            if (!need_value() || !parse_number(value, &v) || v < lo || v > hi) return false;
            *out = v;
            ++i;
            return true;
        };
        double v = 0.0;
        if (arg == "--no-vsync") {
            o->vsync = false;
        } else if (arg == "--headless") {
            o->headless = true;
        } else if (arg == "--help" || arg == "-h") {
            o->help = true;
        } else if (arg == "--list-presets") {
            o->list_presets = true;
        } else if (arg == "--list-params") {
            o->list_params = true;
        } else if (arg == "--validation") {
            o->validation = true;
        } else if (arg == "--reference") {
            o->reference = true;
        } else if (arg == "--threads") {
            if (!number(0, 256, &v) || v != std::floor(v)) return bad("--threads needs a whole number in 0..256");
            o->threads = uint32_t(v);
        } else if (arg == "--reference-step" || arg == "--reference-light-step") {
            if (!number(0.05, 100, &v)) return bad(arg + " needs a step in 0.05..100 m");
            (arg == "--reference-step" ? o->reference_step_m : o->reference_light_step_m) = float(v);
        } else if (arg == "--reference-terms") {
            if (!need_value()) return bad("--reference-terms needs sun, ambient or all");
            const std::string terms = value;
            if (terms == "sun") o->reference_terms = CSK_REFERENCE_TERM_SUN;
            else if (terms == "ambient") o->reference_terms = CSK_REFERENCE_TERM_AMBIENT;
            else if (terms == "all") o->reference_terms = 0;
            else return bad("--reference-terms needs sun, ambient or all, not '" + terms + "'");
            ++i;
        } else if (arg == "--reference-column-incidence") {
            if (has_value && std::strcmp(value, "off") == 0) {
                o->reference_column_incidence = CSK_REFERENCE_COLUMN_INCIDENCE_OFF;
                ++i;
            } else if (!number(0, 4, &v)) {
                return bad("--reference-column-incidence needs an exponent in 0..4 or off");
            } else {
                o->reference_column_incidence = float(v);
            }
        } else if (arg == "--reference-column-sky-dimming") {
            if (!number(0, 10, &v)) return bad("--reference-column-sky-dimming needs a factor in 0..10");
            o->reference_column_sky_dimming = float(v);
        } else if (arg == "--export-density") {
            if (!need_value() || !ends_with(value, ".vol")) return bad("--export-density needs a path ending in .vol");
            o->export_density = value;
            ++i;
        } else if (arg == "--box") {
            if (!need_value() || !parse_numbers(value, o->export_box.data(), 6))
                return bad("--box needs X0,Y0,Z0,X1,Y1,Z1: six finite numbers in metres");
            for (int k = 0; k < 3; ++k)
                if (!(o->export_box[size_t(k + 3)] > o->export_box[size_t(k)]) || std::fabs(o->export_box[size_t(k)]) > 1e15 ||
                    std::fabs(o->export_box[size_t(k + 3)]) > 1e15)
                    return bad("--box: each maximum must be above its minimum, all within +-1e15 m");
            o->export_box_given = true;
            ++i;
        } else if (arg == "--voxel") {
            if (!number(0.01, 1e5, &v)) return bad("--voxel needs a voxel size in 0.01..1e5 m");
            o->export_voxel_m = v;
        } else if (arg == "--width" || arg == "--height") {
            if (!number(1, 16384, &v) || v != std::floor(v))
                return bad(arg + " needs a whole number of pixels in 1..16384");
            (arg == "--width" ? o->request.width : o->request.height) = uint32_t(v);
        } else if (arg == "--frames") {
            if (!number(1, 1e6, &v) || v != std::floor(v)) return bad("--frames needs a whole number in 1..1000000");
            o->request.frames = uint32_t(v);
            o->frames_given = true;
        } else if (arg == "--frames-in-flight") {
            if (!number(1, 8, &v) || v != std::floor(v)) return bad("--frames-in-flight needs a whole number in 1..8");
            o->frames_in_flight = uint32_t(v);
        } else if (arg == "--fps") {
            if (!number(1e-3, 1e6, &v)) return bad("--fps needs a number of frames per second in 0.001..1e6");
            o->request.fps = v;
        } else if (arg == "--time") {
            if (!number(-1e15, 1e15, &v)) return bad("--time needs a finite number of seconds");
            o->request.time_s = v;
        } else if (arg == "--yaw") {
            if (!number(-1e6, 1e6, &v)) return bad("--yaw needs a finite angle in degrees");
            o->request.pose.yaw_deg = v;
        } else if (arg == "--pitch") {
            if (!number(-90, 90, &v)) return bad("--pitch needs an angle in -90..90 degrees");
            o->request.pose.pitch_deg = v;
        } else if (arg == "--fov") {
            if (!number(0.01, 179, &v)) return bad("--fov needs a vertical field of view in 0.01..179 degrees");
            o->request.pose.fov_y_deg = v;
        } else if (arg == "--sun-azimuth") {
            if (!number(-1e6, 1e6, &v)) return bad("--sun-azimuth needs a finite angle in degrees");
            o->request.sun_azimuth_deg = v;
        } else if (arg == "--sun-elevation") {
            if (!number(-90, 90, &v)) return bad("--sun-elevation needs an angle in -90..90 degrees");
            o->request.sun_elevation_deg = v;
        } else if (arg == "--exposure") {
            if (!number(1e-6, 1e6, &v)) return bad("--exposure needs a positive multiplier");
            o->exposure = v;
        } else if (arg == "--camera" || arg == "--velocity") {
            std::array<double, 3> xyz{};
            if (!need_value() || !parse_triple(value, &xyz))
                return bad(arg + " needs X,Y,Z: three finite numbers in metres" + (arg == "--velocity" ? " per second" : ""));
            for (double c : xyz)
                if (std::fabs(c) > 1e15) return bad(arg + " components must be within +-1e15");
            (arg == "--camera" ? o->request.camera : o->request.velocity) = xyz;
            ++i;
        } else if (arg == "--preset") {
            csk_preset p;
            if (!need_value() || csk_preset_from_name(value, &p) != CSK_SUCCESS)
                return bad("--preset needs one of: reference, ultra, high, medium, low, paper");
            o->preset_name = value;
            ++i;
        } else if (arg == "--set") {
            if (!need_value()) return bad("--set needs NAME=VALUE");
            const std::string kv = value;
            const size_t eq = kv.find('=');
            if (eq == std::string::npos || eq == 0) return bad("--set " + kv + ": expected NAME=VALUE");
            sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
            ++i;
        } else if (arg == "--out") {
            if (!need_value()) return bad("--out needs a path ending in .exr or .png");
            const std::string path = value;
            if (!ends_with(path, ".exr") && !ends_with(path, ".png"))
                return bad("--out " + path + ": the path must end in .exr or .png");
            o->outputs.push_back(path);
            ++i;
        } else if (arg == "--stats") {
            if (!need_value() || !ends_with(value, ".json")) return bad("--stats needs a path ending in .json");
            o->stats_path = value;
            ++i;
        } else if (arg == "--scene") {
            if (!need_value()) return bad("--scene needs PATH.gltf, PATH.glb, default or none");
            const std::string scene = value;
            if (scene != "none" && scene != "default" && !ends_with(scene, ".gltf") && !ends_with(scene, ".glb"))
                return bad("--scene " + scene + ": give a path ending in .gltf or .glb, default or none");
            o->scene = scene;
            ++i;
        } else if (arg == "--scene-offset") {
            if (!need_value() || !parse_triple(value, &o->scene_offset) ||
                std::fabs(o->scene_offset[0]) > 1e8 || std::fabs(o->scene_offset[1]) > 1e8 ||
                std::fabs(o->scene_offset[2]) > 1e8)
                return bad("--scene-offset needs X,Y,Z: three finite numbers of metres, each within 1e8");
            ++i;
        } else if (arg == "--scene-scale") {
            if (!need_value() || !parse_number(value, &o->scene_scale) || !(o->scene_scale > 0.0) ||
                o->scene_scale > 1e6)
                return bad("--scene-scale needs a number above 0, at most 1e6");
            ++i;
        } else if (arg == "--scene-ground") {
            o->scene_on_ground = true;
        } else if (arg == "--cloud-shadows") {
            if (!need_value() || (std::string(value) != "on" && std::string(value) != "off"))
                return bad("--cloud-shadows needs on or off");
            o->cloud_shadows = std::string(value) == "on";
            ++i;
        } else if (arg == "--view") {
            if (!need_value()) return bad("--view needs cockpit, chase or free");
            const std::string view = value;
            if (view != "cockpit" && view != "chase" && view != "free")
                return bad("--view " + view + ": give cockpit, chase or free");
            o->view = view == "cockpit" ? 0 : view == "chase" ? 1 : 2;
            ++i;
        } else if (arg == "--flight") {
            if (!need_value()) return bad("--flight needs PATH.json or default");
            const std::string flight = value;
            if (flight != "default" && !ends_with(flight, ".json"))
                return bad("--flight " + flight + ": give a path ending in .json, or default");
            o->flight = flight;
            ++i;
        } else if (arg == "--out-sequence") {
            if (!need_value()) return bad("--out-sequence needs a directory");
            o->out_sequence = value;
            ++i;
        } else if (arg == "--weather") {
            if (!need_value()) return bad("--weather needs PATH.png, PATH.exr or default");
            const std::string weather = value;
            if (weather != "default" && !ends_with(weather, ".png") && !ends_with(weather, ".exr"))
                return bad("--weather " + weather + ": give a path ending in .png or .exr, or default");
            o->weather = weather;
            ++i;
        } else if (arg == "--metar") {
            if (!need_value()) return bad("--metar needs a report, e.g. \"EGLL 151250Z 24012KT 9999 SCT025 12/08 Q1012\"");
            o->metar = value;
            o->metar_given = true;
            ++i;
        } else if (arg == "--weather-drift") {
            if (!number(0, 4, &v)) return bad("--weather-drift needs a fraction of the wind speed in 0..4");
            o->weather_drift = float(v);
        } else if (arg == "--device") {
            if (!need_value()) return bad("--device needs a substring of the device name");
            o->device_filter = value;
            ++i;
        } else {
            return bad("unknown argument '" + arg + "' (see --help)");
        }
    }

    csk_preset preset;
    csk_preset_from_name(o->preset_name.c_str(), &preset);
    csk_settings_default(preset, &o->settings);
    if (o->metar_given) {
        if (o->weather != "default") return bad("--weather and --metar both give the weather map: choose one");
        std::string metar_error;
        if (!weather_from_metar(o->metar, kWeatherMapSize, &o->settings, &o->metar_texels, &metar_error))
            return bad("--metar: " + metar_error);
    }
    for (const auto& [name, text] : sets) {
        uint32_t index;
        if (csk_param_find(name.c_str(), &index) != CSK_SUCCESS)
            return bad("--set " + name + "=" + text + ": no parameter '" + name + "' (see --list-params)");
        double value;
        if (!parse_param_value(name.c_str(), text.c_str(), &value) ||
            csk_param_set(&o->settings, index, value) != CSK_SUCCESS)
            return bad("--set " + name + "=" + text + ": '" + text + "' is not a valid value (see --list-params)");
    }
    const char* message = nullptr;
    csk_settings effective;
    if (csk_settings_validate(&o->settings, &effective, &message) != CSK_SUCCESS)
        return bad(std::string("--set: ") + message + " (see --list-params)");
    o->settings = effective;
    return ParseStatus::Ok;
}

std::string usage_text() {
    return "usage: cloudsky-sim [--headless] [options]\n"
           "  (no --headless)             a window: fly with W/S throttle, arrows pitch and roll, A/D rudder,\n"
           "                              C camera (cockpit, chase, free), F12 screenshot (PNG + EXR), Esc quit;\n"
           "                              --frames N presents N frames and exits, --out then writes the last\n"
           "  --no-vsync                  windowed: present without waiting for the display\n"
           "  --view cockpit|chase|free   windowed: the pilot's first camera (C cycles them)\n"
           "  --width W --height H        output size in pixels (default 1280x720)\n"
           "  --frames N --fps F          render N frames at F frames per second, write the last\n"
           "  --frames-in-flight N        frames the host keeps in flight (default 2)\n"
           "  --time SECONDS              simulation time of frame 0\n"
           "  --camera X,Y,Z              camera position in metres (Y up)\n"
           "  --velocity X,Y,Z            camera velocity in m/s during the frames\n"
           "  --yaw DEG --pitch DEG       view direction (yaw from -Z toward +X, pitch up)\n"
           "  --fov DEG                   vertical field of view\n"
           "  --sun-azimuth DEG --sun-elevation DEG\n"
           "  --preset NAME               reference, ultra, high (default), medium, low, paper\n"
           "  --set NAME=VALUE            any settings field (repeatable; see --list-params)\n"
           "  --out PATH.exr|PATH.png     write the last frame (repeatable)\n"
           "  --exposure X                PNG and window exposure multiplier (default 0.3)\n"
           "  --stats PATH.json           per-pass GPU times, device, memory\n"
           "  --validation                enable the Khronos validation layer; any message fails\n"
           "  --reference                 render with the CPU reference renderer (double precision, no GPU)\n"
           "  --threads N                 CPU threads for --reference (0 = all)\n"
           "  --reference-step M          --reference: view-ray step (default 8 m); --reference-light-step M\n"
           "                              its light-ray step (default 12 m)\n"
           "  --reference-terms sun|ambient|all  --reference: the clouds scatter the sun's light alone,\n"
           "                              the sky's and ground's alone, or both (default)\n"
           "  --reference-column-incidence P|off, --reference-column-sky-dimming C  --reference: the\n"
           "                              lighting models (csk_reference_lighting; default 0: the\n"
           "                              presets' incidence, P > 0 its column marched; no dimming)\n"
           "  --export-density PATH.vol   write the density field (extinction / absorption) of the last\n"
           "                              frame's world over --box X0,Y0,Z0,X1,Y1,Z1 (world, metres) at\n"
           "                              --voxel M (default 10) as a Mitsuba 3 grid volume; no image\n"
           "  --device TEXT               pick the Vulkan device whose name contains TEXT\n"
           "  --scene PATH|default|none   glTF 2.0 scene (.gltf, .glb) drawn under the clouds; default: the\n"
           "                              embedded terrain, mountain, runway and aircraft; none: sky only\n"
           "  --scene-scale S             scale the scene by S about the world origin (a model in cm: 0.01)\n"
           "  --scene-ground              move the scene up or down so that its lowest point is on the ground\n"
           "  --scene-offset X,Y,Z        then move it by X,Y,Z metres (Y up)\n"
           "  --cloud-shadows on|off      clouds shadow the scene and the ground (cloudsky's cloud shadow map;\n"
           "                              default on)\n"
           "  --flight PATH.json|default  scripted flight: timed camera keyframes (position, yaw, pitch, roll),\n"
           "                              interpolated; without --frames the whole flight at --fps\n"
           "  --out-sequence DIR          write every frame as DIR/frame_NNNNN.png (videos)\n"
           "  --weather PATH|default      weather image (.png, .exr: R coverage 0..1, B cloud type 0 stratus ..\n"
           "                              1 cumulus), any size, resampled to the map; default: the seed's weather\n"
           "  --metar \"REPORT\"            weather from a METAR report: layer, coverage, type, wind\n"
           "                              (docs/weather-metar.md); --set may override what it sets\n"
           "  --weather-drift F           the weather map moves with F times the wind (default 0: still)\n"
           "  --list-presets --list-params --help\n"
           "exit status: 0 success, 2 bad arguments, 1 runtime failure\n";
}

std::string presets_text() {
    std::ostringstream s;
    const char* notes[] = {"", "GPU yardstick: 10 m steps, 48 light samples, no shortcuts", "best quality for real time",
                           "default", "faster", "fastest", "the paper's configuration (15 km layer, equations 3-4)"};
    for (int p = CSK_PRESET_REFERENCE; p <= CSK_PRESET_PAPER; ++p)
        s << csk_preset_name(csk_preset(p)) << "\t" << notes[p] << "\n";
    return s.str();
}

std::string params_text() {
    std::ostringstream s;
    s << "name\tdefault\trange\tunit\tzero\tdescription\n";
    for (uint32_t i = 0; i < csk_param_count(); ++i) {
        csk_param_info info{};
        csk_param_get_info(i, &info);
        char line[512];
        std::snprintf(line, sizeof line, "%s\t%g\t%g..%g\t%s\t%s\t%s\n", info.name, info.default_value, info.min_value,
                      info.max_value, *info.unit ? info.unit : "-", info.zero_is_default ? "preset" : "value",
                      info.description);
        s << line;
    }
    return s.str();
}

} // namespace sim
