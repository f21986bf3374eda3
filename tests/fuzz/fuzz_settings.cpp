// libFuzzer target: bytes -> csk_settings -> csk_settings_validate.
//
// The first byte picks how the struct is built:
//   0: the remaining bytes copied over a zeroed struct, `type` and `next` included;
//   1: the same, then `type` (0 or CSK_STRUCTURE_TYPE_SETTINGS) and `next` (NULL) made
//      valid, so that the fuzzer spends its time on the fields;
//   2: csk_settings_default(preset) then (index, value) pairs through csk_param_set;
//   3: a zeroed struct (every [0 = preset] field left to the preset), then pairs.
// Invariants (abort on violation): a refusal always comes with a message; an accepted struct
// comes back complete: every field finite and inside csk_param_get_info's range (for
// float fields, its limits rounded to float), enums
// resolved to defined values, the layer at least 1 m thick, every given value kept, and
// validating the result again gives the same result.
#include <cloudsky/cloudsky.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace {

[[noreturn]] void violated(const char* what, const char* detail) {
    std::fprintf(stderr, "fuzz_settings: invariant violated: %s%s%s\n", what, detail ? ": " : "",
                 detail ? detail : "");
    std::abort();
}

struct Input {
    const uint8_t* data;
    size_t size;

    bool take(void* out, size_t n) {
        if (size < n) return false;
        std::memcpy(out, data, n);
        data += n;
        size -= n;
        return true;
    }
    uint8_t byte() {
        uint8_t b = 0;
        take(&b, 1);
        return b;
    }
};

uint32_t g_count = 0;

csk_param_info info_of(uint32_t index) {
    csk_param_info info{};
    if (csk_param_get_info(index, &info) != CSK_SUCCESS) violated("csk_param_get_info failed", nullptr);
    return info;
}

double get(const csk_settings& s, uint32_t index) {
    double v = 0.0;
    if (csk_param_get(&s, index, &v) != CSK_SUCCESS) violated("csk_param_get failed", info_of(index).name);
    return v;
}

// A value for parameter `index`: near its bounds most of the time, or any double.
double pick_value(Input& in, uint32_t index) {
    const uint8_t selector = in.byte();
    double raw = 0.0;
    if (selector >= 0xF0 && in.take(&raw, sizeof raw)) return raw;
    if (index >= g_count) return double(selector);
    const csk_param_info info = info_of(index);
    const double inf = std::numeric_limits<double>::infinity();
    switch (selector % 16) {
    case 0: return info.min_value;
    case 1: return info.max_value;
    case 2: return std::nextafter(info.min_value, -inf);
    case 3: return std::nextafter(info.max_value, inf);
    case 4: return double(std::nextafter(float(info.min_value), -HUGE_VALF));
    case 5: return double(std::nextafter(float(info.max_value), HUGE_VALF));
    case 6: return 0.5 * (info.min_value + info.max_value);
    case 7: return info.default_value;
    case 8: return 0.0;
    case 9: return -0.0;
    case 10: return -1.0;
    case 11: return std::floor(info.min_value) + double(in.byte());
    case 12: return info.max_value * 2.0;
    case 13: return double(std::numeric_limits<float>::max());
    case 14: return std::numeric_limits<double>::quiet_NaN();
    default: return double(selector) * 0.25;
    }
}

void apply_pairs(Input& in, csk_settings* s) {
    for (int pairs = 0; pairs < 64 && in.size > 0; ++pairs) {
        const uint32_t index = in.byte() % (g_count + 2); // a few indices past the end too
        const double value = pick_value(in, index);
        const csk_result r = csk_param_set(s, index, value);
        if (index >= g_count) {
            if (r == CSK_SUCCESS) violated("csk_param_set accepted an index past the end", nullptr);
            continue;
        }
        if (r != CSK_SUCCESS) continue;
        const csk_param_info info = info_of(index);
        if (!std::isfinite(value)) violated("csk_param_set accepted a non-finite value", info.name);
        const double expected = info.kind == CSK_PARAM_KIND_FLOAT ? double(float(value)) : value;
        const double stored = get(*s, index);
        if (!(stored == expected)) violated("csk_param_get does not return what csk_param_set wrote", info.name);
    }
}

void check_accepted(const csk_settings& given, const csk_settings& e) {
    if (e.type != CSK_STRUCTURE_TYPE_SETTINGS) violated("effective.type is not CSK_STRUCTURE_TYPE_SETTINGS", nullptr);
    if (e.next != nullptr) violated("effective.next is not NULL", nullptr);
    // [look] fields (zero_is_default 0) that are all zero take the preset's look too.
    bool look_all_zero = true;
    for (uint32_t i = 0; i < g_count; ++i)
        if (!info_of(i).zero_is_default && get(given, i) != 0.0) look_all_zero = false;
    for (uint32_t i = 0; i < g_count; ++i) {
        const csk_param_info info = info_of(i);
        const double v = get(e, i);
        // A float field holds its documented limits rounded to float (0.999 is 0.99900001f).
        const bool is_float = info.kind == CSK_PARAM_KIND_FLOAT;
        const double lo = is_float ? double(float(info.min_value)) : info.min_value;
        const double hi = is_float ? double(float(info.max_value)) : info.max_value;
        char detail[160];
        std::snprintf(detail, sizeof detail, "%s = %.17g, range %.17g..%.17g", info.name, v, info.min_value,
                      info.max_value);
        if (!std::isfinite(v)) violated("effective value not finite", detail);
        if (v < lo || v > hi) violated("effective value out of range", detail);
        if (info.kind != CSK_PARAM_KIND_FLOAT && v != std::floor(v)) violated("effective integer not whole", detail);
        if (info.kind == CSK_PARAM_KIND_ENUM && v < 1.0) violated("effective enum not resolved", detail);
        // What was given is kept; only a zero of a [0 = preset] field, or of a [look] field
        // when every [look] field is zero, takes the preset's value.
        const double in = get(given, i);
        const bool takes_preset = in == 0.0 && (info.zero_is_default || look_all_zero);
        if (std::strcmp(info.name, "preset") == 0) {
            if (in != 0.0 && v != in) violated("effective preset differs from the one given", detail);
        } else if (!takes_preset && v != in) {
            violated("effective value differs from the value given", detail);
        }
    }
    if (double(e.layer_top_m) < double(e.layer_bottom_m) + 1.0)
        violated("effective layer thinner than 1 m", nullptr);

    // Validating the effective settings again accepts them and changes nothing.
    csk_settings again{};
    const char* message = nullptr;
    if (csk_settings_validate(&e, &again, &message) != CSK_SUCCESS) violated("effective settings refused", message);
    for (uint32_t i = 0; i < g_count; ++i)
        if (get(again, i) != get(e, i)) violated("validating twice changes a value", info_of(i).name);
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    g_count = csk_param_count();
    if (g_count == 0) violated("csk_param_count is 0", nullptr);
    csk_param_info info{};
    if (csk_param_get_info(g_count, &info) == CSK_SUCCESS) violated("csk_param_get_info past the end", nullptr);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    Input in{data, size};
    const uint8_t mode = in.byte() % 4;
    csk_settings s;
    std::memset(&s, 0, sizeof s);
    // A `next` chain is read (its first struct's type), so it must point at a struct: raw
    // bytes choose whether there is one and its type, never the pointer itself.
    csk_chain_header chained{};
    switch (mode) {
    case 0:
    case 1: {
        std::memcpy(&s, in.data, in.size < sizeof s ? in.size : sizeof s);
        if (s.next) {
            std::memcpy(&chained.type, &s.next, sizeof chained.type);
            s.next = &chained;
        }
        if (mode == 1) {
            const uint32_t type = (in.size > 0 && (in.data[0] & 1)) ? uint32_t(CSK_STRUCTURE_TYPE_SETTINGS) : 0u;
            std::memcpy(&s.type, &type, sizeof type);
            s.next = nullptr;
        }
        break;
    }
    case 2: {
        const csk_preset preset = csk_preset(in.byte() % CSK_PRESET_COUNT_);
        if (csk_settings_default(preset, &s) != CSK_SUCCESS) violated("csk_settings_default failed", nullptr);
        apply_pairs(in, &s);
        break;
    }
    default:
        apply_pairs(in, &s);
        break;
    }

    csk_settings effective{};
    const char* message = nullptr;
    const csk_result r = csk_settings_validate(&s, &effective, &message);
    if (csk_settings_validate(&s, nullptr, nullptr) != r) violated("result depends on the output pointers", nullptr);
    if (r == CSK_SUCCESS) {
        check_accepted(s, effective);
    } else {
        if (r >= 0) violated("a refusal with a non-negative result", csk_result_to_string(r));
        if (message == nullptr || message[0] == '\0') violated("a refusal without a message", nullptr);
        if (std::strlen(message) > 255) violated("message longer than its buffer", nullptr);
    }
    return 0;
}
