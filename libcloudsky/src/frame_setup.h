// Turns a csk_frame and the effective settings into the cloud pass's uniforms. All world
// coordinates stay in double here; the GPU receives only camera-relative values and
// offsets wrapped by their periods (docs/architecture.md, "Precision at world scale").
// Pure CPU code: unit-tested without a GPU.
#pragma once

#include "api/settings.h"
#include "csk_shader_interface.h"

#include <cloudsky/cloudsky.h>

namespace csk {

struct FrameSetup {
    gpu::FrameUniforms uniforms{};
    uint32_t flags = 0; // CSK_FLAG_* of the cloud pass (without CSK_FLAG_CLOUD_OUTPUT)
};

// Validates the numeric content of `frame` (camera, matrices, sun, time) and computes the
// uniforms for an output of width x height. On error fills `problem`.
csk_result setup_frame(const csk_frame& frame, const csk_settings& effective, uint32_t width,
                       uint32_t height, FrameSetup* out, Problem* problem);

// x - period * floor(x / period), in [0, period).
double wrap_period(double x, double period);

} // namespace csk
