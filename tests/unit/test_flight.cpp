// Scripted flights (sample_sim/flight): the file format's rules and the interpolation.
#include "flight/flight.h"
#include "flight/flight_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

sim::Flight parse_ok(const std::string& text) {
    sim::Flight f;
    std::string error;
    EXPECT_TRUE(sim::parse_flight(text, &f, &error)) << error;
    return f;
}

TEST(Flight, TheDefaultFlightParsesAndPassesThroughItsKeyframes) {
    const sim::Flight f = parse_ok(sim::default_flight_json());
    ASSERT_GE(f.keyframes.size(), 3u);
    EXPECT_GT(f.duration(), 10.0);
    for (const sim::Keyframe& k : f.keyframes) {
        const sim::FlightPose p = sim::sample_flight(f, k.t - f.keyframes.front().t);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(p.position[c], k.position[c], 1e-6) << "t = " << k.t;
        EXPECT_NEAR(p.pose.yaw_deg, k.yaw_deg, 1e-9);
        EXPECT_NEAR(p.pose.pitch_deg, k.pitch_deg, 1e-9);
        EXPECT_NEAR(p.pose.roll_deg, k.roll_deg, 1e-9);
    }
    // It climbs through the cloud layer of the presets (1500-4000 m).
    EXPECT_LT(f.keyframes.front().position[1], 1500.0);
    EXPECT_GT(f.keyframes.back().position[1], 4000.0);
    // Smooth: no jump between samples 1/60 s apart.
    sim::FlightPose previous = sim::sample_flight(f, 0.0);
    for (double t = 1.0 / 60.0; t <= f.duration(); t += 1.0 / 60.0) {
        const sim::FlightPose p = sim::sample_flight(f, t);
        double step = 0.0;
        for (int c = 0; c < 3; ++c) step += (p.position[c] - previous.position[c]) * (p.position[c] - previous.position[c]);
        EXPECT_LT(std::sqrt(step), 10.0) << "t = " << t; // under 600 m/s
        previous = p;
    }
}

TEST(Flight, AnglesTakeTheShorterWayAndTheEndsHold) {
    const sim::Flight f = parse_ok(R"({"version": 1, "fov_deg": 45, "keyframes": [
        {"t": 10, "position": [0, 100, 0], "yaw": 350},
        {"t": 20, "position": [100, 100, 0], "yaw": 10, "roll": 30}]})");
    EXPECT_DOUBLE_EQ(f.fov_deg, 45.0);
    const sim::FlightPose mid = sim::sample_flight(f, 5.0);
    EXPECT_NEAR(std::fmod(mid.pose.yaw_deg + 360.0, 360.0), 0.0, 1e-9);
    EXPECT_NEAR(mid.pose.roll_deg, 15.0, 1e-9);
    EXPECT_NEAR(mid.position[0], 50.0, 1e-9); // two keyframes: a straight line
    EXPECT_DOUBLE_EQ(mid.pose.fov_y_deg, 45.0);
    EXPECT_DOUBLE_EQ(sim::sample_flight(f, -3.0).position[0], 0.0);
    EXPECT_DOUBLE_EQ(sim::sample_flight(f, 99.0).position[0], 100.0);
}

TEST(Flight, ALoopingFlightWraps) {
    const sim::Flight f = parse_ok(R"({"version": 1, "loop": true, "keyframes": [
        {"t": 0, "position": [0, 0, 0]}, {"t": 4, "position": [40, 0, 0]}]})");
    EXPECT_NEAR(sim::sample_flight(f, 5.0).position[0], 10.0, 1e-9);
}

TEST(Flight, BadFilesAreRefusedWithAReason) {
    const struct {
        const char* text;
        const char* expect; // a piece of the message
    } cases[] = {
        {"", "JSON"},
        {"{\"version\": 1, \"keyframes\": [", "JSON"},
        {"[]", "object"},
        {"{\"keyframes\": [{\"t\": 0, \"position\": [0, 0, 0]}]}", "version"},
        {"{\"version\": 2, \"keyframes\": [{\"t\": 0, \"position\": [0, 0, 0]}]}", "version"},
        {"{\"version\": 1, \"keyframes\": []}", "keyframes"},
        {"{\"version\": 1, \"keyframe\": [{\"t\": 0, \"position\": [0, 0, 0]}]}", "unknown key \"keyframe\""},
        {"{\"version\": 1, \"keyframes\": [{\"t\": 0, \"position\": [0, 0, 0], \"yw\": 3}]}", "unknown key \"yw\""},
        {"{\"version\": 1, \"keyframes\": [{\"t\": 1, \"position\": [0, 0, 0]}, {\"t\": 0, \"position\": [0, 0, 0]}]}",
         "time order"},
        {"{\"version\": 1, \"keyframes\": [{\"t\": 1, \"position\": [0, 0, 0]}, {\"t\": 1, \"position\": [0, 0, 0]}]}",
         "time order"},
        {"{\"version\": 1, \"keyframes\": [{\"t\": 0, \"position\": [0, 0]}]}", "position"},
        {"{\"version\": 1, \"keyframes\": [{\"t\": 0, \"position\": [0, \"a\", 0]}]}", "position"},
        {"{\"version\": 1, \"keyframes\": [{\"t\": 0, \"position\": [0, 1e400, 0]}]}", "JSON"}, // beyond double: not JSON to the parser
        {"{\"version\": 1, \"keyframes\": [{\"position\": [0, 0, 0]}]}", "\"t\""},
        {"{\"version\": 1, \"keyframes\": [{\"t\": 0, \"position\": [0, 0, 0], \"pitch\": 91}]}", "pitch"},
        {"{\"version\": 1, \"fov_deg\": 0, \"keyframes\": [{\"t\": 0, \"position\": [0, 0, 0]}]}", "fov_deg"},
        {"{\"version\": 1, \"loop\": 1, \"keyframes\": [{\"t\": 0, \"position\": [0, 0, 0]}]}", "loop"},
        {"{\"version\": 1, \"keyframes\": [3]}", "object"},
    };
    for (const auto& c : cases) {
        sim::Flight f;
        std::string error;
        EXPECT_FALSE(sim::parse_flight(c.text, &f, &error)) << c.text;
        EXPECT_NE(error.find(c.expect), std::string::npos) << c.text << " -> " << error;
    }
    sim::Flight f;
    std::string error;
    EXPECT_FALSE(sim::load_flight("/nonexistent/flight.json", &f, &error));
    EXPECT_NE(error.find("/nonexistent/flight.json"), std::string::npos) << error;
}

TEST(FlightModel, StaysFiniteAndInsideItsEnvelopeOverALongFlight) {
    sim::AircraftState a;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> input(-1.5, 1.5);
    sim::Controls c;
    double lowest = 1e30, highest = -1e30;
    for (int frame = 0; frame < 60 * 60 * 60; ++frame) { // an hour at 60 fps
        if (frame % 90 == 0) c = {input(rng), input(rng), input(rng), input(rng)};
        sim::step_aircraft(&a, c, 1.0 / 60.0);
        for (double v : {a.position[0], a.position[1], a.position[2], a.yaw_deg, a.pitch_deg, a.roll_deg, a.speed_mps})
            ASSERT_TRUE(std::isfinite(v)) << "frame " << frame;
        lowest = std::min(lowest, a.position[1]);
        highest = std::max(highest, a.position[1]);
        ASSERT_GE(a.speed_mps, 40.0);
        ASSERT_LE(a.speed_mps, 400.0);
        ASSERT_LE(std::fabs(a.pitch_deg), 60.0);
        ASSERT_LE(std::fabs(a.roll_deg), 80.0);
    }
    std::printf("an hour of random inputs: altitude %.0f..%.0f m, speed %.0f m/s at the end\n", lowest, highest,
                a.speed_mps);
    EXPECT_GE(lowest, 5.0);
    // Bad inputs do nothing strange.
    sim::step_aircraft(&a, {std::nan(""), INFINITY, -INFINITY, 0.0}, std::nan(""));
    sim::step_aircraft(&a, {std::nan(""), INFINITY, -INFINITY, 0.0}, 1e9);
    for (double v : {a.position[0], a.position[1], a.position[2], a.yaw_deg, a.pitch_deg, a.roll_deg, a.speed_mps})
        EXPECT_TRUE(std::isfinite(v));
}

TEST(FlightModel, FullThrottleLevelFlightSettlesAndTheChaseCameraIsBehind) {
    sim::AircraftState a;
    a.pitch_deg = 0.0;
    a.throttle = 1.0;
    for (int i = 0; i < 60 * 120; ++i) sim::step_aircraft(&a, {}, 1.0 / 60.0);
    EXPECT_NEAR(a.speed_mps, 250.0, 5.0); // thrust balances drag
    std::array<double, 3> camera;
    host::CameraPose pose;
    sim::camera_for(a, sim::CameraMode::Chase, &camera, &pose);
    const auto f = host::direction_from_angles(a.yaw_deg, 0.0);
    double along = 0.0;
    for (int c = 0; c < 3; ++c) along += (a.position[size_t(c)] - camera[size_t(c)]) * f[size_t(c)];
    EXPECT_NEAR(along, 60.0, 1e-6);
    EXPECT_GT(camera[1], a.position[1]);
}

} // namespace
