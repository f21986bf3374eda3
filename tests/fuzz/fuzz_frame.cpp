// libFuzzer target: bytes -> csk_frame -> csk::setup_frame (the CPU side of every rendered
// frame) and csk_reference_render (the CPU renderer) at 1x1 pixel.
//
// The bytes overwrite, from the start, this little-endian record (a short input leaves the
// rest of a sensible frame in place: camera at 350 m, looking toward -Z, 60 degree
// perspective, sun overhead):
//   [0, 24)    camera_position, 3 doubles
//   [24, 88)   view_matrix, 16 floats
//   [88, 152)  projection_matrix, 16 floats
//   [152, 164) sun_direction, 3 floats
//   [164, 172) time_s, double
//   [172, 180) frame_index, uint64
//   [180]      preset of the settings (% CSK_PRESET_COUNT_; default high)
// Invariants (abort on violation): on success every float of the uniforms is finite, the
// noise and weather offsets lie in [0, period], the sun is a unit vector; on failure the
// problem has a message; csk_reference_render fails exactly when setup_frame fails, and on
// success its pixel is finite and non-negative.
#include "frame_setup.h"

#include <cloudsky/cloudsky_reference.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

constexpr size_t kRecordSize = 181;

[[noreturn]] void violated(const char* what, const char* detail) {
    std::fprintf(stderr, "fuzz_frame: invariant violated: %s%s%s\n", what, detail ? ": " : "", detail ? detail : "");
    std::abort();
}

struct Record {
    csk_frame frame{};
    csk_preset preset = CSK_PRESET_HIGH;
};

void default_record(uint8_t* bytes) {
    const double camera[3] = {0.0, 350.0, 0.0};
    float view[16] = {};
    view[0] = view[5] = view[10] = view[15] = 1.0f;
    const float focal = 1.7320508f; // 1 / tan(30 degrees)
    const float near_plane = 0.5f, far_plane = 1.0e6f;
    float projection[16] = {};
    projection[0] = focal;
    projection[5] = -focal;
    projection[10] = far_plane / (near_plane - far_plane);
    projection[11] = -1.0f;
    projection[14] = near_plane * far_plane / (near_plane - far_plane);
    const float sun[3] = {0.0f, 1.0f, 0.0f};
    const double time_s = 100.0;
    const uint64_t frame_index = 7;
    std::memcpy(bytes + 0, camera, sizeof camera);
    std::memcpy(bytes + 24, view, sizeof view);
    std::memcpy(bytes + 88, projection, sizeof projection);
    std::memcpy(bytes + 152, sun, sizeof sun);
    std::memcpy(bytes + 164, &time_s, sizeof time_s);
    std::memcpy(bytes + 172, &frame_index, sizeof frame_index);
    bytes[180] = uint8_t(CSK_PRESET_HIGH);
}

Record parse(const uint8_t* data, size_t size) {
    uint8_t bytes[kRecordSize];
    default_record(bytes);
    std::memcpy(bytes, data, size < kRecordSize ? size : kRecordSize);
    Record r;
    std::memcpy(r.frame.camera_position, bytes + 0, 24);
    std::memcpy(r.frame.view_matrix, bytes + 24, 64);
    std::memcpy(r.frame.projection_matrix, bytes + 88, 64);
    std::memcpy(r.frame.sun_direction, bytes + 152, 12);
    std::memcpy(&r.frame.time_s, bytes + 164, 8);
    std::memcpy(&r.frame.frame_index, bytes + 172, 8);
    r.preset = csk_preset(bytes[180] % CSK_PRESET_COUNT_);
    return r;
}

void check_offsets(const glm::vec4& v, int components, double period, const char* what) {
    const float limit = float(period);
    for (int i = 0; i < components; ++i) {
        if (!(v[i] >= 0.0f && v[i] <= limit)) {
            char detail[128];
            std::snprintf(detail, sizeof detail, "%s[%d] = %.9g, period %.17g", what, i, double(v[i]), period);
            violated("offset outside [0, period]", detail);
        }
    }
}

void check_uniforms(const csk::gpu::FrameUniforms& u, const csk_settings& s) {
    // The float part: the matrix and every vec4 before `counts` (counts and extent, the
    // uvec4 tail, hold integers).
    constexpr size_t kFloats = offsetof(csk::gpu::FrameUniforms, counts) / sizeof(float);
    static_assert(kFloats >= 16 && kFloats % 4 == 0, "FrameUniforms starts with mat4/vec4 members");
    float floats[kFloats];
    std::memcpy(floats, &u, sizeof floats);
    for (size_t i = 0; i < sizeof floats / sizeof floats[0]; ++i) {
        if (!std::isfinite(floats[i])) {
            char detail[96];
            std::snprintf(detail, sizeof detail, "float %zu of FrameUniforms is %g", i, double(floats[i]));
            violated("uniform not finite", detail);
        }
    }
    const double period = s.world_period_m;
    check_offsets(u.base_noise, 3, period / s.base_noise_tiles, "base_noise");
    check_offsets(u.detail_noise, 3, period / s.detail_noise_tiles, "detail_noise");
    check_offsets(u.weather, 2, period, "weather");
    if (!(u.base_noise.w > 0.0f && u.detail_noise.w > 0.0f && u.weather.z > 0.0f))
        violated("noise or weather frequency not positive", nullptr);
    const float sun_length = glm::length(glm::vec3(u.sun));
    if (!(std::fabs(sun_length - 1.0f) < 1e-5f)) violated("sun direction not a unit vector", nullptr);
    if (!(u.geometry.x > 0.0f)) violated("planet radius + altitude not positive", nullptr);
    if (u.extent.x != 1u || u.extent.y != 1u) violated("extent differs from the size asked for", nullptr);
}

csk_settings g_settings[CSK_PRESET_COUNT_];
csk_settings g_effective[CSK_PRESET_COUNT_];

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    for (int p = 0; p < CSK_PRESET_COUNT_; ++p) {
        const char* message = nullptr;
        if (csk_settings_default(csk_preset(p), &g_settings[p]) != CSK_SUCCESS ||
            csk_settings_validate(&g_settings[p], &g_effective[p], &message) != CSK_SUCCESS)
            violated("default settings refused", message);
    }
    // Every preset shares seed 0: one render with every thread builds the reference
    // renderer's noise tables (cached by seed) before the fuzzing starts.
    uint8_t bytes[kRecordSize];
    default_record(bytes);
    const Record r = parse(bytes, sizeof bytes);
    float color[4], cloud[4];
    if (csk_reference_render(&g_settings[CSK_PRESET_HIGH], &r.frame, 1, 1, nullptr, color, cloud) != CSK_SUCCESS)
        violated("reference render of the default frame failed", csk_reference_last_error());
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const Record r = parse(data, size);
    const csk_settings& effective = g_effective[r.preset];

    csk::FrameSetup setup;
    csk::Problem problem;
    const csk_result result = csk::setup_frame(r.frame, effective, 1, 1, &setup, &problem);
    if (result == CSK_SUCCESS) {
        check_uniforms(setup.uniforms, effective);
    } else {
        if (result >= 0) violated("setup_frame failed with a non-negative result", nullptr);
        if (problem.message[0] == '\0') violated("setup_frame failed without a message", nullptr);
        if (problem.id == CSK_LOG_ID_NONE) violated("setup_frame failed without a message ID", problem.message);
    }

    // The reference renderer at its coarsest steps (the invariants do not depend on them),
    // on this thread: the checks are the same, the run is fast.
    csk_reference_options options{};
    options.step_m = 100.0f;
    options.light_step_m = 100.0f;
    options.threads = 1;
    float color[4] = {-1.0f, -1.0f, -1.0f, -1.0f}, cloud[4] = {-1.0f, -1.0f, -1.0f, -1.0f};
    const csk_result reference = csk_reference_render(&g_settings[r.preset], &r.frame, 1, 1, &options, color, cloud);
    if ((reference == CSK_SUCCESS) != (result == CSK_SUCCESS)) {
        char detail[320];
        std::snprintf(detail, sizeof detail, "setup_frame: %s (%s), reference: %s (%s)", csk_result_to_string(result),
                      problem.message, csk_result_to_string(reference), csk_reference_last_error());
        violated("csk_reference_render and setup_frame disagree", detail);
    }
    if (reference == CSK_SUCCESS) {
        for (int c = 0; c < 4; ++c) {
            if (!(std::isfinite(color[c]) && color[c] >= 0.0f) || !(std::isfinite(cloud[c]) && cloud[c] >= 0.0f)) {
                char detail[160];
                std::snprintf(detail, sizeof detail, "color %g %g %g %g, cloud %g %g %g %g", double(color[0]),
                              double(color[1]), double(color[2]), double(color[3]), double(cloud[0]),
                              double(cloud[1]), double(cloud[2]), double(cloud[3]));
                violated("reference pixel not finite and non-negative", detail);
            }
        }
        if (color[3] != 1.0f || cloud[3] > 1.0f) violated("reference alpha outside its range", nullptr);
    } else if (csk_reference_last_error()[0] == '\0') {
        violated("csk_reference_render failed without a message", nullptr);
    }
    return 0;
}
