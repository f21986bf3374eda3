// cloudsky-bench: frame time against error, per configuration (preset or variant),
// scenario and resolution. A host of the public API only: it renders through
// csk_vk_cmd_render like an engine and times each pass with the library's GPU timestamps.
#include "cost_model.h"
#include "image_io.h"
#include "metrics.h"
#include "scenarios.h"
#include "weather_costs.h"
#include "flight/flight.h"

#include "host/cloud_session.h"
#include "host/headless_vulkan.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <list>
#include <map>
#include <memory>
#include <sstream>

namespace {

constexpr double kDegrees = 3.14159265358979323846 / 180.0;


constexpr int kExitRuntime = 1;
// Clouds farther than this are the far field, whose error rows report apart.
constexpr double kFarFieldM = 20000.0;
constexpr int kExitBadArguments = 2;

// The quality fields: what distinguishes a preset from the reference of the same look.
const char* const kQualityFields[] = {"integrator",         "short_step_m",       "long_step_m",
                                      "long_short_steps",   "empty_samples_to_long", "step_angle_scale",
                                      "cheap_sample_first", "min_transmittance",  "max_steps",
                                      "light_steps",        "light_detail",       "jitter",
                                      "exact_filtering",    "temporal_pattern",   "temporal_new_weight"};

struct Options {
    std::vector<bench::Configuration> configurations;
    std::vector<std::pair<uint32_t, uint32_t>> resolutions{{320, 180}};
    std::vector<const bench::Scenario*> scenarios;
    std::vector<double> coverage_scales{1.0};
    uint32_t frames = 20, warmup = 5;
    double warmup_ms = 500.0; // at least this much rendering before timing each row
    std::string json_path, images_dir, device_filter;
    bool validation = false;
    bool fetch_counts = false;
    bool time_only = false;     // --time-only: no reference, no error figures
    bool cost_model = false;    // --cost-model: the march's cost figures (bench/cost_model.h)
    bool weather_costs = false; // --weather-costs: the weather API's costs instead of the table
    std::list<bench::Scenario> flight_scenarios; // --flight files (stable addresses)
    // The timed frames' colour target, as an engine would hand it over.
    VkFormat target_format = VK_FORMAT_R16G16B16A16_SFLOAT;
    std::string target_name = "R16G16B16A16_SFLOAT";
};

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, sep))
        if (!item.empty()) out.push_back(item);
    return out;
}

const char* kUsage =
    "usage: cloudsky-bench [--presets a,b|all] [--variant NAME=PRESET,field=value,...]...\n"
    "                      [--resolutions WxH,...] [--scenarios a,b|all] [--coverages s1,s2,...]\n"
    "                      [--frames N] [--warmup N] [--warmup-ms MS] --json PATH [--images DIR]\n"
    "                      [--device TEXT] [--validation] [--fetch-counts] [--time-only] [--cost-model]\n"
    "                      [--list-scenarios]\n"
    "                      [--target-format rgba16f|rgba32f|rgba8] [--flight PATH.json|default]...\n"
    "Each configuration x scenario x resolution (x coverage scale) is timed over N frames after\n"
    "N warm-up frames and at least MS ms of warm-up rendering (default 500), with GPU\n"
    "timestamps, and compared with the reference preset of the same look.\n"
    "--flight adds a flight file (cloudsky-sim's format) as the scenario flight:NAME (alone\n"
    "unless --scenarios names others too), judged at its last frame's pose.\n"
    "--fetch-counts adds texture fetches per pixel (debug_output) and the achieved fetch rate.\n"
    "--time-only times the rows without rendering references: \"error\" is null, no flights.\n"
    "--cost-model adds the march's cost figures (warp-iterations, critical path, waves, makespan:\n"
    "docs/cost-model.md) from one more frame of the timed view with the cost diagnostic.\n"
    "--target-format: the timed frames' colour image (default rgba16f); no cloud image.\n"
    "--weather-costs: instead, the weather API's costs at the first resolution (CPU time of\n"
    "csk_update_weather, GPU time of its upload, frames during a transition) into --json.\n";

int bad(const std::string& message) {
    std::fprintf(stderr, "cloudsky-bench: %s\n", message.c_str());
    return kExitBadArguments;
}

int parse(int argc, char** argv, Options* o) {
    std::vector<std::string> presets = {"high"};
    std::vector<std::string> variants;
    std::string scenarios = "all";
    std::vector<std::string> flights;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
        auto whole = [&](const char* text, uint32_t lo, uint32_t hi, uint32_t* out) {
            char* end = nullptr;
            const long n = text ? std::strtol(text, &end, 10) : -1;
            if (!text || *end || n < long(lo) || n > long(hi)) return false;
            *out = uint32_t(n);
            return true;
        };
        if (a == "--help") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (a == "--list-scenarios") {
            for (const auto& s : bench::all_scenarios()) std::printf("%s\t%s\n", s.name.c_str(), s.description.c_str());
            std::exit(0);
        } else if (a == "--validation") {
            o->validation = true;
            continue;
        } else if (a == "--fetch-counts") {
            o->fetch_counts = true;
            continue;
        } else if (a == "--cost-model") {
            o->cost_model = true;
            continue;
        } else if (a == "--time-only") {
            o->time_only = true;
            continue;
        } else if (a == "--weather-costs") {
            o->weather_costs = true;
            continue;
        } else if (!v) {
            return bad(a + " needs a value (see --help)");
        } else if (a == "--presets") {
            presets = std::string(v) == "all" ? std::vector<std::string>{"reference", "ultra", "high", "medium", "low", "paper"}
                                              : split(v, ',');
        } else if (a == "--variant") {
            variants.push_back(v);
        } else if (a == "--scenarios") {
            scenarios = v;
        } else if (a == "--flight") {
            flights.push_back(v);
        } else if (a == "--resolutions") {
            o->resolutions.clear();
            for (const auto& r : split(v, ',')) {
                uint32_t w = 0, h = 0;
                const size_t x = r.find('x');
                if (x == std::string::npos || !whole(r.substr(0, x).c_str(), 1, 16384, &w) ||
                    !whole(r.substr(x + 1).c_str(), 1, 16384, &h))
                    return bad("--resolutions: '" + r + "' is not WxH with 1..16384");
                o->resolutions.emplace_back(w, h);
            }
        } else if (a == "--coverages") {
            o->coverage_scales.clear();
            for (const auto& c : split(v, ',')) {
                char* end = nullptr;
                const double s = std::strtod(c.c_str(), &end);
                if (*end || !(s >= 0.0 && s <= 4.0)) return bad("--coverages: '" + c + "' is not a scale in 0..4");
                o->coverage_scales.push_back(s);
            }
        } else if (a == "--frames") {
            if (!whole(v, 1, 100000, &o->frames)) return bad("--frames needs 1..100000");
        } else if (a == "--warmup") {
            if (!whole(v, 0, 100000, &o->warmup)) return bad("--warmup needs 0..100000");
        } else if (a == "--warmup-ms") {
            uint32_t ms = 0;
            if (!whole(v, 0, 600000, &ms)) return bad("--warmup-ms needs 0..600000");
            o->warmup_ms = ms;
        } else if (a == "--json") {
            o->json_path = v;
        } else if (a == "--images") {
            o->images_dir = v;
        } else if (a == "--device") {
            o->device_filter = v;
        } else if (a == "--target-format") {
            const std::string f = v;
            if (f == "rgba16f") {
                o->target_format = VK_FORMAT_R16G16B16A16_SFLOAT;
                o->target_name = "R16G16B16A16_SFLOAT";
            } else if (f == "rgba32f") {
                o->target_format = VK_FORMAT_R32G32B32A32_SFLOAT;
                o->target_name = "R32G32B32A32_SFLOAT";
            } else if (f == "rgba8") {
                o->target_format = VK_FORMAT_R8G8B8A8_UNORM;
                o->target_name = "R8G8B8A8_UNORM";
            } else {
                return bad("--target-format: '" + f + "' is not rgba16f, rgba32f or rgba8");
            }
        } else {
            return bad("unknown argument '" + a + "' (see --help)");
        }
        ++i;
    }
    if (o->json_path.empty()) return bad("--json PATH is required");
    // Flight files (cloudsky-sim's --flight format) as scenarios "flight:NAME", timed and judged
    // like the others (the error at the last frame's pose).
    for (const std::string& f : flights) {
        auto flight = std::make_shared<sim::Flight>();
        std::string flight_error;
        if (!(f == "default" ? sim::parse_flight(sim::default_flight_json(), flight.get(), &flight_error)
                             : sim::load_flight(f, flight.get(), &flight_error)))
            return bad("--flight " + flight_error);
        bench::Scenario s;
        s.name = "flight:" + std::filesystem::path(f).stem().string();
        s.description = "the flight file " + f;
        const sim::FlightPose start = sim::sample_flight(*flight, 0.0);
        s.camera = start.position;
        s.pose = start.pose;
        s.sun_azimuth_deg = 35.0;
        s.sun_elevation_deg = 25.0;
        s.path = [flight](double t, std::array<double, 3>* camera, host::CameraPose* pose) {
            const sim::FlightPose p = sim::sample_flight(*flight, t);
            *camera = p.position;
            *pose = p.pose;
        };
        o->flight_scenarios.push_back(std::move(s));
    }
    std::string error;
    for (const auto& p : presets) {
        bench::Configuration c;
        if (!bench::parse_configuration(p, &c, &error)) return bad("--presets: " + error);
        o->configurations.push_back(c);
    }
    for (const auto& p : variants) {
        bench::Configuration c;
        if (!bench::parse_configuration(p, &c, &error)) return bad("--variant: " + error);
        o->configurations.push_back(c);
    }
    for (const auto& s : o->flight_scenarios) o->scenarios.push_back(&s);
    if (!o->flight_scenarios.empty() && scenarios == "all") scenarios = "";
    for (const auto& name : scenarios == "all" || scenarios.empty() ? std::vector<std::string>{} : split(scenarios, ',')) {
        const bench::Scenario* found = nullptr;
        for (const auto& s : bench::all_scenarios())
            if (s.name == name) found = &s;
        if (!found) return bad("--scenarios: no scenario '" + name + "' (see --list-scenarios)");
        o->scenarios.push_back(found);
    }
    if (scenarios == "all")
        for (const auto& s : bench::all_scenarios()) o->scenarios.push_back(&s);
    return 0;
}

// The reference preset's quality with the look and world of `s`.
csk_settings reference_of(const csk_settings& s) {
    csk_settings reference{};
    csk_settings_default(CSK_PRESET_REFERENCE, &reference);
    csk_settings out = s;
    for (const char* field : kQualityFields) {
        uint32_t index;
        double value;
        csk_param_find(field, &index);
        csk_param_get(&reference, index, &value);
        csk_param_set(&out, index, value);
    }
    out.preset = CSK_PRESET_REFERENCE;
    return out;
}

std::string settings_key(const csk_settings& s) {
    std::string key;
    for (uint32_t i = 0; i < csk_param_count(); ++i) {
        double v;
        csk_param_get(&s, i, &v);
        key += std::to_string(v) + ",";
    }
    return key;
}

host::FrameRequest request_for(const bench::Scenario& scenario, uint32_t width, uint32_t height) {
    host::FrameRequest r;
    r.width = width;
    r.height = height;
    r.camera = scenario.camera;
    r.velocity = scenario.velocity;
    r.pose = scenario.pose;
    r.sun_azimuth_deg = scenario.sun_azimuth_deg;
    r.sun_elevation_deg = scenario.sun_elevation_deg;
    r.scene = scenario.scene;
    r.path = scenario.path;
    return r;
}

// A single still frame at the camera and time of the last of `frames` frames of `request`.
host::FrameRequest last_frame_view(const host::FrameRequest& request, uint32_t frames) {
    host::FrameRequest still = request;
    const double last_t = double(frames - 1) / request.fps;
    host::describe_frame(request, frames - 1, &still.camera, &still.pose); // velocity or flight path
    still.path = nullptr;
    still.time_s = request.time_s + last_t;
    still.velocity = {0.0, 0.0, 0.0};
    still.frames = 1;
    return still;
}

std::string iso_time() {
    char buffer[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    return buffer;
}

bool save_images(const std::string& path, const host::FrameResult& r, std::string* error) {
    return sim::write_exr(path, r.width, r.height, r.color, r.cloud, r.depth, error);
}

// A row's identity and its timings: every field but the error figures.
nlohmann::json timing_row(const bench::Configuration& configuration, const bench::Scenario& scenario,
                          const csk_settings& settings, uint32_t width, uint32_t height, double coverage_scale,
                          const host::FrameResult& timing, const std::string& target_name, const std::string& device,
                          const std::string& driver) {
    nlohmann::json passes = nlohmann::json::object();
    for (const auto& [name, stats] : timing.passes)
        passes[name] = {{"median", bench::median(stats.gpu_ms)},
                        {"p95", bench::percentile(stats.gpu_ms, 95.0)},
                        {"frames", stats.gpu_ms.size()}};
    nlohmann::json overrides = nlohmann::json::object();
    for (const auto& [field, value] : configuration.overrides) overrides[field] = value;
    return {
        {"preset", configuration.name},
        {"base_preset", csk_preset_name(configuration.preset)},
        {"scenario", scenario.name},
        {"width", width},
        {"height", height},
        {"device", device},
        {"driver", driver},
        {"coverage_scale", coverage_scale},
        {"coverage", settings.coverage},
        {"frames_timed", timing.frame_gpu_ms.size()},
        {"temporal_pattern", int(settings.temporal_pattern)},
        {"gpu_ms_median", bench::median(timing.frame_gpu_ms)},
        {"gpu_ms_p95", bench::percentile(timing.frame_gpu_ms, 95.0)},
        {"target", target_name + ", no cloud image"},
        {"passes", passes},
        {"overrides", overrides},
        {"error", nullptr},
        {"flights", nlohmann::json::object()},
    };
}

// The devices the cost model schedules each row's march on: an H100's or H200's 132
// multiprocessors at occupancies from 4 to 32 workgroups of 64 (the GPU run's fit says which
// one the march reaches).
const std::vector<bench::CostDevice> kCostDevices = {{132, 4}, {132, 8}, {132, 16}, {132, 32}};

// The march's cost figures of `view` (one frame) with `settings`: the cost diagnostic read back.
bool cost_figures(host::CloudSession& session, const csk_settings& settings, const host::FrameRequest& view,
                  nlohmann::json* out, std::string* error) {
    csk_settings diagnostic = settings;
    diagnostic.debug_output = CSK_DEBUG_OUTPUT_MARCH_COST;
    host::FrameRequest request = view;
    request.cloud_output = true;
    request.read_back = true;
    host::FrameResult result;
    if (csk_set_settings(session.context(), &diagnostic) != CSK_SUCCESS ||
        session.render(request, &result, error) != CSK_SUCCESS ||
        csk_set_settings(session.context(), &settings) != CSK_SUCCESS)
        return false;
    const bench::MarchCost c = bench::march_cost(result.cloud, kCostDevices);
    nlohmann::json devices = nlohmann::json::array();
    for (size_t i = 0; i < kCostDevices.size(); ++i)
        devices.push_back({{"multiprocessors", kCostDevices[i].multiprocessors},
                           {"groups_per_multiprocessor", kCostDevices[i].groups_per_multiprocessor},
                           {"waves", c.waves[i]},
                           {"makespan", c.makespan[i]}});
    *out = {{"invocations", c.invocations},     {"warps", c.warps},
            {"lane_rounds", c.lane_rounds},     {"warp_iterations", c.warp_iterations},
            {"critical_path", c.critical_path}, {"steps", c.steps},
            {"fetches", c.fetches},             {"lane_efficiency", c.lane_efficiency},
            {"devices", devices}};
    return true;
}

} // namespace

int main(int argc, char** argv) {
    Options options;
    if (int status = parse(argc, argv, &options)) return status;

    host::VulkanOptions vulkan_options;
    vulkan_options.validation = options.validation;
    vulkan_options.device_filter = options.device_filter;
    host::HeadlessVulkan vulkan;
    std::string error;
    if (!vulkan.init(vulkan_options, &error)) {
        std::fprintf(stderr, "cloudsky-bench: Vulkan setup failed: %s\n", error.c_str());
        return kExitRuntime;
    }
    if (options.weather_costs)
        return bench::run_weather_costs(vulkan, options.resolutions[0].first, options.resolutions[0].second,
                                        options.frames, options.json_path) == 0
                   ? 0
                   : kExitRuntime;
    const std::string device = vulkan.properties().deviceName;
    const std::string driver = vulkan.driver_description();
    if (!options.images_dir.empty()) std::filesystem::create_directories(options.images_dir);

    csk_settings initial{};
    csk_settings_default(CSK_PRESET_HIGH, &initial);
    host::CloudSession session(vulkan);
    if (session.init(initial, 2, &error) != CSK_SUCCESS || session.prepare(nullptr, &error) != CSK_SUCCESS) {
        std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
        return kExitRuntime;
    }

    const size_t total = options.resolutions.size() * options.scenarios.size() * options.coverage_scales.size() *
                         options.configurations.size();
    const bool tty = isatty(STDERR_FILENO);
    std::fprintf(stderr, "cloudsky-bench on %s (%s): %zu runs of %u frames after %u warm-up\n", device.c_str(),
                 driver.c_str(), total, options.frames, options.warmup);
    const auto start = std::chrono::steady_clock::now();
    size_t done = 0;

    nlohmann::json rows = nlohmann::json::array();
    // Rewritten after every row, so that an interrupted run keeps what it measured.
    auto write_document = [&]() {
        nlohmann::json document = {{"schema", "cloudsky-bench/1"},
                                   {"generated", iso_time()},
                                   {"device", device},
                                   {"driver", driver},
                                   {"frames", options.frames},
                                   {"warmup", options.warmup},
                                   {"warmup_ms", options.warmup_ms},
                                   {"timing", "GPU timestamps around each pass; median and p95 over the timed frames"},
                                   {"complete", rows.size() == total},
                                   {"rows", rows}};
        std::ofstream file(options.json_path);
        file << document.dump(1) << "\n";
        return bool(file);
    };
    std::map<std::string, host::FrameResult> references;
    for (const auto& [width, height] : options.resolutions) {
        for (const bench::Scenario* scenario : options.scenarios) {
            references.clear(); // only this scenario and resolution use them
            for (double coverage_scale : options.coverage_scales) {
                for (const auto& configuration : options.configurations) {
                    csk_settings settings{};
                    if (!bench::make_settings(configuration, *scenario, coverage_scale, &settings, &error)) {
                        std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                        return kExitBadArguments;
                    }
                    host::FrameRequest request = request_for(*scenario, width, height);

                    // The reference: the last timed frame's camera and time, reference quality.
                    const csk_settings ref_settings = reference_of(settings);
                    const std::string ref_key = scenario->name + "/" + std::to_string(width) + "x" +
                                                std::to_string(height) + "/" + settings_key(ref_settings);
                    if (!options.time_only && !references.count(ref_key)) {
                        const host::FrameRequest ref_request = last_frame_view(request, options.frames);
                        host::FrameResult ref;
                        if (csk_set_settings(session.context(), &ref_settings) != CSK_SUCCESS ||
                            session.render(ref_request, &ref, &error) != CSK_SUCCESS) {
                            std::fprintf(stderr, "cloudsky-bench: reference render failed: %s\n", error.c_str());
                            return kExitRuntime;
                        }
                        references[ref_key] = std::move(ref);
                    }
                    const host::FrameResult& reference = references[ref_key]; // empty with --time-only
                    // Where the reference's cloud is: its distance per pixel, for the far field's error.
                    const std::string distance_key = ref_key + "/distance";
                    if (!options.time_only && !references.count(distance_key)) {
                        csk_settings distance_settings = ref_settings;
                        distance_settings.debug_output = CSK_DEBUG_OUTPUT_CLOUD_DISTANCE;
                        host::FrameResult distances;
                        if (csk_set_settings(session.context(), &distance_settings) != CSK_SUCCESS ||
                            session.render(last_frame_view(request, options.frames), &distances, &error) != CSK_SUCCESS) {
                            std::fprintf(stderr, "cloudsky-bench: reference distances failed: %s\n", error.c_str());
                            return kExitRuntime;
                        }
                        references[distance_key] = std::move(distances);
                    }

                    if (csk_set_settings(session.context(), &settings) != CSK_SUCCESS) {
                        std::fprintf(stderr, "cloudsky-bench: settings refused\n");
                        return kExitRuntime;
                    }
                    // Timed frames as an engine renders them: one colour target, no cloud image.
                    host::FrameRequest timed = request;
                    timed.color_format = options.target_format;
                    timed.cloud_output = false;
                    timed.read_back = false;
                    host::FrameResult timing;
                    // Warm-up: at least `warmup` frames and at least warmup_ms of rendering, so
                    // that a light workload is not timed before the GPU's clocks have ramped up.
                    const auto warm_start = std::chrono::steady_clock::now();
                    uint32_t warmed = 0;
                    while (warmed < options.warmup ||
                           std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - warm_start)
                                   .count() < options.warmup_ms) {
                        host::FrameRequest warm = timed;
                        warm.frames = std::max<uint32_t>(options.warmup, 1);
                        warm.reset_history = warmed == 0; // nothing of the previous row's history
                        if (session.render(warm, &timing, &error) != CSK_SUCCESS) {
                            std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                            return kExitRuntime;
                        }
                        warmed += warm.frames;
                    }
                    timed.frames = options.frames;
                    timed.reset_history = false; // the warm-up's sequence goes on
                    if (session.render(timed, &timing, &error) != CSK_SUCCESS) {
                        std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                        return kExitRuntime;
                    }
                    nlohmann::json cost = nullptr;
                    if (options.cost_model &&
                        !cost_figures(session, settings, last_frame_view(request, options.frames), &cost, &error)) {
                        std::fprintf(stderr, "cloudsky-bench: cost diagnostic: %s\n", error.c_str());
                        return kExitRuntime;
                    }
                    if (options.time_only) {
                        rows.push_back(timing_row(configuration, *scenario, settings, width, height, coverage_scale,
                                                  timing, options.target_name, device, driver));
                        rows.back()["cost_model"] = cost;
                        if (!write_document()) {
                            std::fprintf(stderr, "cloudsky-bench: cannot write %s\n", options.json_path.c_str());
                            return kExitRuntime;
                        }
                        ++done;
                        std::fprintf(stderr, "%s[%3zu/%zu] %-20s %-22s %5ux%-5u %9.3f ms%s", tty ? "\r" : "", done, total,
                                     scenario->name.c_str(), configuration.name.c_str(), width, height,
                                     bench::median(timing.frame_gpu_ms), tty ? "   " : "\n");
                        continue;
                    }
                    // The error: the same view as the reference (the last timed frame's camera
                    // and time), read back in RGBA32F with the cloud image. With a temporal
                    // pattern, the last of `frames` frames flown from a reset history (the
                    // scenario's flight, or a still camera): converged, or in motion.
                    const bool temporal = settings.temporal_pattern != CSK_TEMPORAL_PATTERN_OFF;
                    host::FrameRequest measured = last_frame_view(request, options.frames);
                    if (temporal) {
                        measured = request;
                        measured.frames = options.frames;
                        measured.reset_history = true;
                    }
                    host::FrameResult result;
                    if (session.render(measured, &result, &error) != CSK_SUCCESS) {
                        std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                        return kExitRuntime;
                    }
                    const bench::ImageError e =
                        bench::compare_images(result.color, result.cloud, reference.color, reference.cloud);
                    // The far field: the pixels whose reference cloud lies beyond kFarFieldM.
                    const std::vector<float>& distance = references[distance_key].cloud;
                    std::vector<bool> far(distance.size() / 4);
                    size_t far_pixels = 0;
                    for (size_t i = 0; i < far.size(); ++i) {
                        far[i] = distance[i * 4] > kFarFieldM && distance[i * 4 + 1] > 0.01f;
                        far_pixels += far[i] ? 1 : 0;
                    }
                    const double far_error = bench::masked_cloud_rel_rmse(result.cloud, reference.cloud, far);
                    // Temporal figures. Flicker: two more frames of a still camera at the last
                    // pose, continuing the history: the relative RMS change of the cloud between
                    // them. Ghosting (flights): the cloud error over the pixels whose reference
                    // opacity changed by more than 0.1 between the first and the last pose.
                    double flicker = 0.0, ghost_error = 0.0;
                    size_t ghost_pixels = 0;
                    if (temporal) {
                        host::FrameRequest still = last_frame_view(request, options.frames);
                        still.reset_history = false;
                        host::FrameResult a, b;
                        if (session.render(still, &a, &error) != CSK_SUCCESS ||
                            (still.time_s += 1.0 / request.fps, session.render(still, &b, &error)) != CSK_SUCCESS) {
                            std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                            return kExitRuntime;
                        }
                        std::vector<bool> everywhere(a.cloud.size() / 4, true);
                        flicker = bench::masked_cloud_rel_rmse(b.cloud, a.cloud, everywhere);
                        if (request.velocity != std::array<double, 3>{0.0, 0.0, 0.0} || request.path) {
                            host::FrameRequest first = request;
                            first.frames = 1;
                            first.velocity = {0.0, 0.0, 0.0};
                            host::describe_frame(request, 0, &first.camera, &first.pose);
                            first.path = nullptr;
                            host::FrameResult ref_first;
                            if (csk_set_settings(session.context(), &ref_settings) != CSK_SUCCESS ||
                                session.render(first, &ref_first, &error) != CSK_SUCCESS ||
                                csk_set_settings(session.context(), &settings) != CSK_SUCCESS) {
                                std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                                return kExitRuntime;
                            }
                            std::vector<bool> changed(ref_first.cloud.size() / 4);
                            for (size_t i = 0; i < changed.size(); ++i) {
                                changed[i] = std::fabs(ref_first.cloud[i * 4 + 3] - reference.cloud[i * 4 + 3]) > 0.1f;
                                ghost_pixels += changed[i] ? 1 : 0;
                            }
                            ghost_error = bench::masked_cloud_rel_rmse(result.cloud, reference.cloud, changed);
                        }
                    }
                    csk_memory_usage memory{};
                    // Flights (scenarios of a still camera): 100 m/s to the right and 250 m/s
                    // forward, `frames` frames from a reset history, against the reference at the
                    // final pose; a pattern must hold up in motion, not only converge.
                    nlohmann::json flights = nlohmann::json::object();
                    if (request.velocity == std::array<double, 3>{0.0, 0.0, 0.0} && !request.path) {
                        const double yaw = request.pose.yaw_deg * kDegrees, pitch = request.pose.pitch_deg * kDegrees;
                        const std::array<double, 3> right = {std::cos(yaw), 0.0, std::sin(yaw)};
                        const std::array<double, 3> forward = {std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                                                               -std::cos(yaw) * std::cos(pitch)};
                        const std::pair<const char*, std::array<double, 3>> kinds[2] = {
                            {"lateral_100mps", {100.0 * right[0], 0.0, 100.0 * right[2]}},
                            {"forward_250mps", {250.0 * forward[0], 250.0 * forward[1], 250.0 * forward[2]}}};
                        for (const auto& [kind, velocity] : kinds) {
                            host::FrameRequest flown_request = request;
                            flown_request.velocity = velocity;
                            const host::FrameRequest final_pose = last_frame_view(flown_request, options.frames);
                            host::FrameRequest flight = final_pose; // without history, only the last frame counts
                            if (temporal) {
                                flight = flown_request;
                                flight.frames = options.frames;
                                flight.reset_history = true;
                            }
                            const std::string key = ref_key + "/" + kind;
                            host::FrameResult flown;
                            if (!references.count(key)) {
                                host::FrameResult ref;
                                if (csk_set_settings(session.context(), &ref_settings) != CSK_SUCCESS ||
                                    session.render(final_pose, &ref, &error) != CSK_SUCCESS) {
                                    std::fprintf(stderr, "cloudsky-bench: reference render failed: %s\n", error.c_str());
                                    return kExitRuntime;
                                }
                                references[key] = std::move(ref);
                            }
                            if (csk_set_settings(session.context(), &settings) != CSK_SUCCESS ||
                                session.render(flight, &flown, &error) != CSK_SUCCESS) {
                                std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                                return kExitRuntime;
                            }
                            const bench::ImageError fe = bench::compare_images(flown.color, flown.cloud,
                                                                               references[key].color, references[key].cloud);
                            flights[kind] = {{"cloud_rel_rmse", fe.cloud_rel_rmse}, {"opacity_mean", fe.opacity_mean}};
                        }
                    }
                    csk_get_memory_usage(session.context(), &memory);

                    nlohmann::json row = timing_row(configuration, *scenario, settings, width, height, coverage_scale,
                                                    timing, options.target_name, device, driver);
                    row["memory_gpu_bytes"] = memory.gpu_bytes;
                    row["error_after_frames"] = temporal ? options.frames : 1u;
                    row["error"] = {{"rel_rmse", e.rel_rmse},
                                    {"cloud_rel_rmse", e.cloud_rel_rmse},
                                    {"opacity_max", e.opacity_max},
                                    {"opacity_mean", e.opacity_mean},
                                    {"flicker", flicker},
                                    {"ghost_cloud_rel_rmse", ghost_error},
                                    {"ghost_pixels", ghost_pixels},
                                    {"far_cloud_rel_rmse", far_error},
                                    {"far_pixels", far_pixels}};
                    row["flights"] = flights;
                    row["cost_model"] = cost;
                    if (options.fetch_counts) {
                        // The same view once more with the fetch-count diagnostic in the cloud image.
                        csk_settings counting = settings;
                        counting.debug_output = CSK_DEBUG_OUTPUT_FETCH_COUNTS;
                        host::FrameResult counts;
                        if (csk_set_settings(session.context(), &counting) != CSK_SUCCESS ||
                            session.render(measured, &counts, &error) != CSK_SUCCESS) {
                            std::fprintf(stderr, "cloudsky-bench: fetch counts: %s\n", error.c_str());
                            return kExitRuntime;
                        }
                        double sums[4] = {0.0, 0.0, 0.0, 0.0};
                        const size_t pixels = size_t(width) * height;
                        for (size_t i = 0; i < pixels; ++i)
                            for (size_t k = 0; k < 4; ++k) sums[k] += counts.cloud[i * 4 + k];
                        const double per_pixel = sums[0] / double(pixels);
                        const double clouds_ms = timing.passes.count("clouds") ? bench::median(timing.passes["clouds"].gpu_ms) : 0.0;
                        row["fetches_per_pixel"] = per_pixel;
                        row["light_fetches_per_pixel"] = sums[1] / double(pixels);
                        row["steps_per_pixel"] = sums[2] / double(pixels);
                        row["light_samples_per_pixel"] = sums[3] / double(pixels);
                        row["fetch_rate_gfetches_per_s"] =
                            clouds_ms > 0.0 ? per_pixel * double(pixels) / (clouds_ms * 1e-3) / 1e9 : 0.0;
                    }
                    if (!options.images_dir.empty()) {
                        const std::string stem = options.images_dir + "/" + scenario->name + "_" +
                                                 std::to_string(width) + "x" + std::to_string(height) + "_c" +
                                                 std::to_string(int(std::lround(coverage_scale * 100)));
                        const std::string test_path = stem + "_" + configuration.name + ".exr";
                        const std::string ref_path = stem + "_reference-of-" + configuration.name + ".exr";
                        if (!save_images(test_path, result, &error) || !save_images(ref_path, reference, &error)) {
                            std::fprintf(stderr, "cloudsky-bench: %s\n", error.c_str());
                            return kExitRuntime;
                        }
                        row["images"] = {{"test", test_path}, {"reference", ref_path}};
                    }
                    rows.push_back(row);
                    if (!write_document()) {
                        std::fprintf(stderr, "cloudsky-bench: cannot write %s\n", options.json_path.c_str());
                        return kExitRuntime;
                    }

                    ++done;
                    const double elapsed =
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                    const double eta = elapsed / double(done) * double(total - done);
                    std::fprintf(stderr, "%s[%3zu/%zu] %-20s %-22s %5ux%-5u %9.3f ms  err %6.2f%%  eta %4.0f s%s",
                                 tty ? "\r" : "", done, total, scenario->name.c_str(), configuration.name.c_str(),
                                 width, height, double(row["gpu_ms_median"]), 100.0 * e.rel_rmse, eta,
                                 tty ? "   " : "\n");
                }
            }
        }
    }
    if (tty) std::fputc('\n', stderr);

    std::fprintf(stderr, "wrote %s (%zu rows)\n", options.json_path.c_str(), rows.size());
    return 0;
}
