// libFuzzer target: bytes -> csk_metar_parse -> csk_metar_apply (cloudsky_metar.h).
//
// The input is the report text (bytes after a NUL are not part of the C string). The apply
// seed and the map size (1..16) come from a hash of the input, so corpus files stay plain
// reports. Invariants (abort on violation):
//  - parse returns CSK_SUCCESS or CSK_ERROR_INVALID_ARGUMENT, the same twice and without a
//    message pointer; a refusal comes with a message (under 256 characters) and leaves the
//    output untouched;
//  - an accepted report is inside every documented range: station, time, flags, wind,
//    visibility, weather, layers (unused entries zero), temperatures, pressure, and the
//    mapping (sky cover, coverage 0 exactly when the sky cover is, cloud type 0/0.5/1,
//    layer altitudes valid with their flag, 0 without); values without their flag are 0;
//  - apply accepts it, writes a map of the documented layout and values, and the settings
//    it writes over a preset pass csk_settings_validate, with only the documented fields
//    changed.
#include <cloudsky/cloudsky_metar.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

[[noreturn]] void violated(const char* what, const char* detail = nullptr) {
    std::fprintf(stderr, "fuzz_metar: invariant violated: %s%s%s\n", what, detail ? ": " : "", detail ? detail : "");
    std::abort();
}

bool in(float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; }

constexpr uint32_t kAllFlags = 0x3FFFu;

void check_parsed(const csk_metar_weather& w) {
    if (w.type != 0 || w.next != nullptr) violated("type or next not zero");
    if ((w.flags & ~kAllFlags) != 0) violated("undefined flag bits");
    if (w.station[4] != '\0' || std::strlen(w.station) != 4) violated("station not 4 characters");
    for (int i = 0; i < 4; ++i) {
        const char c = w.station[i];
        const bool letter = c >= 'A' && c <= 'Z', digit = c >= '0' && c <= '9';
        if (!(letter || (i > 0 && digit))) violated("station character", w.station);
    }
    for (size_t i = 5; i < sizeof w.station; ++i)
        if (w.station[i] != '\0') violated("station padding not zero");
    if (w.day < 1 || w.day > 31 || w.hour > 23 || w.minute > 59) violated("time out of range");

    const bool wind = w.flags & CSK_METAR_FLAG_WIND;
    if (!wind && (w.flags & CSK_METAR_FLAG_WIND_VARIABLE)) violated("VRB without a wind");
    if (!in(w.wind_from_deg, 0, 360) || !in(w.wind_speed_mps, 0, 999) || !in(w.wind_gust_mps, 0, 999))
        violated("wind out of range");
    if (!wind && (w.wind_from_deg != 0 || w.wind_speed_mps != 0 || w.wind_gust_mps != 0))
        violated("wind values without the wind flag");
    if ((w.flags & CSK_METAR_FLAG_WIND_VARIABLE) && w.wind_from_deg != 0) violated("VRB with a direction");
    if (!in(w.wind_sector_from_deg, 0, 360) || !in(w.wind_sector_to_deg, 0, 360))
        violated("wind sector out of range");
    if (!(w.flags & CSK_METAR_FLAG_WIND_SECTOR) && (w.wind_sector_from_deg != 0 || w.wind_sector_to_deg != 0))
        violated("wind sector values without the flag");
    if (!in(w.visibility_m, 0, 160000)) violated("visibility out of range");
    if (!(w.flags & CSK_METAR_FLAG_VISIBILITY) && w.visibility_m != 0) violated("visibility without the flag");
    // CAVOK: no cloud (unless cloud groups contradict it: they are kept, with a warning).
    if ((w.flags & CSK_METAR_FLAG_CAVOK) &&
        ((!(w.flags & CSK_METAR_FLAG_SKY_CLEAR) && w.layer_count == 0) || !(w.flags & CSK_METAR_FLAG_VISIBILITY) ||
         w.visibility_m != 10000))
        violated("CAVOK without its implications");
    if ((w.flags & CSK_METAR_FLAG_SKY_CLEAR) && w.layer_count != 0) violated("sky clear with cloud layers");
    if (w.precipitation > 3 || w.thunderstorm > 2) violated("weather out of range");
    if (w.layer_count > CSK_METAR_MAX_LAYERS) violated("too many layers");
    for (uint32_t i = 0; i < CSK_METAR_MAX_LAYERS; ++i) {
        const csk_metar_layer& l = w.layers[i];
        uint32_t cover, convection;
        std::memcpy(&cover, &l.cover, sizeof cover);
        std::memcpy(&convection, &l.convection, sizeof convection);
        if (i >= w.layer_count) {
            if (cover != 0 || convection != 0 || l.base_m != 0) violated("an unused layer entry not zero");
            continue;
        }
        if (cover < 1 || cover > 5 || convection > 2) violated("layer enums out of range");
        if (!(l.base_m == -1.0f || in(l.base_m, 0, 30449.53f))) violated("layer base out of range");
        if (cover == CSK_METAR_COVER_VV && convection != 0) violated("VV with CB/TCU");
    }
    if (!in(w.temperature_c, -99, 99) || !in(w.dewpoint_c, -99, 99)) violated("temperature out of range");
    if (!(w.flags & CSK_METAR_FLAG_TEMPERATURE) && w.temperature_c != 0) violated("temperature without the flag");
    if (!(w.flags & CSK_METAR_FLAG_DEWPOINT) && w.dewpoint_c != 0) violated("dew point without the flag");
    if (!in(w.pressure_hpa, 0, 9999)) violated("pressure out of range");
    if (!(w.flags & CSK_METAR_FLAG_PRESSURE) && w.pressure_hpa != 0) violated("pressure without the flag");

    // The mapping.
    if (!in(w.sky_cover, 0, 1) || !in(w.coverage, 0, 1)) violated("sky cover or coverage out of range");
    if ((w.sky_cover == 0) != (w.coverage == 0)) violated("coverage 0 and sky cover disagree");
    if (w.sky_cover == 1 && w.coverage != 1) violated("8 octas without coverage 1");
    if (w.layer_count == 0 && w.sky_cover != 0) violated("sky cover without layers");
    if (!(w.cloud_type == 0 || w.cloud_type == 0.5f || w.cloud_type == 1)) violated("cloud type not 0, 0.5 or 1");
    if (w.flags & CSK_METAR_FLAG_LAYER_ALTITUDES) {
        if (!in(w.layer_bottom_m, 0, 99999) || !in(w.layer_top_m, 1, 1e5f) ||
            double(w.layer_top_m) - double(w.layer_bottom_m) < 1.0)
            violated("layer altitudes out of range");
    } else if (w.layer_bottom_m != 0 || w.layer_top_m != 0) {
        violated("layer altitudes without the flag");
    }
}

void check_applied(const csk_metar_weather& w, uint32_t seed, uint32_t size) {
    csk_settings before{};
    if (csk_settings_default(CSK_PRESET_HIGH, &before) != CSK_SUCCESS) violated("csk_settings_default failed");
    csk_settings s = before;
    std::vector<uint8_t> map(size_t(size) * size * 4 + 4, 0xCD);
    const char* message = nullptr;
    if (csk_metar_apply(&w, seed, &s, map.data(), map.size() - 4, size, &message) != CSK_SUCCESS)
        violated("apply refused a parsed report", message);
    if (message == nullptr || message[0] != '\0') violated("apply succeeded with a message");
    for (size_t i = map.size() - 4; i < map.size(); ++i)
        if (map[i] != 0xCD) violated("apply wrote past the map");
    const float amplitude = std::fmin(0.02f, std::fmin(w.coverage, 1.0f - w.coverage));
    const int lo = int(std::floor((w.coverage - amplitude) * 255.0f)) - 1;
    const int hi = int(std::ceil((w.coverage + amplitude) * 255.0f)) + 1;
    // With several decks (0.5) the map's type is the first deck's (0, 0.5 or 1), else the
    // report's.
    const bool layered = s.layer2_coverage > 0.0f;
    const uint8_t type = layered ? map[2] : uint8_t(w.cloud_type * 255.0f + 0.5f);
    if (layered && !(type == 0 || type == 128 || type == 255)) violated("the first deck's type not 0, 0.5 or 1");
    if (layered && !(w.flags & CSK_METAR_FLAG_LAYER_ALTITUDES)) violated("decks without layer altitudes");
    for (size_t i = 0; i + 4 <= map.size() - 4; i += 4) {
        if (map[i] < lo || map[i] > hi) violated("map coverage outside coverage +- the variation");
        if (map[i + 1] != 0 || map[i + 2] != type || map[i + 3] != 255) violated("map G, B or A");
    }
    // Only the documented fields changed, to valid values (the layers, with decks: their
    // order is checked by csk_settings_validate below, which refuses overlaps).
    csk_settings expected = before;
    expected.coverage = w.coverage > 0 ? 1.0f : 0.0f;
    if (w.flags & CSK_METAR_FLAG_LAYER_ALTITUDES) {
        expected.layer_bottom_m = w.layer_bottom_m;
        expected.layer_top_m = w.layer_top_m;
    }
    if (layered) {
        if (!(s.coverage > 0.0f && s.coverage <= 4.0f)) violated("the first deck's coverage multiplier");
        expected.coverage = s.coverage;
        expected.layer_bottom_m = s.layer_bottom_m;
        expected.layer_top_m = s.layer_top_m;
        std::memcpy(&expected.layer2_bottom_m, &s.layer2_bottom_m, 12 * sizeof(float)); // layer2_* .. layer4_*
    }
    if (w.flags & CSK_METAR_FLAG_WIND) {
        expected.wind_speed_mps = w.wind_speed_mps;
        if (!(w.flags & CSK_METAR_FLAG_WIND_VARIABLE) && w.wind_speed_mps > 0) {
            if (!in(s.wind_direction_deg, 0, 360)) violated("wind direction out of range");
            const double turned = std::fmod(double(s.wind_direction_deg) - w.wind_from_deg + 720.0, 360.0);
            const double diff = std::fabs(turned - 180.0);
            if (diff > 1e-3) violated("wind direction is not the reverse of wind_from_deg");
            expected.wind_direction_deg = s.wind_direction_deg;
        }
    }
    if (std::memcmp(&expected, &s, sizeof s) != 0) violated("apply changed other settings fields or wrong values");
    if (csk_settings_validate(&s, nullptr, &message) != CSK_SUCCESS) violated("applied settings invalid", message);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size); // NUL-terminated by c_str()
    uint32_t hash = 2166136261u;
    for (size_t i = 0; i < size; ++i) hash = (hash ^ data[i]) * 16777619u;

    csk_metar_weather w;
    std::memset(&w, 0x5A, sizeof w); // a refusal must leave this as it is
    csk_metar_weather untouched;
    std::memcpy(&untouched, &w, sizeof w);
    const char* message = nullptr;
    const csk_result r = csk_metar_parse(text.c_str(), &w, &message);
    if (r != CSK_SUCCESS && r != CSK_ERROR_INVALID_ARGUMENT) violated("unexpected result", csk_result_to_string(r));
    if (message == nullptr) violated("no message");
    csk_metar_weather again{};
    if (csk_metar_parse(text.c_str(), &again, nullptr) != r) violated("parse not deterministic");
    if (r != CSK_SUCCESS) {
        if (message[0] == '\0') violated("a refusal without a message");
        if (std::strlen(message) > 1023) violated("message longer than its buffer");
        if (std::memcmp(&w, &untouched, sizeof w) != 0) violated("a refusal changed the output");
        return 0;
    }
    // On success the message holds the warnings, exactly when the flag says there are some.
    if ((message[0] != '\0') != ((w.flags & CSK_METAR_FLAG_WARNINGS) != 0))
        violated("warnings and CSK_METAR_FLAG_WARNINGS disagree", message);
    if (std::strlen(message) > 1023) violated("warnings longer than their buffer");
    // Every field but the padding (after `type`, and at the end).
    const size_t first = offsetof(csk_metar_weather, next);
    const size_t end = offsetof(csk_metar_weather, layer_top_m) + sizeof w.layer_top_m;
    if (w.type != again.type ||
        std::memcmp(reinterpret_cast<const char*>(&w) + first, reinterpret_cast<const char*>(&again) + first,
                    end - first) != 0)
        violated("parse not deterministic (fields)");
    check_parsed(w);
    check_applied(w, hash, 1 + (hash >> 28));
    return 0;
}
