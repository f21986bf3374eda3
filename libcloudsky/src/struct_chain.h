// The one rule for `next` chains, applied by every call that takes a struct: each chained
// struct must be of a type this library version defines as an extension of the struct it
// hangs from; anything else is refused (CSK_LOG_ID_UNKNOWN_STRUCTURE). This version
// defines these extension structs: csk_vk_scene of csk_frame; csk_vk_weather_map_create_info
// and csk_vk_layer_weather_create_info of csk_vk_context_create_info, and
// csk_view_timings_create_info and csk_vk_cloud_shadow_create_info of csk_view_create_info
// (check_chain_of); csk_weather_layer of csk_weather_update and csk_vk_weather_image_update
// (check_chain_with); csk_reference_layer_weather of csk_reference_weather (its own walk).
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

// The same rule for a struct that takes one extension of type `allowed`: a chain of exactly
// that struct (whose own `next` must be NULL) is accepted and returned in *found.
inline csk_result check_chain_with(const Logger& log, const void* next, const char* owner, const char* owner_type,
                                   csk_structure_type allowed, const char* allowed_name, const void** found) {
    *found = nullptr;
    if (!next) return CSK_SUCCESS;
    const auto* header = static_cast<const csk_chain_header*>(next);
    if (header->type != allowed) return check_chain(log, next, owner, owner_type);
    if (header->next)
        return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_STRUCTURE,
                        "%s->next is a %s whose own next is not NULL (nothing extends it in cloudsky %u.%u.%u)", owner,
                        allowed_name, CSK_HEADER_VERSION_MAJOR, CSK_HEADER_VERSION_MINOR, CSK_HEADER_VERSION_PATCH);
    *found = next;
    return CSK_SUCCESS;
}

// The same rule for a struct that takes several extensions: a chain of structs of the
// `count` types in `allowed` (names in `allowed_names`), each at most once, in any order;
// found[i] gets the struct of allowed[i] or NULL.
inline csk_result check_chain_of(const Logger& log, const void* next, const char* owner, const char* owner_type,
                                 const csk_structure_type* allowed, const char* const* allowed_names, uint32_t count,
                                 const void** found) {
    for (uint32_t i = 0; i < count; ++i) found[i] = nullptr;
    for (const void* link = next; link; link = static_cast<const csk_chain_header*>(link)->next) {
        const auto* header = static_cast<const csk_chain_header*>(link);
        uint32_t i = 0;
        while (i < count && header->type != allowed[i]) ++i;
        if (i == count) return check_chain(log, link, owner, owner_type);
        if (found[i])
            return log.fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_STRUCTURE,
                            "%s->next chains a %s twice", owner, allowed_names[i]);
        found[i] = link;
    }
    return CSK_SUCCESS;
}

} // namespace csk
