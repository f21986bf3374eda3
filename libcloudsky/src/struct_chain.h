// The one rule for `next` chains, applied by every call that takes a struct: each chained
// struct must be of a type this library version defines as an extension of the struct it
// hangs from; anything else is refused (CSK_LOG_ID_UNKNOWN_STRUCTURE). This version
// defines no extension structs, so every non-NULL `next` is refused.
#pragma once

#include "core/log.h"
#include "core/raw_enum.h"

#include <cloudsky/cloudsky.h>

namespace csk {

// `owner` names the struct for messages ("frame", "settings"); `owner_type` its C type.
inline csk_result check_chain(const Logger& log, const void* next, const char* owner, const char* owner_type) {
    if (!next) return CSK_SUCCESS;
    const auto* header = static_cast<const csk_chain_header*>(next);
    return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_STRUCTURE,
                    "%s->next holds a struct of type %u, which cloudsky %u.%u.%u does not define as an extension "
                    "of %s",
                    owner, raw_enum(header->type), CSK_HEADER_VERSION_MAJOR, CSK_HEADER_VERSION_MINOR,
                    CSK_HEADER_VERSION_PATCH, owner_type);
}

} // namespace csk
