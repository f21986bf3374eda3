// The windowed sample's aircraft: a point-mass flight model along its flight path (thrust,
// drag, the weight's component along the path; lift keeps the path where the nose points;
// no stalls), steered by throttle, pitch, roll and rudder, with a coordinated turn from the
// bank. Pure CPU; its state stays finite whatever the inputs (tested over long times).
#pragma once

#include "host/camera.h"

#include <array>

namespace sim {

struct AircraftState {
    std::array<double, 3> position{0.0, 350.0, 0.0}; // metres, Y up
    double yaw_deg = 0.0, pitch_deg = 5.0, roll_deg = 0.0;
    double speed_mps = 120.0;
    double throttle = 0.6; // 0..1
};

// Pilot inputs, each -1..1 (values outside are clamped): throttle change rate, pitch (nose
// up), roll (right wing down), rudder (nose right).
struct Controls {
    double throttle = 0.0, pitch = 0.0, roll = 0.0, yaw = 0.0;
};

// Advances `state` by dt seconds (sub-stepped; dt is clamped to 0..1 s).
void step_aircraft(AircraftState* state, const Controls& controls, double dt);

// The camera views of the aircraft: from the cockpit, or chasing it from behind and above.
enum class CameraMode { Cockpit, Chase, Free };
void camera_for(const AircraftState& aircraft, CameraMode mode, std::array<double, 3>* position,
                host::CameraPose* pose);

} // namespace sim
