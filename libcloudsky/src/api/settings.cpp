// Settings: defaults, validation and reflection, all driven by settings_table.h.
#include "settings.h"

#include "presets.h"

#include "../core/raw_enum.h"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>

namespace csk {
namespace {

enum class FieldType { Float, Uint, Enum };

struct ParamEntry {
    const char* name;
    const char* unit;
    const char* description;
    FieldType type;
    size_t offset;
    double min_value, max_value;
    bool zero_is_default;
};

#define CSK_FLOAT_PARAM(field, unit, lo, hi, zero_default, desc)                                   \
    {#field, unit, desc, FieldType::Float, offsetof(csk_settings, field), lo, hi, zero_default != 0},
#define CSK_UINT_PARAM(field, unit, lo, hi, zero_default, desc)                                    \
    {#field, unit, desc, FieldType::Uint, offsetof(csk_settings, field), lo, hi, zero_default != 0},
#define CSK_ENUM_PARAM(field, enum_type, highest, desc)                                            \
    {#field, "", desc, FieldType::Enum, offsetof(csk_settings, field), 0.0, double(highest), true},
const ParamEntry kParams[] = {
#include "settings_table.h"
};
#undef CSK_FLOAT_PARAM
#undef CSK_UINT_PARAM
#undef CSK_ENUM_PARAM

constexpr uint32_t kParamCount = sizeof(kParams) / sizeof(kParams[0]);

// Enums are stored as int-sized enumerations; static_assert that the layout agrees.
static_assert(sizeof(csk_preset) == sizeof(uint32_t), "enum size");
static_assert(sizeof(csk_toggle) == sizeof(uint32_t), "enum size");
static_assert(sizeof(csk_integrator) == sizeof(uint32_t), "enum size");
static_assert(sizeof(csk_debug_output) == sizeof(uint32_t), "enum size");
static_assert(sizeof(csk_temporal_pattern) == sizeof(uint32_t), "enum size");

double read_field(const csk_settings& s, const ParamEntry& p) {
    const char* base = reinterpret_cast<const char*>(&s) + p.offset;
    if (p.type == FieldType::Float) {
        float v;
        std::memcpy(&v, base, sizeof v);
        return v;
    }
    uint32_t v;
    std::memcpy(&v, base, sizeof v);
    return v;
}

void write_field(csk_settings& s, const ParamEntry& p, double value) {
    char* base = reinterpret_cast<char*>(&s) + p.offset;
    if (p.type == FieldType::Float) {
        float v = static_cast<float>(value);
        std::memcpy(base, &v, sizeof v);
    } else {
        uint32_t v = static_cast<uint32_t>(value);
        std::memcpy(base, &v, sizeof v);
    }
}

} // namespace

bool look_partially_zeroed(const csk_settings& in) {
    bool any_look = false;
    for (uint32_t i = 0; i < kParamCount; ++i)
        if (!kParams[i].zero_is_default && read_field(in, kParams[i]) != 0.0) any_look = true;
    return any_look && in.sun_intensity == 0.0f && in.ambient == 0.0f;
}

csk_result validate_settings(const csk_settings* in, csk_settings* effective, Problem* problem) {
    auto fail = [&](csk_result r, csk_log_id id, const char* fmt, auto... args) {
        if (problem) {
            problem->id = id;
            if constexpr (sizeof...(args) == 0) {
                std::snprintf(problem->message, sizeof problem->message, "%s", fmt);
            } else {
                std::snprintf(problem->message, sizeof problem->message, fmt, args...);
            }
        }
        return r;
    };
    if (!in) return fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_NULL_POINTER, "settings is NULL");
    if (!has_type(*in, CSK_STRUCTURE_TYPE_SETTINGS))
        return fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_WRONG_STRUCTURE_TYPE,
                    "settings.type is %u, expected CSK_STRUCTURE_TYPE_SETTINGS (%d) or 0", raw_enum(in->type),
                    int(CSK_STRUCTURE_TYPE_SETTINGS));
    if (in->next)
        return fail(CSK_ERROR_INVALID_ARGUMENT, CSK_LOG_ID_UNKNOWN_STRUCTURE,
                    "settings.next holds a struct of type %u, which this version does not define as an extension of "
                    "csk_settings",
                    raw_enum(static_cast<const csk_chain_header*>(in->next)->type));

    // The preset first: it supplies every [0 = preset] value.
    const uint32_t preset_raw = raw_enum(in->preset);
    if (preset_raw > uint32_t(CSK_PRESET_PAPER))
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_UNKNOWN_ENUM_VALUE,
                    "settings.preset is %u, valid values are 0..%d", preset_raw, int(CSK_PRESET_PAPER));
    csk_settings result{};
    preset_values(csk_preset(preset_raw), &result);

    // [look] fields are taken as given, unless every one of them is zero (a zeroed struct):
    // then they too keep the preset's values.
    bool look_all_zero = true;
    for (uint32_t i = 0; i < kParamCount; ++i)
        if (!kParams[i].zero_is_default && read_field(*in, kParams[i]) != 0.0) look_all_zero = false;

    for (uint32_t i = 0; i < kParamCount; ++i) {
        const ParamEntry& p = kParams[i];
        if (std::strcmp(p.name, "preset") == 0) continue;
        const double v = read_field(*in, p);
        if (v == 0.0 && (p.zero_is_default || look_all_zero)) continue; // keep the preset's value
        if (p.type == FieldType::Float && v == double(CSK_PRESET_VALUE)) continue; // asked for explicitly
        if (!std::isfinite(v))
            return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_NOT_FINITE,
                        "settings.%s is not finite (%g)", p.name, v);
        // Float fields compare with their limits rounded to float, as the host stores them.
        const double lo = p.type == FieldType::Float ? double(float(p.min_value)) : p.min_value;
        const double hi = p.type == FieldType::Float ? double(float(p.max_value)) : p.max_value;
        if (v < lo || v > hi) {
            csk_log_id id = p.type == FieldType::Enum ? CSK_LOG_ID_UNKNOWN_ENUM_VALUE
                                                      : CSK_LOG_ID_SETTING_OUT_OF_RANGE;
            return fail(CSK_ERROR_OUT_OF_RANGE, id, "settings.%s is %g, valid range is %g..%g %s",
                        p.name, v, p.min_value, p.max_value, p.unit);
        }
        write_field(result, p, v);
    }

    if (double(result.layer_top_m) - double(result.layer_bottom_m) < 1.0)
        return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_INCONSISTENT,
                    "settings.layer_top_m (%g m) must be at least 1 m above layer_bottom_m (%g m)",
                    double(result.layer_top_m), double(result.layer_bottom_m));

    // The further layers: each that exists 1 m thick at least, and no two layers overlapping.
    const float extra[3][4] = {
        {result.layer2_bottom_m, result.layer2_top_m, result.layer2_coverage, result.layer2_type},
        {result.layer3_bottom_m, result.layer3_top_m, result.layer3_coverage, result.layer3_type},
        {result.layer4_bottom_m, result.layer4_top_m, result.layer4_coverage, result.layer4_type}};
    for (int n = 0; n < 3; ++n)
        if (extra[n][2] > 0.0f && double(extra[n][1]) - double(extra[n][0]) < 1.0)
            return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_INCONSISTENT,
                        "settings.layer%d_top_m (%g m) must be at least 1 m above layer%d_bottom_m (%g m)", n + 2,
                        double(extra[n][1]), n + 2, double(extra[n][0]));
    const double spans[4][2] = {{result.layer_bottom_m, result.layer_top_m},
                                {extra[0][0], extra[0][1]},
                                {extra[1][0], extra[1][1]},
                                {extra[2][0], extra[2][1]}};
    const bool exists[4] = {result.coverage > 0.0f, extra[0][2] > 0.0f, extra[1][2] > 0.0f, extra[2][2] > 0.0f};
    for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b)
            if (exists[a] && exists[b] && spans[a][0] < spans[b][1] && spans[b][0] < spans[a][1])
                return fail(CSK_ERROR_OUT_OF_RANGE, CSK_LOG_ID_SETTING_INCONSISTENT,
                            "cloud layer %d (%g..%g m) overlaps layer %d (%g..%g m): layers must not overlap", a + 1,
                            spans[a][0], spans[a][1], b + 1, spans[b][0], spans[b][1]);

    result.type = CSK_STRUCTURE_TYPE_SETTINGS;
    result.next = nullptr;
    if (effective) *effective = result;
    return CSK_SUCCESS;
}

uint32_t cloud_layers(const csk_settings& s, CloudLayer out[CSK_MAX_CLOUD_LAYERS]) {
    uint32_t count = 0;
    if (s.coverage > 0.0f) out[count++] = {s.layer_bottom_m, s.layer_top_m, s.coverage, -1.0, 0.0, 0.0, 1u};
    const float extra[3][4] = {{s.layer2_bottom_m, s.layer2_top_m, s.layer2_coverage, s.layer2_type},
                               {s.layer3_bottom_m, s.layer3_top_m, s.layer3_coverage, s.layer3_type},
                               {s.layer4_bottom_m, s.layer4_top_m, s.layer4_coverage, s.layer4_type}};
    for (int n = 0; n < 3; ++n)
        if (extra[n][2] > 0.0f)
            out[count++] = {extra[n][0], extra[n][1], extra[n][2],   extra[n][3],
                            0.31 * (n + 1), 0.57 * (n + 1), uint32_t(n + 2)};
    return count;
}

} // namespace csk

using csk::kParamCount;
using csk::kParams;

extern "C" {

CSK_API csk_result csk_settings_default(csk_preset preset, csk_settings* out_settings) {
    if (!out_settings) return CSK_ERROR_INVALID_ARGUMENT;
    return csk::preset_values(preset, out_settings) ? CSK_SUCCESS : CSK_ERROR_OUT_OF_RANGE;
}

CSK_API csk_result csk_settings_validate(const csk_settings* settings, csk_settings* out_effective,
                                         const char** message) {
    thread_local csk::Problem problem;
    problem = csk::Problem{};
    csk_result r = csk::validate_settings(settings, out_effective, &problem);
    if (message) *message = r == CSK_SUCCESS ? "" : problem.message;
    return r;
}

CSK_API const char* csk_preset_name(csk_preset preset) {
    return csk::preset_name(preset);
}

CSK_API csk_result csk_preset_from_name(const char* name, csk_preset* out_preset) {
    if (!name || !out_preset) return CSK_ERROR_INVALID_ARGUMENT;
    for (int p = CSK_PRESET_REFERENCE; p <= CSK_PRESET_PAPER; ++p) {
        if (std::strcmp(name, csk::preset_name(csk_preset(p))) == 0) {
            *out_preset = csk_preset(p);
            return CSK_SUCCESS;
        }
    }
    return CSK_ERROR_INVALID_ARGUMENT;
}

CSK_API uint32_t csk_param_count(void) {
    return kParamCount;
}

CSK_API csk_result csk_param_get_info(uint32_t index, csk_param_info* out_info) {
    if (!out_info) return CSK_ERROR_INVALID_ARGUMENT;
    if (index >= kParamCount) return CSK_ERROR_OUT_OF_RANGE;
    const auto& p = kParams[index];
    csk_settings defaults{};
    csk::preset_values(CSK_PRESET_DEFAULT, &defaults);
    out_info->name = p.name;
    out_info->unit = p.unit;
    out_info->description = p.description;
    out_info->kind = p.type == csk::FieldType::Float  ? CSK_PARAM_KIND_FLOAT
                     : p.type == csk::FieldType::Uint ? CSK_PARAM_KIND_UINT
                                                      : CSK_PARAM_KIND_ENUM;
    out_info->min_value = p.min_value;
    out_info->max_value = p.max_value;
    out_info->default_value = csk::read_field(defaults, p);
    out_info->zero_is_default = p.zero_is_default ? 1 : 0;
    return CSK_SUCCESS;
}

CSK_API csk_result csk_param_find(const char* name, uint32_t* out_index) {
    if (!name || !out_index) return CSK_ERROR_INVALID_ARGUMENT;
    for (uint32_t i = 0; i < kParamCount; ++i) {
        if (std::strcmp(kParams[i].name, name) == 0) {
            *out_index = i;
            return CSK_SUCCESS;
        }
    }
    return CSK_ERROR_INVALID_ARGUMENT;
}

CSK_API csk_result csk_param_get(const csk_settings* settings, uint32_t index, double* out_value) {
    if (!settings || !out_value) return CSK_ERROR_INVALID_ARGUMENT;
    if (index >= kParamCount) return CSK_ERROR_OUT_OF_RANGE;
    *out_value = csk::read_field(*settings, kParams[index]);
    return CSK_SUCCESS;
}

CSK_API csk_result csk_param_set(csk_settings* settings, uint32_t index, double value) {
    if (!settings) return CSK_ERROR_INVALID_ARGUMENT;
    if (index >= kParamCount) return CSK_ERROR_OUT_OF_RANGE;
    const auto& p = kParams[index];
    if (!std::isfinite(value)) return CSK_ERROR_OUT_OF_RANGE;
    if (p.type != csk::FieldType::Float) {
        // Integers and enums: whole, non-negative, representable in 32 bits.
        if (value < 0.0 || value > 4294967295.0 || value != std::floor(value))
            return CSK_ERROR_OUT_OF_RANGE;
    } else if (std::fabs(value) > double(std::numeric_limits<float>::max())) {
        return CSK_ERROR_OUT_OF_RANGE; // not a float (CSK_PRESET_VALUE, read back, is one)
    }
    csk::write_field(*settings, p, value);
    return CSK_SUCCESS;
}

} // extern "C"
