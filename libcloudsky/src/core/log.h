// Diagnostics through the host's log callback, with stable message IDs.
#pragma once

#include <cloudsky/cloudsky.h>

namespace csk {

struct Logger {
    csk_log_fn fn = nullptr;
    void* user_data = nullptr;

    // printf-style; a no-op without a callback. Messages longer than 511 bytes are cut.
    void log(csk_log_level level, csk_log_id id, const char* fmt, ...) const
#if defined(__GNUC__)
        __attribute__((format(printf, 4, 5)))
#endif
        ;

    // Logs an error and returns `result`, for `return logger.fail(...)`.
    template <typename... Args>
    csk_result fail(csk_result result, csk_log_id id, const char* fmt, Args... args) const {
        if constexpr (sizeof...(Args) == 0) {
            log(CSK_LOG_LEVEL_ERROR, id, "%s", fmt);
        } else {
            log(CSK_LOG_LEVEL_ERROR, id, fmt, args...);
        }
        return result;
    }
};

} // namespace csk
