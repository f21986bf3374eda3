// Scripted flights (--flight PATH.json): timed camera keyframes, interpolated, so that the
// benchmark, the tests and a person at the window see the same flight. Pure CPU; fuzzed.
//
// The file (a contract: extend, never rename):
//   {
//     "version": 1,                       required, 1
//     "fov_deg": 60,                      optional vertical field of view
//     "loop": false,                      optional: after the last keyframe, start again
//     "keyframes": [                      required, at least one, times strictly increasing
//       {"t": 0, "position": [x, y, z], "yaw": 0, "pitch": 5, "roll": 0},
//       ...
//     ]
//   }
// Units: seconds, metres (Y up), degrees (yaw from -Z toward +X, pitch up, roll clockwise
// as seen from behind: right wing down). Unknown keys are errors (a typo must not pass
// silently). Positions are interpolated with Catmull-Rom splines through the keyframes,
// angles linearly along the shorter way round.
#pragma once

#include "host/camera.h"

#include <array>
#include <string>
#include <vector>

namespace sim {

struct Keyframe {
    double t = 0.0;
    std::array<double, 3> position{0.0, 0.0, 0.0};
    double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
};

struct Flight {
    std::vector<Keyframe> keyframes; // times strictly increasing
    double fov_deg = 60.0;
    bool loop = false;
    double duration() const { return keyframes.back().t - keyframes.front().t; }
};

// Parses a flight document. false with `error` saying what and where on any problem.
bool parse_flight(const std::string& text, Flight* out, std::string* error);
// Reads and parses a file; the error names the file.
bool load_flight(const std::string& path, Flight* out, std::string* error);

// The camera at time t (seconds from the first keyframe's time; clamped to the flight, or
// wrapped when it loops).
struct FlightPose {
    std::array<double, 3> position;
    host::CameraPose pose;
};
FlightPose sample_flight(const Flight& flight, double t);

// The flight shipped with the sample (--flight default, embedded here): over the default
// scene's runway, a climb through the cloud layer and a turn toward the mountain.
const char* default_flight_json();

} // namespace sim
