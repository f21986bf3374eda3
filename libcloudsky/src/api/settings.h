// Settings validation shared by the C API and the context.
#pragma once

#include <cloudsky/cloudsky.h>

namespace csk {

// The first problem found, for the log and for csk_settings_validate's message.
struct Problem {
    csk_log_id id = CSK_LOG_ID_NONE;
    char message[256] = "";
};

// Checks every field; on success writes the effective values (zeros of [0 = preset]
// fields replaced by the preset's values, enums resolved) to `effective` if non-null.
csk_result validate_settings(const csk_settings* in, csk_settings* effective, Problem* problem);

// True for the partial-zero trap: a struct with some [look] fields set and neither sun nor
// ambient light (a zeroed struct filled in part), which renders a black sky. The context
// warns (CSK_LOG_ID_SETTINGS_LOOK_PARTIAL); the settings are valid all the same.
bool look_partially_zeroed(const csk_settings& in);
constexpr const char* kLookPartiallyZeroed =
    "%s: sun_intensity and ambient are 0 while other [look] fields are set: the clouds and sky get no light "
    "(a zeroed csk_settings filled in part? CSK_SETTINGS_INIT(preset) keeps the preset's look)";

} // namespace csk
