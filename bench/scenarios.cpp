#include "scenarios.h"

#include <cmath>
#include <cstdlib>

namespace bench {
namespace {

// A point under a cumulus field of the default weather map (seed 0).
constexpr double kCloudX = 13376.0, kCloudZ = 49216.0;

// Enum fields also take their names on the command line.
bool parse_value(const std::string& name, const std::string& text, double* out) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() && *end == '\0' && std::isfinite(v)) {
        *out = v;
        return true;
    }
    if (text == "on") *out = CSK_TOGGLE_ON;
    else if (text == "off") *out = CSK_TOGGLE_OFF;
    else if (name == "integrator" && text == "paper") *out = CSK_INTEGRATOR_PAPER;
    else if (name == "integrator" && text == "analytic") *out = CSK_INTEGRATOR_ANALYTIC;
    else return false;
    return true;
}

} // namespace

const std::vector<Scenario>& all_scenarios() {
    static const std::vector<Scenario> scenarios = [] {
        std::vector<Scenario> s;
        Scenario cumulus;
        cumulus.name = "cumulus_ground";
        cumulus.description = "scattered cumulus seen from the ground, sun ahead-left";
        cumulus.camera = {0.0, 350.0, 0.0};
        cumulus.pose = {0.0, 12.0, 60.0};
        cumulus.sun_azimuth_deg = 35.0;
        cumulus.sun_elevation_deg = 25.0;
        s.push_back(cumulus);

        Scenario overcast;
        overcast.name = "overcast_stratus";
        overcast.description = "low overcast layer (coverage x3, 1200-2400 m) from the ground";
        overcast.camera = {0.0, 300.0, 0.0};
        overcast.pose = {120.0, 20.0, 60.0};
        overcast.sun_azimuth_deg = 200.0;
        overcast.sun_elevation_deg = 40.0;
        overcast.look = {{"coverage", 3.0}, {"layer_bottom_m", 1200.0}, {"layer_top_m", 2400.0}};
        s.push_back(overcast);

        Scenario flight;
        flight.name = "flight_through_layer";
        flight.description = "flying at 120 m/s through a cumulus field inside the layer (40 km visibility)";
        flight.camera = {kCloudX - 3000.0, 2200.0, kCloudZ};
        flight.velocity = {120.0, 0.0, 0.0};
        flight.pose = {90.0, 4.0, 60.0};
        flight.sun_azimuth_deg = 135.0;
        flight.sun_elevation_deg = 35.0;
        flight.look = {{"max_distance_m", 40000.0}};
        s.push_back(flight);

        Scenario sunset;
        sunset.name = "sunset_above";
        sunset.description = "above the clouds at sunset, looking toward the sun";
        sunset.camera = {0.0, 7000.0, 0.0};
        sunset.pose = {80.0, -10.0, 60.0};
        sunset.sun_azimuth_deg = 90.0;
        sunset.sun_elevation_deg = 3.0;
        s.push_back(sunset);

        Scenario empty;
        empty.name = "empty_sky";
        empty.description = "coverage 0 in every layer: nothing to march";
        empty.camera = {0.0, 350.0, 0.0};
        empty.pose = {0.0, 20.0, 60.0};
        empty.sun_azimuth_deg = 35.0;
        empty.sun_elevation_deg = 25.0;
        empty.forced = {{"coverage", 0.0}, {"layer2_coverage", 0.0}, {"layer3_coverage", 0.0}, {"layer4_coverage", 0.0}};
        s.push_back(empty);

        Scenario down;
        down.name = "straight_down";
        down.description = "looking straight down on a cumulus field from 8 km";
        down.camera = {kCloudX, 8000.0, kCloudZ};
        down.pose = {0.0, -90.0, 60.0};
        down.sun_azimuth_deg = 35.0;
        down.sun_elevation_deg = 50.0;
        s.push_back(down);

        // The cumulus view with host geometry over 85% of it, 300 m ahead (a wall up to 520 m):
        // what the march skips where the scene hides the sky (against cumulus_ground).
        Scenario occluded = cumulus;
        occluded.name = "cumulus_mostly_occluded";
        occluded.description = "cumulus_ground with a wall of host geometry 300 m ahead over 85% of the view";
        occluded.scene = [](const std::array<double, 3>& camera, const std::array<double, 3>& dir, double* t,
                            std::array<float, 4>* color) {
            if (dir[2] >= 0.0) return false;
            const double d = (-300.0 - camera[2]) / dir[2];
            const double x = camera[0] + d * dir[0], y = camera[1] + d * dir[1];
            if (!(d > 0.0) || x < -5000.0 || x > 5000.0 || y < 0.0 || y > 520.0) return false;
            *t = d;
            *color = {0.3f, 0.3f, 0.3f, 1.0f};
            return true;
        };
        s.push_back(occluded);

        // The paper's own view (Loboda et al. 2025, its figures): camera 1 m up looking along
        // +X, fov 60, sun azimuth 57 and elevation 45 degrees, a flat slab 11-16 km; coverage
        // x1.4 gives the 17.4% of cloudy pixels its shader shows at 20 degrees up.
        for (double pitch : {0.0, 20.0}) {
            Scenario paper;
            paper.name = pitch == 0.0 ? "paper_view_level" : "paper_view_20";
            paper.description = pitch == 0.0 ? "the paper's view, level: flat slab 11-16 km, coverage x1.4"
                                             : "the paper's view, 20 degrees up: flat slab 11-16 km, coverage x1.4";
            paper.camera = {0.0, 1.0, 0.0};
            paper.pose = {90.0, pitch, 60.0};
            paper.sun_azimuth_deg = 57.0;
            paper.sun_elevation_deg = 45.0;
            paper.look = {{"coverage", 1.4}, {"layer_bottom_m", 11000.0}, {"layer_top_m", 16000.0},
                          {"planet_radius_m", 1e12}};
            s.push_back(paper);
        }

        // Cruise: level at 10 km over the cumulus layer, the horizon (about 360 km away) in
        // view: the rays that graze the layer's top are the longest any view has.
        Scenario cruise;
        cruise.name = "cruise";
        cruise.description = "level flight at 10 km over the cumulus layer, the horizon in view";
        cruise.camera = {kCloudX, 10000.0, kCloudZ};
        cruise.pose = {0.0, 0.0, 60.0};
        cruise.sun_azimuth_deg = 60.0;
        cruise.sun_elevation_deg = 30.0;
        s.push_back(cruise);
        return s;
    }();
    return scenarios;
}

bool parse_configuration(const std::string& text, Configuration* out, std::string* error) {
    *out = Configuration{};
    const size_t eq = text.find('=');
    std::string preset_part = text;
    std::string rest;
    if (eq != std::string::npos) {
        out->name = text.substr(0, eq);
        const std::string spec = text.substr(eq + 1);
        const size_t comma = spec.find(',');
        preset_part = spec.substr(0, comma);
        rest = comma == std::string::npos ? "" : spec.substr(comma + 1);
    } else {
        out->name = text;
    }
    if (csk_preset_from_name(preset_part.c_str(), &out->preset) != CSK_SUCCESS) {
        *error = "'" + preset_part + "' is not a preset (reference, ultra, high, medium, low, paper)";
        return false;
    }
    while (!rest.empty()) {
        const size_t comma = rest.find(',');
        const std::string kv = rest.substr(0, comma);
        rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
        const size_t e = kv.find('=');
        double value = 0.0;
        uint32_t index;
        if (e == std::string::npos || csk_param_find(kv.substr(0, e).c_str(), &index) != CSK_SUCCESS ||
            !parse_value(kv.substr(0, e), kv.substr(e + 1), &value)) {
            *error = "variant " + out->name + ": '" + kv + "' is not FIELD=VALUE of a settings field";
            return false;
        }
        out->overrides.emplace_back(kv.substr(0, e), value);
    }
    return true;
}

bool make_settings(const Configuration& configuration, const Scenario& scenario, double coverage_scale,
                   csk_settings* out, std::string* error) {
    csk_settings s{};
    csk_settings_default(configuration.preset, &s);
    auto apply = [&](const std::string& name, double value) {
        uint32_t index;
        if (csk_param_find(name.c_str(), &index) != CSK_SUCCESS || csk_param_set(&s, index, value) != CSK_SUCCESS) {
            *error = "cannot set " + name;
            return false;
        }
        return true;
    };
    for (const auto& [name, value] : scenario.look)
        if (!apply(name, value)) return false;
    for (const auto& [name, value] : configuration.overrides)
        if (!apply(name, value)) return false;
    for (const auto& [name, value] : scenario.forced)
        if (!apply(name, value)) return false;
    s.coverage = float(double(s.coverage) * coverage_scale);
    const char* message = nullptr;
    if (csk_settings_validate(&s, out, &message) != CSK_SUCCESS) {
        *error = configuration.name + " / " + scenario.name + ": " + message;
        return false;
    }
    return true;
}

} // namespace bench
