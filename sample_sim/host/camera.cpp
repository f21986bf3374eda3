#include "camera.h"

#include <cmath>

namespace host {
namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

std::array<double, 3> direction_from_angles(double azimuth_deg, double elevation_deg) {
    const double a = azimuth_deg * kDegToRad, e = elevation_deg * kDegToRad;
    return {std::sin(a) * std::cos(e), std::sin(e), -std::cos(a) * std::cos(e)};
}

void camera_basis(const CameraPose& pose, double right[3], double up[3], double forward[3]) {
    const auto f = direction_from_angles(pose.yaw_deg, pose.pitch_deg);
    const double yaw = pose.yaw_deg * kDegToRad;
    const double r[3] = {std::cos(yaw), 0.0, std::sin(yaw)};
    // up = right x forward
    const double u[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]};
    // Roll turns right and up about forward (clockwise seen from behind: right goes down).
    const double c = std::cos(pose.roll_deg * kDegToRad), s = std::sin(pose.roll_deg * kDegToRad);
    for (int i = 0; i < 3; ++i) {
        right[i] = c * r[i] - s * u[i];
        up[i] = c * u[i] + s * r[i];
        forward[i] = f[size_t(i)];
    }
}

std::array<float, 16> view_matrix(const CameraPose& pose) {
    double r[3], u[3], f[3];
    camera_basis(pose, r, u, f);
    std::array<float, 16> m{};
    for (int c = 0; c < 3; ++c) {
        m[c * 4 + 0] = float(r[c]);
        m[c * 4 + 1] = float(u[c]);
        m[c * 4 + 2] = float(-f[c]);
    }
    m[15] = 1.0f;
    return m;
}

std::array<float, 16> projection_matrix(const CameraPose& pose, double aspect, bool reversed_z) {
    const double focal = 1.0 / std::tan(0.5 * pose.fov_y_deg * kDegToRad);
    const double near_plane = 0.5, far_plane = 1.0e6;
    std::array<float, 16> m{};
    m[0] = float(focal / aspect);
    m[5] = float(-focal); // Vulkan clip space: y down
    m[11] = -1.0f;
    if (reversed_z) {
        m[10] = 0.0f;
        m[14] = float(near_plane);
    } else {
        m[10] = float(far_plane / (near_plane - far_plane));
        m[14] = float(near_plane * far_plane / (near_plane - far_plane));
    }
    return m;
}

} // namespace host
