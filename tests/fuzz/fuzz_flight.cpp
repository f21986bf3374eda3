// libFuzzer target: bytes -> sim::parse_flight -> sim::sample_flight (cloudsky-sim --flight).
// Invariants (abort on violation): a refusal says why; an accepted flight has keyframes in
// strictly increasing time, and sampling it anywhere (before, inside, after, looping) gives
// finite positions and angles, pitch within -90..90.
#include "flight/flight.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

[[noreturn]] void violated(const char* what) {
    std::fprintf(stderr, "fuzz_flight: invariant violated: %s\n", what);
    std::abort();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    sim::Flight flight;
    std::string error;
    if (!sim::parse_flight(text, &flight, &error)) {
        if (error.empty()) violated("a refusal without a message");
        return 0;
    }
    for (size_t i = 1; i < flight.keyframes.size(); ++i)
        if (!(flight.keyframes[i].t > flight.keyframes[i - 1].t)) violated("keyframes out of time order");
    const double d = flight.duration();
    for (double t : {-1.0, 0.0, 0.25 * d, 0.5 * d, d, 1.5 * d + 1.0, 1e9}) {
        const sim::FlightPose p = sim::sample_flight(flight, t);
        for (double v : {p.position[0], p.position[1], p.position[2], p.pose.yaw_deg, p.pose.pitch_deg, p.pose.roll_deg})
            if (!std::isfinite(v)) violated("a sampled pose is not finite");
        if (p.pose.pitch_deg < -90.0 || p.pose.pitch_deg > 90.0) violated("pitch outside -90..90");
    }
    return 0;
}
