#include "log.h"

#include <cstdarg>
#include <cstdio>

namespace csk {

void Logger::log(csk_log_level level, csk_log_id id, const char* fmt, ...) const {
    if (!fn) return;
    char message[512];
    va_list args;
    va_start(args, fmt);
    std::vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    fn(user_data, level, id, message);
}

} // namespace csk
