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

} // namespace csk
