/* The public headers compile as strict C99 (-std=c99 -Wall -Wextra -Werror -pedantic). */
#include <cloudsky/cloudsky.h>
#include <cloudsky/cloudsky_vulkan.h>
#include <cloudsky/cloudsky_metar.h>

int csk_header_test_c99(void);

int csk_header_test_c99(void) {
    csk_settings settings = {0};
    csk_settings from_preset = CSK_SETTINGS_INIT(CSK_PRESET_LOW); /* every field named: -Wextra quiet */
    csk_frame frame = {0};
    csk_vk_image image = {0};
    csk_vk_context_create_info info = {0};
    settings.preset = CSK_PRESET_HIGH;
    frame.color = &image;
    info.header_version = CSK_HEADER_VERSION;
    from_preset.coverage = 0.5f;
    return (int)CSK_VERSION_MAJOR(info.header_version) + (int)settings.preset + (frame.color != 0) +
           (from_preset.coverage > 0.0f);
}
