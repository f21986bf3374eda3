// Preset parameter sets (see presets.cpp and docs/presets.md).
#pragma once

#include <cloudsky/cloudsky.h>

namespace csk {

// CSK_PRESET_DEFAULT -> CSK_PRESET_HIGH; other values unchanged.
csk_preset resolve_preset(csk_preset preset);
// Writes the complete parameter set of `preset`; false for an undefined preset.
bool preset_values(csk_preset preset, csk_settings* out);
// "reference", ..., or nullptr for an undefined preset.
const char* preset_name(csk_preset preset);

} // namespace csk
