// Settings without a GPU: defaults, zero-means-default, validation, reflection.
#include <cloudsky/cloudsky_vulkan.h>
#include "api/settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>

namespace {

csk_settings defaults(csk_preset preset = CSK_PRESET_DEFAULT) {
    csk_settings s{};
    EXPECT_EQ(csk_settings_default(preset, &s), CSK_SUCCESS);
    return s;
}

double field(const csk_settings& s, const char* name) {
    uint32_t index = 0;
    EXPECT_EQ(csk_param_find(name, &index), CSK_SUCCESS) << name;
    double v = -1.0;
    EXPECT_EQ(csk_param_get(&s, index, &v), CSK_SUCCESS);
    return v;
}

void set_field(csk_settings& s, const char* name, double value) {
    uint32_t index = 0;
    ASSERT_EQ(csk_param_find(name, &index), CSK_SUCCESS) << name;
    ASSERT_EQ(csk_param_set(&s, index, value), CSK_SUCCESS) << name;
}

TEST(Settings, EveryPresetIsACompleteValidSet) {
    for (int p = CSK_PRESET_REFERENCE; p <= CSK_PRESET_PAPER; ++p) {
        csk_settings s = defaults(csk_preset(p));
        csk_settings effective{};
        const char* message = nullptr;
        ASSERT_EQ(csk_settings_validate(&s, &effective, &message), CSK_SUCCESS) << csk_preset_name(csk_preset(p))
                                                                                << ": " << message;
        // A complete set: no [0 = preset] field is left at zero.
        for (uint32_t i = 0; i < csk_param_count(); ++i) {
            csk_param_info info{};
            ASSERT_EQ(csk_param_get_info(i, &info), CSK_SUCCESS);
            if (info.zero_is_default) {
                double v;
                csk_param_get(&s, i, &v);
                EXPECT_NE(v, 0.0) << csk_preset_name(csk_preset(p)) << "." << info.name;
            }
        }
    }
}

TEST(Settings, ZeroedStructIsTheCompletePreset) {
    for (int p = CSK_PRESET_DEFAULT; p <= CSK_PRESET_PAPER; ++p) {
        csk_settings zeroed{};
        zeroed.preset = csk_preset(p);
        csk_settings effective{};
        ASSERT_EQ(csk_settings_validate(&zeroed, &effective, nullptr), CSK_SUCCESS);
        const csk_settings preset = defaults(csk_preset(p));
        for (uint32_t i = 0; i < csk_param_count(); ++i) {
            csk_param_info info{};
            csk_param_get_info(i, &info);
            double got, want;
            csk_param_get(&effective, i, &got);
            csk_param_get(&preset, i, &want);
            EXPECT_EQ(got, want) << info.name << ": a zeroed struct must be the preset's request";
        }
    }
}

TEST(Settings, LookFieldsAreTakenAsGivenUnlessAllAreZero) {
    // Start from the defaults and clear the sky: coverage 0 must mean no cloud.
    csk_settings s = defaults(CSK_PRESET_HIGH);
    s.coverage = 0.0f;
    s.ambient = 0.0f;
    csk_settings effective{};
    ASSERT_EQ(csk_settings_validate(&s, &effective, nullptr), CSK_SUCCESS);
    EXPECT_EQ(effective.coverage, 0.0f);
    EXPECT_EQ(effective.ambient, 0.0f);
    EXPECT_EQ(effective.sun_intensity, defaults(CSK_PRESET_HIGH).sun_intensity);
    // One [look] field set on a zeroed struct: the others are taken as given (zero).
    csk_settings one{};
    one.phase_g = 0.3f;
    ASSERT_EQ(csk_settings_validate(&one, &effective, nullptr), CSK_SUCCESS);
    EXPECT_EQ(effective.phase_g, 0.3f);
    EXPECT_EQ(effective.coverage, 0.0f);
    // absorption is [0 = preset]: its zero is no meaningful value (coverage 0 is "no cloud").
    s = defaults(CSK_PRESET_LOW);
    s.absorption = 0.0f;
    ASSERT_EQ(csk_settings_validate(&s, &effective, nullptr), CSK_SUCCESS);
    EXPECT_EQ(effective.absorption, defaults(CSK_PRESET_LOW).absorption);
}

// The partial-zero trap (issue 25): {preset, coverage} gave sun, ambient and erosion 0. From
// CSK_SETTINGS_INIT a struct with any subset of fields set is the preset with those changed,
// and "no sun" / "no ambient" stay reachable.
TEST(Settings, InitialiserLeavesEveryUnsetFieldToThePreset) {
    for (csk_preset preset : {CSK_PRESET_DEFAULT, CSK_PRESET_REFERENCE, CSK_PRESET_LOW, CSK_PRESET_PAPER}) {
        csk_settings expected{}, got{};
        ASSERT_EQ(csk_settings_default(preset, &expected), CSK_SUCCESS);
        csk_settings init = CSK_SETTINGS_INIT(preset);
        ASSERT_EQ(csk_settings_validate(&init, &got, nullptr), CSK_SUCCESS);
        EXPECT_EQ(std::memcmp(&got, &expected, sizeof got), 0) << "CSK_SETTINGS_INIT alone is the preset";

        init.coverage = 0.5f;
        expected.coverage = 0.5f;
        ASSERT_EQ(csk_settings_validate(&init, &got, nullptr), CSK_SUCCESS);
        EXPECT_EQ(std::memcmp(&got, &expected, sizeof got), 0) << "one field changed, the rest the preset's";

        init.sun_intensity = 0.0f;
        init.ambient = 0.0f;
        init.max_steps = 77;
        expected.sun_intensity = 0.0f;
        expected.ambient = 0.0f;
        expected.max_steps = 77;
        ASSERT_EQ(csk_settings_validate(&init, &got, nullptr), CSK_SUCCESS);
        EXPECT_EQ(std::memcmp(&got, &expected, sizeof got), 0) << "no sun and no ambient stay reachable";
    }
    // The sentinel means the preset in every [look] float field, also in a struct from elsewhere.
    csk_settings low{};
    csk_settings_default(CSK_PRESET_LOW, &low);
    csk_settings from_default = low;
    from_default.phase_g = CSK_PRESET_VALUE;
    csk_settings got{};
    ASSERT_EQ(csk_settings_validate(&from_default, &got, nullptr), CSK_SUCCESS);
    EXPECT_EQ(got.phase_g, low.phase_g);
    // And the trap itself still means what 0.4.0 said (0 is 0 once any [look] field is set).
    csk_settings partial{};
    partial.preset = CSK_PRESET_LOW;
    partial.coverage = 0.5f;
    ASSERT_EQ(csk_settings_validate(&partial, &got, nullptr), CSK_SUCCESS);
    EXPECT_EQ(got.sun_intensity, 0.0f);
    EXPECT_TRUE(csk::look_partially_zeroed(partial)) << "the context warns about it";
    EXPECT_FALSE(csk::look_partially_zeroed(low));
    csk_settings init = CSK_SETTINGS_INIT(CSK_PRESET_LOW);
    init.coverage = 0.5f;
    EXPECT_FALSE(csk::look_partially_zeroed(init));
    // Reflection carries the sentinel both ways (bindings copy settings field by field).
    uint32_t index = 0;
    ASSERT_EQ(csk_param_find("sun_intensity", &index), CSK_SUCCESS);
    double value = 0.0;
    ASSERT_EQ(csk_param_get(&init, index, &value), CSK_SUCCESS);
    csk_settings copy{};
    EXPECT_EQ(csk_param_set(&copy, index, value), CSK_SUCCESS);
    EXPECT_EQ(copy.sun_intensity, CSK_PRESET_VALUE);
}

TEST(Settings, DefaultPresetIsHigh) {
    csk_settings a = defaults(CSK_PRESET_DEFAULT), b = defaults(CSK_PRESET_HIGH);
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
    EXPECT_STREQ(csk_preset_name(CSK_PRESET_DEFAULT), "high");
}

TEST(Settings, PresetNamesRoundTrip) {
    for (int p = CSK_PRESET_REFERENCE; p <= CSK_PRESET_PAPER; ++p) {
        csk_preset back = CSK_PRESET_DEFAULT;
        ASSERT_EQ(csk_preset_from_name(csk_preset_name(csk_preset(p)), &back), CSK_SUCCESS);
        EXPECT_EQ(back, csk_preset(p));
    }
    csk_preset unused;
    EXPECT_EQ(csk_preset_from_name("ultra-mega", &unused), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_preset_from_name(nullptr, &unused), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_preset_name(csk_preset(99)), nullptr);
}

TEST(Settings, PaperPresetFollowsThePaper) {
    const csk_settings s = defaults(CSK_PRESET_PAPER);
    EXPECT_FLOAT_EQ(s.layer_top_m - s.layer_bottom_m, 15000.0f); // section 4
    EXPECT_EQ(s.integrator, CSK_INTEGRATOR_PAPER);               // equations 3-4
    EXPECT_EQ(s.long_short_steps, CSK_TOGGLE_ON);                // section 3.2
    EXPECT_EQ(s.cheap_sample_first, CSK_TOGGLE_ON);
    EXPECT_GT(s.step_angle_scale, 1.0f);
}

TEST(Settings, RejectsNonFiniteAndOutOfRange) {
    struct Case {
        const char* name;
        double value;
    } cases[] = {
        {"coverage", -0.1},        {"coverage", 4.5},          {"absorption", -1.0},
        {"absorption", 2e4},       {"phase_g", 1.0},           {"phase_g", -1.0},
        {"layer_bottom_m", -5.0},  {"short_step_m", 0.01},     {"planet_radius_m", 10.0},
        {"light_steps", 2000.0},   {"min_transmittance", 0.9}, {"step_angle_scale", 0.5},
        {"wind_direction_deg", 361.0}, {"integrator", 3.0},     {"jitter", 7.0},
    };
    for (const auto& c : cases) {
        csk_settings s = defaults();
        set_field(s, c.name, c.value);
        const char* message = nullptr;
        EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_ERROR_OUT_OF_RANGE) << c.name << "=" << c.value;
        EXPECT_NE(std::string(message).find(c.name), std::string::npos) << "message must name the field: " << message;
    }
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                         -std::numeric_limits<float>::infinity()};
    for (float v : bad) {
        csk_settings s = defaults();
        s.coverage = v;
        EXPECT_EQ(csk_settings_validate(&s, nullptr, nullptr), CSK_ERROR_OUT_OF_RANGE);
        s = defaults();
        s.long_step_m = v; // a [0 = preset] field: NaN is not zero
        EXPECT_EQ(csk_settings_validate(&s, nullptr, nullptr), CSK_ERROR_OUT_OF_RANGE);
    }
}

TEST(Settings, LayerMustBeAtLeastOneMetreThick) {
    csk_settings s = defaults();
    s.layer_bottom_m = 2000.0f;
    s.layer_top_m = 2000.5f;
    const char* message = nullptr;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_NE(std::string(message).find("layer_top_m"), std::string::npos);
    s.layer_top_m = 2001.0f;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, nullptr), CSK_SUCCESS);
}

TEST(Settings, RejectsWrongTypeTagAndChain) {
    csk_settings s = defaults();
    s.type = CSK_STRUCTURE_TYPE_FRAME;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    s = defaults();
    csk_chain_header unknown{csk_structure_type(9999), nullptr};
    s.next = &unknown;
    const char* message = nullptr;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(message).find("9999"), std::string::npos) << message;
    EXPECT_EQ(csk_settings_validate(nullptr, nullptr, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    s = defaults();
    s.preset = csk_preset(42);
    EXPECT_EQ(csk_settings_validate(&s, nullptr, nullptr), CSK_ERROR_OUT_OF_RANGE);
}

TEST(Settings, TypeTagsOutsideTheEnumAreRefusedWithoutUndefinedBehaviour) {
    // Found by fuzz_settings: a C host may store any 32-bit value in an enum field.
    csk_settings s = defaults();
    const uint32_t tags[] = {0x80000000u, 0xFFFFFFFFu, 12345u};
    for (uint32_t tag : tags) {
        std::memcpy(&s.type, &tag, sizeof tag);
        EXPECT_EQ(csk_settings_validate(&s, nullptr, nullptr), CSK_ERROR_INVALID_ARGUMENT) << tag;
    }
    s = defaults();
    const uint32_t preset = 0x80000001u;
    std::memcpy(&s.preset, &preset, sizeof preset);
    EXPECT_EQ(csk_settings_validate(&s, nullptr, nullptr), CSK_ERROR_OUT_OF_RANGE);
}

TEST(Settings, FailedValidationLeavesOutputUntouched) {
    csk_settings s = defaults();
    s.absorption = -3.0f;
    csk_settings out{};
    out.coverage = 123.0f;
    EXPECT_NE(csk_settings_validate(&s, &out, nullptr), CSK_SUCCESS);
    EXPECT_EQ(out.coverage, 123.0f);
}

TEST(Params, ReflectionCoversTheContractNames) {
    // Names the command line contract promises (issue: foundation).
    const char* required[] = {"coverage",       "absorption",     "ambient",     "sun_intensity",
                              "phase_g",        "layer_bottom_m", "layer_top_m", "wind_speed_mps",
                              "wind_direction_deg", "short_step_m", "long_step_m", "light_steps"};
    for (const char* name : required) {
        uint32_t index;
        EXPECT_EQ(csk_param_find(name, &index), CSK_SUCCESS) << name;
    }
    std::set<std::string> names;
    for (uint32_t i = 0; i < csk_param_count(); ++i) {
        csk_param_info info{};
        ASSERT_EQ(csk_param_get_info(i, &info), CSK_SUCCESS);
        EXPECT_TRUE(names.insert(info.name).second) << "duplicate " << info.name;
        EXPECT_LE(info.min_value, info.max_value) << info.name;
        EXPECT_GE(info.default_value, info.zero_is_default && info.kind == CSK_PARAM_KIND_ENUM ? 0.0 : info.min_value)
            << info.name;
        EXPECT_LE(info.default_value, info.max_value) << info.name;
        EXPECT_NE(info.description, nullptr);
        EXPECT_GT(std::strlen(info.description), 5u) << info.name;
    }
    csk_param_info info;
    EXPECT_EQ(csk_param_get_info(csk_param_count(), &info), CSK_ERROR_OUT_OF_RANGE);
    uint32_t index;
    EXPECT_EQ(csk_param_find("no_such_param", &index), CSK_ERROR_INVALID_ARGUMENT);
}

TEST(Params, GetSetRoundTripAndRefusals) {
    csk_settings s = defaults();
    set_field(s, "coverage", 0.25);
    EXPECT_FLOAT_EQ(s.coverage, 0.25f);
    set_field(s, "light_steps", 9);
    EXPECT_EQ(s.light_steps, 9u);
    EXPECT_DOUBLE_EQ(field(s, "light_steps"), 9.0);
    uint32_t index;
    csk_param_find("light_steps", &index);
    EXPECT_EQ(csk_param_set(&s, index, 2.5), CSK_ERROR_OUT_OF_RANGE); // not whole
    EXPECT_EQ(csk_param_set(&s, index, -1.0), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(csk_param_set(&s, index, std::nan("")), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(s.light_steps, 9u) << "a refused set changes nothing";
    EXPECT_EQ(csk_param_set(nullptr, index, 1.0), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_param_set(&s, 9999, 1.0), CSK_ERROR_OUT_OF_RANGE);
}

TEST(Api, VersionAndResultStrings) {
    const uint32_t v = csk_get_version();
    EXPECT_EQ(CSK_VERSION_MAJOR(v), uint32_t(CSK_HEADER_VERSION_MAJOR));
    EXPECT_EQ(CSK_VERSION_MINOR(v), uint32_t(CSK_HEADER_VERSION_MINOR));
    EXPECT_EQ(CSK_MAKE_VERSION(1, 2, 3), (1u << 22) | (2u << 12) | 3u);
    EXPECT_STREQ(csk_result_to_string(CSK_SUCCESS), "CSK_SUCCESS");
    EXPECT_STREQ(csk_result_to_string(CSK_ERROR_OUT_OF_RANGE), "CSK_ERROR_OUT_OF_RANGE");
    EXPECT_STREQ(csk_result_to_string(csk_result(-999)), "CSK_RESULT_UNKNOWN");
}

TEST(Api, NullArgumentsWithoutAContext) {
    EXPECT_EQ(csk_settings_default(CSK_PRESET_HIGH, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    csk_settings s;
    EXPECT_EQ(csk_settings_default(csk_preset(77), &s), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_EQ(csk_set_settings(nullptr, &s), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_get_settings(nullptr, &s), CSK_ERROR_INVALID_ARGUMENT);
    csk_context* c = reinterpret_cast<csk_context*>(0x1);
    EXPECT_EQ(csk_vk_context_create(nullptr, &c), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(c, nullptr) << "the out handle is cleared on failure";
    csk_vk_context_create_info info{};
    EXPECT_EQ(csk_vk_context_create(&info, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    info.header_version = CSK_MAKE_VERSION(CSK_HEADER_VERSION_MAJOR + 1, 0, 0);
    EXPECT_EQ(csk_vk_context_create(&info, &c), CSK_ERROR_INCOMPATIBLE_VERSION);
    info.header_version = CSK_HEADER_VERSION;
    EXPECT_EQ(csk_vk_context_create(&info, &c), CSK_ERROR_INVALID_ARGUMENT); // no Vulkan handles
    EXPECT_EQ(csk_view_create(nullptr, nullptr, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_vk_cmd_render(nullptr, nullptr, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    csk_timings t{};
    EXPECT_EQ(csk_view_get_timings(nullptr, &t), CSK_ERROR_INVALID_ARGUMENT);
    csk_memory_usage m{};
    EXPECT_EQ(csk_get_memory_usage(nullptr, &m), CSK_ERROR_INVALID_ARGUMENT);
    csk_context_destroy(nullptr); // ignored
    csk_view_destroy(nullptr);
}

} // namespace
