// Benchmark scenarios (views with their own look) and configurations (a preset, or a
// preset with fields overridden: the "variants" that measure one optimisation each).
// Later capabilities (temporal, scene depth, weather updates) add scenarios and presets
// here, not a new harness.
#pragma once

#include "host/cloud_session.h"

#include <cloudsky/cloudsky.h>

#include <string>
#include <utility>
#include <vector>

namespace bench {

struct Scenario {
    std::string name;
    std::string description;
    std::array<double, 3> camera{0.0, 0.0, 0.0};
    std::array<double, 3> velocity{0.0, 0.0, 0.0};
    host::CameraPose pose;
    double sun_azimuth_deg = 0.0, sun_elevation_deg = 45.0;
    // Fields of the look this scenario sets (applied to every configuration, before the
    // configuration's own overrides).
    std::vector<std::pair<std::string, double>> look;
    // Fields the scenario holds whatever the configuration sets (applied after its overrides):
    // empty_sky's coverage 0 in every layer, also a variant's own layers.
    std::vector<std::pair<std::string, double>> forced;
    // Host geometry in front of the clouds (host::FrameRequest::scene), or none.
    decltype(host::FrameRequest::scene) scene;
    // A scripted flight (--flight: host::FrameRequest::path), or none.
    decltype(host::FrameRequest::path) path;
};

const std::vector<Scenario>& all_scenarios();

struct Configuration {
    std::string name;   // "high", or a variant's name
    csk_preset preset;  // the preset it starts from
    std::vector<std::pair<std::string, double>> overrides;
};

// "high" -> the preset; "name=preset,field=value,..." -> a variant. Returns false with a
// message on a bad description.
bool parse_configuration(const std::string& text, Configuration* out, std::string* error);

// The configuration's settings with the scenario's look applied, validated.
bool make_settings(const Configuration& configuration, const Scenario& scenario, double coverage_scale,
                   csk_settings* out, std::string* error);

} // namespace bench
