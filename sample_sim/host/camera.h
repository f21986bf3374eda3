// Camera and sun conventions shared by our hosts (docs/architecture.md, "Conventions"):
// Y up; yaw in the horizontal plane from -Z toward +X; pitch positive upward; sun azimuth
// like yaw, so yaw A with sun azimuth A faces the sun. Angles in degrees here.
#pragma once

#include <array>

namespace host {

struct CameraPose {
    double yaw_deg = 0.0;
    double pitch_deg = 0.0;
    double fov_y_deg = 60.0; // vertical field of view
    double roll_deg = 0.0;   // about the view direction, clockwise as seen from behind
};

// The camera's unit axes in world space: right, up, forward.
void camera_basis(const CameraPose& pose, double right[3], double up[3], double forward[3]);

// Unit vector for an azimuth (from -Z toward +X) and an elevation, both in degrees.
std::array<double, 3> direction_from_angles(double azimuth_deg, double elevation_deg);

// Column-major world-to-view rotation (view space: +X right, +Y up, looking -Z).
std::array<float, 16> view_matrix(const CameraPose& pose);

// Column-major Vulkan perspective projection (y down, depth 0..1): standard Z (near 0.5 m
// at 0, far 1e6 m at 1), or reversed Z with an infinite far plane (near at 1, infinity at 0).
std::array<float, 16> projection_matrix(const CameraPose& pose, double aspect, bool reversed_z = false);

} // namespace host
