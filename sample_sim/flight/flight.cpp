#include "flight.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace sim {
namespace {

using nlohmann::json;

bool finite_number(const json& v, double lo, double hi, double* out) {
    if (!v.is_number()) return false;
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) return false;
    *out = d;
    return true;
}

bool unknown_keys(const json& object, std::initializer_list<const char*> known, const std::string& where,
                  std::string* error) {
    for (auto it = object.begin(); it != object.end(); ++it) {
        bool found = false;
        for (const char* k : known) found = found || it.key() == k;
        if (!found) {
            *error = where + ": unknown key \"" + it.key() + "\"";
            return true;
        }
    }
    return false;
}

// The shorter way from a to b, in degrees.
double angle_delta(double a, double b) {
    double d = std::fmod(b - a, 360.0);
    if (d > 180.0) d -= 360.0;
    if (d < -180.0) d += 360.0;
    return d;
}

} // namespace

bool parse_flight(const std::string& text, Flight* out, std::string* error) {
    const json doc = json::parse(text, nullptr, false);
    if (doc.is_discarded()) {
        *error = "not valid JSON";
        return false;
    }
    if (!doc.is_object()) {
        *error = "the document must be a JSON object";
        return false;
    }
    if (unknown_keys(doc, {"version", "fov_deg", "loop", "keyframes"}, "flight", error)) return false;
    double version = 0.0;
    if (!doc.contains("version") || !finite_number(doc["version"], 1, 1, &version)) {
        *error = "\"version\" must be 1";
        return false;
    }
    Flight f;
    if (doc.contains("fov_deg") && !finite_number(doc["fov_deg"], 0.01, 179.0, &f.fov_deg)) {
        *error = "\"fov_deg\" must be a number in 0.01..179";
        return false;
    }
    if (doc.contains("loop")) {
        if (!doc["loop"].is_boolean()) {
            *error = "\"loop\" must be true or false";
            return false;
        }
        f.loop = doc["loop"].get<bool>();
    }
    if (!doc.contains("keyframes") || !doc["keyframes"].is_array() || doc["keyframes"].empty()) {
        *error = "\"keyframes\" must be a non-empty array";
        return false;
    }
    const json& keys = doc["keyframes"];
    if (keys.size() > 100000) {
        *error = "more than 100000 keyframes";
        return false;
    }
    for (size_t i = 0; i < keys.size(); ++i) {
        const std::string where = "keyframe " + std::to_string(i);
        const json& k = keys[i];
        if (!k.is_object()) {
            *error = where + ": must be an object";
            return false;
        }
        if (unknown_keys(k, {"t", "position", "yaw", "pitch", "roll"}, where, error)) return false;
        Keyframe key;
        if (!k.contains("t") || !finite_number(k["t"], -1e9, 1e9, &key.t)) {
            *error = where + ": \"t\" must be a finite number of seconds";
            return false;
        }
        if (!k.contains("position") || !k["position"].is_array() || k["position"].size() != 3) {
            *error = where + ": \"position\" must be [x, y, z] in metres";
            return false;
        }
        for (size_t c = 0; c < 3; ++c)
            if (!finite_number(k["position"][c], -1e12, 1e12, &key.position[c])) {
                *error = where + ": \"position\" must hold three finite numbers (|v| <= 1e12 m)";
                return false;
            }
        const struct {
            const char* name;
            double lo, hi;
            double* value;
        } angles[3] = {{"yaw", -1e6, 1e6, &key.yaw_deg}, {"pitch", -90.0, 90.0, &key.pitch_deg},
                       {"roll", -1e6, 1e6, &key.roll_deg}};
        for (const auto& a : angles)
            if (k.contains(a.name) && !finite_number(k[a.name], a.lo, a.hi, a.value)) {
                *error = where + ": \"" + a.name + "\" must be a finite angle in degrees" +
                         (a.hi == 90.0 ? " in -90..90" : "");
                return false;
            }
        if (!f.keyframes.empty() && !(key.t > f.keyframes.back().t)) {
            *error = where + ": t = " + std::to_string(key.t) + " is not after the previous keyframe's " +
                     std::to_string(f.keyframes.back().t) + " (keyframes must be in time order)";
            return false;
        }
        f.keyframes.push_back(key);
    }
    *out = std::move(f);
    return true;
}

bool load_flight(const std::string& path, Flight* out, std::string* error) {
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        *error = path + ": cannot be read";
        return false;
    }
    std::ostringstream text;
    text << file.rdbuf();
    if (!parse_flight(text.str(), out, error)) {
        *error = path + ": " + *error;
        return false;
    }
    return true;
}

FlightPose sample_flight(const Flight& f, double t) {
    const auto& k = f.keyframes;
    FlightPose out;
    out.pose.fov_y_deg = f.fov_deg;
    if (k.size() == 1 || !(t > 0.0 && f.duration() > 0.0)) {
        const Keyframe& a = k.front();
        out.position = a.position;
        out.pose.yaw_deg = a.yaw_deg;
        out.pose.pitch_deg = a.pitch_deg;
        out.pose.roll_deg = a.roll_deg;
        if (!(t > 0.0) || k.size() == 1) return out;
    }
    double time = k.front().t + t;
    if (f.loop && f.duration() > 0.0) time = k.front().t + std::fmod(t, f.duration());
    if (time >= k.back().t) {
        const Keyframe& b = k.back();
        out.position = b.position;
        out.pose.yaw_deg = b.yaw_deg;
        out.pose.pitch_deg = b.pitch_deg;
        out.pose.roll_deg = b.roll_deg;
        return out;
    }
    size_t i = 0;
    while (i + 2 < k.size() && k[i + 1].t <= time) ++i;
    const Keyframe& a = k[i];
    const Keyframe& b = k[i + 1];
    const double s = (time - a.t) / (b.t - a.t);
    // Catmull-Rom through the keyframes (the ends repeat), on uneven times: tangents scaled
    // to each segment's duration.
    const Keyframe& p0 = i > 0 ? k[i - 1] : a;
    const Keyframe& p3 = i + 2 < k.size() ? k[i + 2] : b;
    const double dt = b.t - a.t;
    for (size_t c = 0; c < 3; ++c) {
        const double m1 = i > 0 ? (b.position[c] - p0.position[c]) / (b.t - p0.t) * dt : b.position[c] - a.position[c];
        const double m2 = i + 2 < k.size() ? (p3.position[c] - a.position[c]) / (p3.t - a.t) * dt
                                           : b.position[c] - a.position[c];
        const double s2 = s * s, s3 = s2 * s;
        out.position[c] = (2 * s3 - 3 * s2 + 1) * a.position[c] + (s3 - 2 * s2 + s) * m1 +
                          (-2 * s3 + 3 * s2) * b.position[c] + (s3 - s2) * m2;
    }
    out.pose.yaw_deg = a.yaw_deg + s * angle_delta(a.yaw_deg, b.yaw_deg);
    out.pose.pitch_deg = a.pitch_deg + s * (b.pitch_deg - a.pitch_deg);
    out.pose.roll_deg = a.roll_deg + s * angle_delta(a.roll_deg, b.roll_deg);
    return out;
}

const char* default_flight_json() {
    // Over the default scene (sample_sim/scene/default_scene.cpp): from behind the aircraft
    // ahead of the runway, a climb north through the cloud layer (1500-4000 m), a banked turn
    // east past the mountain (summit 3000 m, 8 km north), level above the layer. ~250 m/s.
    return R"({
  "version": 1,
  "fov_deg": 60,
  "keyframes": [
    {"t": 0,  "position": [0, 350, 0],         "yaw": 0,  "pitch": 8,  "roll": 0},
    {"t": 8,  "position": [0, 700, -2000],     "yaw": 0,  "pitch": 10, "roll": 0},
    {"t": 16, "position": [300, 1500, -4000],  "yaw": 8,  "pitch": 10, "roll": 5},
    {"t": 24, "position": [1200, 2600, -5800], "yaw": 30, "pitch": 6,  "roll": 25},
    {"t": 32, "position": [3200, 3600, -7000], "yaw": 60, "pitch": 4,  "roll": 20},
    {"t": 40, "position": [5600, 4300, -7600], "yaw": 80, "pitch": 0,  "roll": 0}
  ]
})";
}

} // namespace sim
