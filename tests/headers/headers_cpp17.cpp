// The public headers, including the C++ conveniences, compile as C++17 with
// -Wall -Wextra -Werror -pedantic.
#include <cloudsky/cloudsky.h>
#include <cloudsky/cloudsky.hpp>
#include <cloudsky/cloudsky_vulkan.h>
#include <cloudsky/cloudsky_metar.h>

int csk_header_test_cpp17();

int csk_header_test_cpp17() {
    csk_settings settings{};
    settings.preset = CSK_PRESET_LOW;
    cloudsky::Context context; // empty owner
    csk_settings from_preset = CSK_SETTINGS_INIT(CSK_PRESET_LOW); // every field named: -Wextra quiet
    from_preset.coverage = 0.5f;
    return int(settings.preset) + (context ? 1 : 0) + int(CSK_HEADER_VERSION_MAJOR) + (from_preset.coverage > 0.0f);
}
