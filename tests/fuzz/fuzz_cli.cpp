// libFuzzer target: bytes -> argv -> sim::parse_command_line (cloudsky-sim's command line).
//
// The bytes are split into arguments at NUL and ASCII whitespace (empty pieces between two
// NULs are kept, as a shell can pass ""), at most kMaxArguments of them, after argv[0].
// Invariants (abort on violation): the parser returns Ok or BadArguments; BadArguments comes
// with a message; on Ok the settings are complete and valid (csk_settings_validate accepts
// them and changes nothing), and the frame request is inside the documented limits.
#include "cli.h"

#include <cloudsky/cloudsky.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

constexpr size_t kMaxArguments = 64;

[[noreturn]] void violated(const char* what, const std::string& detail) {
    std::fprintf(stderr, "fuzz_cli: invariant violated: %s: %s\n", what, detail.c_str());
    std::abort();
}

bool is_space(uint8_t c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

std::vector<std::string> split(const uint8_t* data, size_t size) {
    std::vector<std::string> args;
    std::string current;
    bool in_word = false;
    for (size_t i = 0; i < size && args.size() < kMaxArguments; ++i) {
        const uint8_t c = data[i];
        if (c == 0) { // NUL always ends an argument, even an empty one
            args.push_back(current);
            current.clear();
            in_word = false;
        } else if (is_space(c)) {
            if (in_word) args.push_back(current);
            current.clear();
            in_word = false;
        } else {
            current.push_back(char(c));
            in_word = true;
        }
    }
    if (in_word && args.size() < kMaxArguments) args.push_back(current);
    return args;
}

std::string joined(const std::vector<std::string>& args) {
    std::string s;
    for (const auto& a : args) s += "[" + a + "]";
    return s;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::vector<std::string> args = split(data, size);
    std::vector<const char*> argv;
    argv.push_back("cloudsky-sim");
    for (const auto& a : args) argv.push_back(a.c_str());
    argv.push_back(nullptr); // like a real argv; argc excludes it

    sim::Options options;
    std::string error;
    const sim::ParseStatus status = sim::parse_command_line(int(argv.size() - 1), argv.data(), &options, &error);
    if (status == sim::ParseStatus::BadArguments) {
        if (error.empty()) violated("BadArguments without a message", joined(args));
        return 0;
    }
    if (status != sim::ParseStatus::Ok) violated("neither Ok nor BadArguments", joined(args));

    csk_settings again{};
    const char* message = nullptr;
    if (csk_settings_validate(&options.settings, &again, &message) != CSK_SUCCESS)
        violated("Ok with settings that do not validate", std::string(message ? message : "") + " " + joined(args));
    for (uint32_t i = 0; i < csk_param_count(); ++i) {
        double a = 0.0, b = 0.0;
        csk_param_get(&options.settings, i, &a);
        csk_param_get(&again, i, &b);
        if (a != b) violated("Ok with settings that are not the effective ones", joined(args));
    }
    const host::FrameRequest& q = options.request;
    if (q.width < 1 || q.width > 16384 || q.height < 1 || q.height > 16384)
        violated("Ok with an image size outside 1..16384", joined(args));
    if (q.frames < 1 || !(q.fps > 0.0) || !std::isfinite(q.fps) || !std::isfinite(q.time_s))
        violated("Ok with a frame count, rate or time out of range", joined(args));
    if (options.frames_in_flight < 1 || options.frames_in_flight > 8)
        violated("Ok with frames in flight outside 1..8", joined(args));
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(q.camera[size_t(k)]) || !std::isfinite(q.velocity[size_t(k)]))
            violated("Ok with a camera position or velocity not finite", joined(args));
    if (!std::isfinite(q.pose.yaw_deg) || !(q.pose.pitch_deg >= -90.0 && q.pose.pitch_deg <= 90.0) ||
        !(q.pose.fov_y_deg > 0.0 && q.pose.fov_y_deg < 180.0))
        violated("Ok with a camera pose out of range", joined(args));
    if (!(options.exposure > 0.0) || !std::isfinite(options.exposure))
        violated("Ok with an exposure that is not a positive number", joined(args));
    return 0;
}
