// Reading enum fields of host structs. A C host may store any 32-bit value in an enum
// field; loading one outside the C++ enum's range is undefined behaviour, so such fields
// are read as integers before they are checked.
#pragma once

#include <cloudsky/cloudsky.h>

#include <cstdint>
#include <cstring>

namespace csk {

template <typename Enum> uint32_t raw_enum(const Enum& field) {
    static_assert(sizeof(Enum) == sizeof(uint32_t), "32-bit enum expected");
    uint32_t value;
    std::memcpy(&value, &field, sizeof value);
    return value;
}

// True when a struct's `type` tag is 0 or `expected`.
template <typename Struct> bool has_type(const Struct& s, csk_structure_type expected) {
    const uint32_t type = raw_enum(s.type);
    return type == 0 || type == uint32_t(expected);
}

} // namespace csk
