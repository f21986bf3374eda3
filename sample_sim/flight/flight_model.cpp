#include "flight_model.h"

#include <algorithm>
#include <cmath>

namespace sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kGravity = 9.81;
constexpr double kMaxThrust = 14.0;  // m/s² at full throttle
constexpr double kDrag = 14.0 / (250.0 * 250.0); // full throttle balances drag at 250 m/s, level
constexpr double kMaxSpeed = 400.0, kMinSpeed = 40.0;
constexpr double kPitchRate = 25.0, kRollRate = 70.0, kYawRate = 12.0; // deg/s at full input

double clamp1(double v) { return std::isfinite(v) ? std::clamp(v, -1.0, 1.0) : 0.0; }

double wrap_degrees(double a) {
    a = std::fmod(a, 360.0);
    return a < 0.0 ? a + 360.0 : a;
}

} // namespace

void step_aircraft(AircraftState* s, const Controls& c, double dt) {
    if (!(dt > 0.0)) return;
    dt = std::min(dt, 1.0);
    const int steps = int(std::ceil(dt / 0.01));
    const double h = dt / steps;
    for (int i = 0; i < steps; ++i) {
        s->throttle = std::clamp(s->throttle + clamp1(c.throttle) * 0.5 * h, 0.0, 1.0);
        s->roll_deg = std::clamp(s->roll_deg + clamp1(c.roll) * kRollRate * h, -80.0, 80.0);
        if (c.roll == 0.0) s->roll_deg *= std::exp(-0.5 * h); // hands off: the bank eases out
        s->pitch_deg = std::clamp(s->pitch_deg + clamp1(c.pitch) * kPitchRate * h, -60.0, 60.0);
        // The bank turns the path (coordinated turn), the rudder adds a little.
        const double turn = kGravity * std::tan(s->roll_deg * kDeg) / std::max(s->speed_mps, kMinSpeed) / kDeg;
        s->yaw_deg = wrap_degrees(s->yaw_deg + (turn + clamp1(c.yaw) * kYawRate) * h);
        // Along the path: thrust, drag, and the weight's component (climbing costs speed).
        const double accel = s->throttle * kMaxThrust - kDrag * s->speed_mps * s->speed_mps -
                             kGravity * std::sin(s->pitch_deg * kDeg);
        s->speed_mps = std::clamp(s->speed_mps + accel * h, kMinSpeed, kMaxSpeed);
        const auto f = host::direction_from_angles(s->yaw_deg, s->pitch_deg);
        for (int k = 0; k < 3; ++k) s->position[size_t(k)] += f[size_t(k)] * s->speed_mps * h;
        // The ground: never below 5 m (the terrain's height is the scene's, not known here).
        if (s->position[1] < 5.0) {
            s->position[1] = 5.0;
            s->pitch_deg = std::max(s->pitch_deg, 0.0);
        }
        s->position[1] = std::min(s->position[1], 30000.0);
    }
}

void camera_for(const AircraftState& a, CameraMode mode, std::array<double, 3>* position, host::CameraPose* pose) {
    pose->yaw_deg = a.yaw_deg;
    pose->pitch_deg = a.pitch_deg;
    pose->roll_deg = a.roll_deg;
    *position = a.position;
    if (mode == CameraMode::Chase) {
        // 60 m behind and 15 m above, level, looking where the aircraft flies.
        const auto f = host::direction_from_angles(a.yaw_deg, 0.0);
        for (int k = 0; k < 3; ++k) (*position)[size_t(k)] -= f[size_t(k)] * 60.0;
        (*position)[1] += 15.0;
        pose->pitch_deg = std::clamp(a.pitch_deg * 0.5 - 5.0, -89.0, 89.0);
        pose->roll_deg = 0.0;
    }
}

} // namespace sim
