// METAR reports: the parser (csk_metar_parse) and the mapping to settings and a weather map
// (csk_metar_apply). Pure CPU, no context, no allocation. cloudsky_metar.h documents the
// contract, docs/weather-metar.md the mapping and the calibration of the coverage table.
#include <cloudsky/cloudsky_metar.h>

#include "../core/raw_enum.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace csk::metar {
namespace {

// The first problem found, for the caller's message; on success, the groups skipped.
struct Problem {
    char message[1024] = "";
};

// ---- the calibrated coverage table ------------------------------------------------------
//
// kCoverageTable[row][octas]: the weather-map coverage value c at which the fraction
// octas / 8 of the vertical columns through the layer holds cloud (the detailed density,
// with the presets' erosion 0.35, is above zero somewhere in the column). Measured with the
// CPU model (model/cloud_model.hpp) in the presets' world (4096 m base-noise tiles, 512 m
// detail tiles) over 64 x 64 columns of one base-noise tile, 128 heights per column, for
// seeds 0..7, seed s with the layer bottom at 256 + 512 s m (so that the layers' heights
// spread over one tile): the octas/8 quantile of the least coverage value that puts cloud
// in each column. Rows: stratus (type 0) and stratocumulus (0.5) in a 3000 m layer,
// cumulus (1) in a 4000 m layer (TCU, deep layered cloud) and in a 9000 m layer (CB), about
// what the mapping gives a typical report of each; cumulus is interpolated between its two
// rows by the layer's depth. Single seeds (one altitude each) scatter about +-0.02 around
// these values; for stratus and stratocumulus, other depths move them by about 0.01. 0
// octas is 0 (no cloud); 8 octas is 1, the densest overcast the model makes (every column
// holds cloud from about 0.58..0.74 on). tests/unit/test_metar.cpp recomputes points of
// these curves.
const float kCoverageTable[4][9] = {
    {0.0f, 0.3909f, 0.4266f, 0.4536f, 0.4777f, 0.5012f, 0.5274f, 0.5626f, 1.0f}, // stratus, 3000 m
    {0.0f, 0.3547f, 0.3911f, 0.4176f, 0.4407f, 0.4636f, 0.4889f, 0.5213f, 1.0f}, // stratocumulus, 3000 m
    {0.0f, 0.3161f, 0.3453f, 0.3673f, 0.3869f, 0.4062f, 0.4268f, 0.4544f, 1.0f}, // cumulus, 4000 m
    {0.0f, 0.2986f, 0.3264f, 0.3468f, 0.3648f, 0.3827f, 0.4029f, 0.4283f, 1.0f}, // cumulus, 9000 m
};
constexpr float kCumulusDepthM = 4000.0f, kDeepCumulusDepthM = 9000.0f;

// The coverage value for `sky_cover` (0..1) of a layer of type `cloud_type`, `depth_m` deep:
// linear in octas between the table's entries, and between the types' rows.
float coverage_for(float sky_cover, float cloud_type, float depth_m) {
    if (!(sky_cover > 0.0f)) return 0.0f;
    const float octas = std::fmin(sky_cover, 1.0f) * 8.0f;
    const int lo = std::min(int(octas), 7);
    const float f = octas - float(lo);
    auto row = [&](int t) { return kCoverageTable[t][lo] + (kCoverageTable[t][lo + 1] - kCoverageTable[t][lo]) * f; };
    const float deep =
        std::fmin(std::fmax((depth_m - kCumulusDepthM) / (kDeepCumulusDepthM - kCumulusDepthM), 0.0f), 1.0f);
    const float cumulus = row(2) + (row(3) - row(2)) * deep;
    const float type = std::fmin(std::fmax(cloud_type, 0.0f), 1.0f);
    const float c = type <= 0.5f ? row(0) + (row(1) - row(0)) * (type * 2.0f)
                                 : row(1) + (cumulus - row(1)) * (type * 2.0f - 1.0f);
    return std::fmin(std::fmax(c, 0.0f), 1.0f);
}

// Fraction of the layer's height that a type's profile fills with cloud: the middle of
// the profile's fall (csk_height_gradient in csk_cloud_model.glsl), interpolated by type.
constexpr float kFillStratus = 0.17f;        // falls over 0.12..0.22
constexpr float kFillStratocumulus = 0.425f; // 0.30..0.55
constexpr float kFillCumulus = 0.775f;       // 0.60..0.95

float profile_fill(float cloud_type) {
    const float t = std::fmin(std::fmax(cloud_type, 0.0f), 1.0f);
    return t <= 0.5f ? kFillStratus + (kFillStratocumulus - kFillStratus) * (t * 2.0f)
                     : kFillStratocumulus + (kFillCumulus - kFillStratocumulus) * (t * 2.0f - 1.0f);
}

constexpr size_t kMaxReportLength = 4096;
constexpr float kMetresPerHundredFeet = 30.48f;
constexpr float kMetresPerStatuteMile = 1609.344f;
constexpr float kKnot = 0.514444f;
constexpr float kHpaPerInHg = 33.8639f;

// The layer thicknesses of the mapping (m): an ordinary layer, a towering cumulus, a
// cumulonimbus, and the obscuration above a vertical visibility.
constexpr float kLayerThicknessM = 500.0f;
constexpr float kTcuThicknessM = 3000.0f;
constexpr float kCbThicknessM = 7000.0f;
constexpr float kObscurationAboveVvM = 300.0f;
// Depths of reported cloud (m) up to which it counts as stratus, then stratocumulus.
constexpr float kStratusDepthM = 700.0f;
constexpr float kStratocumulusDepthM = 1700.0f;
constexpr float kMaxAltitudeM = 1e5f;

struct Text {
    const char* p = nullptr;
    size_t n = 0;

    char at(size_t i) const { return i < n ? p[i] : '\0'; }
    bool is(const char* s) const { return std::strlen(s) == n && std::memcmp(p, s, n) == 0; }
    bool starts(const char* s) const {
        const size_t k = std::strlen(s);
        return k <= n && std::memcmp(p, s, k) == 0;
    }
    bool ends(const char* s) const {
        const size_t k = std::strlen(s);
        return k <= n && std::memcmp(p + n - k, s, k) == 0;
    }
    Text sub(size_t from, size_t count) const {
        if (from > n) from = n;
        if (count > n - from) count = n - from;
        return Text{p + from, count};
    }
    Text drop_back(size_t k) const { return sub(0, k <= n ? n - k : 0); }
};

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_upper(char c) { return c >= 'A' && c <= 'Z'; }

bool all_digits(Text t) {
    if (t.n == 0) return false;
    for (size_t i = 0; i < t.n; ++i)
        if (!is_digit(t.p[i])) return false;
    return true;
}
bool all_slashes(Text t) {
    if (t.n == 0) return false;
    for (size_t i = 0; i < t.n; ++i)
        if (t.p[i] != '/') return false;
    return true;
}
// The value of a run of at most 9 digits (callers check all_digits first).
uint32_t value_of(Text t) {
    uint32_t v = 0;
    for (size_t i = 0; i < t.n && i < 9; ++i) v = v * 10u + uint32_t(t.p[i] - '0');
    return v;
}

// Whitespace-separated groups of the normalised report.
class Groups {
public:
    Groups(const char* text, size_t length) : text_(text), length_(length) {}
    bool next(Text& out) {
        while (pos_ < length_ && is_space(text_[pos_])) ++pos_;
        if (pos_ >= length_) return false;
        const size_t start = pos_;
        while (pos_ < length_ && !is_space(text_[pos_])) ++pos_;
        out = Text{text_ + start, pos_ - start};
        return true;
    }
    bool peek(Text& out) const {
        Groups copy = *this;
        return copy.next(out);
    }

private:
    static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
    const char* text_;
    size_t length_;
    size_t pos_ = 0;
};

void map_report(csk_metar_weather& w);

class Parser {
public:
    explicit Parser(Problem& problem) : problem_(problem) {}

    csk_result parse(const char* report, csk_metar_weather* out);

private:
    // Both record the problem and return false.
    bool fail(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
    bool fail_group(const char* kind, Text group, const char* why);

    bool parse_header(Groups& groups);
    bool parse_body(Groups& groups);
    bool wind(Text g);
    bool wind_sector(Text g);
    bool visibility_metres(Text g);
    bool visibility_miles(Text g, uint32_t whole, bool has_whole);
    bool runway_visual_range(Text g);
    bool cloud(Text g);
    bool temperature(Text g);
    bool pressure(Text g);
    bool weather(Text g);
    bool add_layer(csk_metar_cover cover, float base_m, csk_metar_convection convection, Text g);
    bool set_visibility(float metres, Text g);
    // A group the sky does not depend on was malformed (its problem just recorded by fail):
    // it is skipped with a warning instead of refusing the report (cloudsky_metar.h).
    void skip_group();
    // A note for the caller on success (a sky group taken in part, a contradiction).
    void warn(const char* fmt, ...) __attribute__((format(printf, 2, 3)));

    Problem& problem_;
    csk_metar_weather w_{};
    char warnings_[sizeof(Problem::message)] = "";
    char clear_word_[8] = ""; // the CAVOK, SKC, CLR, NSC or NCD that set CSK_METAR_FLAG_SKY_CLEAR
    size_t warnings_length_ = 0;
};

bool Parser::fail(const char* fmt, ...) {
    va_list args;
    va_start(args, fmt);
    std::vsnprintf(problem_.message, sizeof problem_.message, fmt, args);
    va_end(args);
    return false;
}

void Parser::warn(const char* fmt, ...) {
    if (warnings_length_ + 8 >= sizeof warnings_) return; // full: the first ones are the useful ones
    if (warnings_length_) {
        std::memcpy(warnings_ + warnings_length_, "; ", 3);
        warnings_length_ += 2;
    }
    va_list args;
    va_start(args, fmt);
    const int n = std::vsnprintf(warnings_ + warnings_length_, sizeof warnings_ - warnings_length_, fmt, args);
    va_end(args);
    if (n > 0) warnings_length_ = std::min(sizeof warnings_ - 1, warnings_length_ + size_t(n));
    w_.flags |= CSK_METAR_FLAG_WARNINGS;
}

void Parser::skip_group() {
    warn("skipped %s", problem_.message);
    problem_.message[0] = '\0';
}

bool Parser::fail_group(const char* kind, Text group, const char* why) {
    const int shown = group.n > 32 ? 32 : int(group.n);
    return fail("%s group '%.*s%s': %s", kind, shown, group.p, group.n > 32 ? "..." : "", why);
}

// [yyyy/mm/dd hh:mm] [METAR|SPECI] [COR] CCCC ddhhmmZ [NIL]
bool Parser::parse_header(Groups& groups) {
    Text g;
    if (!groups.next(g)) return fail("the report is empty");
    // NOAA's files start with the time of the observation: "2024/01/15 12:50".
    if (g.n == 10 && g.at(4) == '/' && g.at(7) == '/' && all_digits(g.sub(0, 4)) && all_digits(g.sub(5, 2)) &&
        all_digits(g.sub(8, 2))) {
        Text clock;
        if (groups.peek(clock) && clock.n == 5 && clock.at(2) == ':' && all_digits(clock.sub(0, 2)) &&
            all_digits(clock.sub(3, 2)))
            groups.next(clock);
        if (!groups.next(g)) return fail("the report has no station group after its date line");
    }
    if (g.is("TAF")) return fail("this is a TAF (a forecast), not a METAR or SPECI report");
    if (g.is("METAR") || g.is("SPECI")) {
        if (g.is("SPECI")) w_.flags |= CSK_METAR_FLAG_SPECI;
        const char* type = g.is("SPECI") ? "SPECI" : "METAR";
        if (!groups.next(g)) return fail("the report has no station group after %s", type);
    }
    if (g.is("COR")) {
        w_.flags |= CSK_METAR_FLAG_CORRECTED;
        if (!groups.next(g)) return fail("the report has no station group after COR");
    }
    // The ICAO location indicator: four letters (some national identifiers hold digits
    // after the first letter: K1G4).
    bool station = g.n == 4 && is_upper(g.p[0]);
    for (size_t i = 1; station && i < 4; ++i) station = is_upper(g.p[i]) || is_digit(g.p[i]);
    if (!station)
        return fail_group("station", g,
                          "expected the 4-character ICAO location indicator (a letter, then letters or digits)");
    std::memcpy(w_.station, g.p, 4);
    w_.station[4] = '\0';

    if (!groups.next(g)) return fail("the report ends after the station: no time group (ddhhmmZ)");
    if (g.n != 7 || g.p[6] != 'Z' || !all_digits(g.sub(0, 6)))
        return fail_group("time", g, "expected ddhhmmZ (day, hour, minute UTC)");
    const uint32_t day = value_of(g.sub(0, 2)), hour = value_of(g.sub(2, 2)), minute = value_of(g.sub(4, 2));
    if (day < 1 || day > 31) return fail_group("time", g, "the day must be 01..31");
    if (hour > 23) return fail_group("time", g, "the hour must be 00..23");
    if (minute > 59) return fail_group("time", g, "the minute must be 00..59");
    w_.day = day;
    w_.hour = hour;
    w_.minute = minute;

    Text nil;
    if (groups.peek(nil) && nil.is("NIL")) return fail("the report is NIL: the observation is missing");
    return true;
}

// A cloud group whose amount was not observed: ///nnn or ////// (then CB, TCU or /// may
// follow), or ///CB, ///TCU (an automatic station's convection alone). Other groups that
// start with /// are not cloud groups (////10: a temperature not observed).
bool is_unknown_amount_cloud(Text g) {
    if (g.is("///CB") || g.is("///TCU")) return true;
    if (g.n < 6) return false;
    const Text base = g.sub(3, 3), suffix = g.sub(6, g.n);
    return (all_digits(base) || all_slashes(base)) &&
           (suffix.n == 0 || suffix.is("CB") || suffix.is("TCU") || suffix.is("///"));
}

bool is_stop_word(Text g) {
    return g.is("RMK") || g.is("NOSIG") || g.is("BECMG") || g.is("TEMPO") || g.is("INTER") || g.is("PROB30") ||
           g.is("PROB40");
}

bool Parser::parse_body(Groups& groups) {
    Text g;
    while (groups.next(g)) {
        if (is_stop_word(g)) break;
        if (g.is("AUTO")) {
            w_.flags |= CSK_METAR_FLAG_AUTO;
            continue;
        }
        if (g.is("COR") || (g.n == 3 && g.starts("CC") && is_upper(g.p[2]))) {
            w_.flags |= CSK_METAR_FLAG_CORRECTED;
            continue;
        }
        if (g.is("RTD") || g.is("NDV") || all_slashes(g)) continue; // delayed; no directional variation; not observed
        if (g.is("NIL")) return fail("the report is NIL: the observation is missing");
        // A TAF's validity period (ddhh/ddhh) right after the time: a forecast, not a report.
        if (g.n == 9 && g.p[4] == '/' && all_digits(g.sub(0, 4)) && all_digits(g.sub(5, 4)) &&
            !(w_.flags & (CSK_METAR_FLAG_WIND | CSK_METAR_FLAG_VISIBILITY)) && w_.layer_count == 0)
            return fail_group("validity", g, "this is a TAF (a forecast with its validity period), not a METAR");
        // The sky's groups: a malformed one refuses the report (the sky would be a guess).
        const bool wind_unit = g.ends("KT") || g.ends("MPS") || g.ends("KMH");
        if (g.starts("FEW") || g.starts("SCT") || g.starts("BKN") || g.starts("OVC") || g.starts("VV") ||
            (g.starts("///") && !wind_unit && is_unknown_amount_cloud(g))) {
            if (!cloud(g)) return false;
            continue;
        }
        if (g.is("CAVOK")) {
            if (w_.layer_count) warn("CAVOK after cloud groups: the cloud groups are kept");
            if (w_.flags & CSK_METAR_FLAG_VISIBILITY) {
                warn("CAVOK after a visibility group: the visibility is CAVOK's, 10 km or more");
                w_.flags &= ~CSK_METAR_FLAG_VISIBILITY;
            }
            set_visibility(10000.0f, g);
            w_.flags |= CSK_METAR_FLAG_CAVOK;
            if (!w_.layer_count && !(w_.flags & CSK_METAR_FLAG_SKY_CLEAR)) {
                w_.flags |= CSK_METAR_FLAG_SKY_CLEAR;
                std::snprintf(clear_word_, sizeof clear_word_, "CAVOK");
            }
            continue;
        }
        if (g.is("SKC") || g.is("CLR") || g.is("NSC") || g.is("NCD")) {
            if (w_.layer_count)
                warn("%.*s alongside cloud groups: the cloud groups are kept", int(g.n), g.p);
            else if (!(w_.flags & CSK_METAR_FLAG_SKY_CLEAR)) {
                w_.flags |= CSK_METAR_FLAG_SKY_CLEAR;
                std::snprintf(clear_word_, sizeof clear_word_, "%.*s", int(g.n), g.p);
            }
            continue;
        }
        // Everything else: a malformed group is skipped with a warning.
        bool ok = true;
        if (wind_unit) {
            ok = wind(g);
        } else if (g.n == 7 && g.p[3] == 'V' && all_digits(g.sub(0, 3)) && all_digits(g.sub(4, 3))) {
            ok = wind_sector(g);
        } else if (g.n >= 4 && all_digits(g.sub(0, 4))) {
            ok = visibility_metres(g);
        } else if (g.n >= 3 && g.n <= 4 && g.ends("KM") && all_digits(g.drop_back(2))) {
            ok = set_visibility(float(value_of(g.drop_back(2))) * 1000.0f, g); // nnKM: kilometres
        } else if (g.ends("SM")) {
            ok = visibility_miles(g, 0, false);
        } else if (g.n <= 2 && all_digits(g)) { // the whole miles of "1 1/2SM"
            Text fraction;
            if (groups.peek(fraction) && fraction.ends("SM") && fraction.n > 2 && is_digit(fraction.p[0])) {
                groups.next(fraction);
                ok = visibility_miles(fraction, value_of(g), true);
            } else {
                ok = fail_group("visibility", g,
                                "whole statute miles must be followed by a fraction ending in SM (1 1/2SM)");
            }
        } else if (g.n >= 3 && g.p[0] == 'R' && is_digit(g.p[1])) {
            ok = runway_visual_range(g);
        } else if ((g.p[0] == 'Q' || g.p[0] == 'A') && g.n == 5 && (is_digit(g.p[1]) || g.p[1] == '/')) {
            if (!pressure(g)) skip_group();
            break; // supplementary groups follow: not interpreted
        } else {
            bool has_slash = false;
            for (size_t i = 0; i < g.n; ++i) has_slash = has_slash || g.p[i] == '/';
            ok = has_slash ? temperature(g) : weather(g);
        }
        if (!ok) skip_group();
    }
    return true;
}

// dddff[Gff]KT, dddfff[Gfff]MPS, VRBff..., ///ff..., /////KT; P before a speed: more than.
bool Parser::wind(Text g) {
    const char* kind = "wind";
    if (w_.flags & CSK_METAR_FLAG_WIND) return fail_group(kind, g, "a second wind group");
    float factor = 1.0f;
    Text body;
    if (g.ends("KT")) {
        factor = kKnot;
        body = g.drop_back(2);
    } else if (g.ends("MPS")) {
        body = g.drop_back(3);
    } else {
        factor = 1.0f / 3.6f;
        body = g.drop_back(3);
    }
    if (body.n < 5) return fail_group(kind, g, "expected dddff[Gff] before the unit (KT, MPS or KMH)");
    const Text direction = body.sub(0, 3);
    bool variable = false, direction_missing = false;
    uint32_t from = 0;
    if (direction.is("VRB")) {
        variable = true;
    } else if (all_slashes(direction)) {
        direction_missing = true;
    } else if (all_digits(direction)) {
        from = value_of(direction);
        if (from > 360) return fail_group(kind, g, "the direction must be 000..360 degrees");
    } else {
        return fail_group(kind, g, "the direction must be three digits, VRB or ///");
    }
    // The speed: [P]ff or [P]fff, or // when not observed.
    size_t i = 3;
    auto speed = [&](uint32_t& value, bool& missing) {
        missing = false;
        if (body.at(i) == '/' && body.at(i + 1) == '/') {
            missing = true;
            i += 2;
            return true;
        }
        if (body.at(i) == 'P') ++i;
        size_t digits = 0;
        while (digits < 3 && is_digit(body.at(i + digits))) ++digits;
        if (digits < 2) return false;
        value = value_of(body.sub(i, digits));
        i += digits;
        return true;
    };
    uint32_t mean = 0, gust = 0;
    bool mean_missing = false, gust_missing = false, has_gust = false;
    if (!speed(mean, mean_missing)) return fail_group(kind, g, "the speed must be two or three digits");
    if (body.at(i) == 'G') {
        ++i;
        has_gust = true;
        if (!speed(gust, gust_missing)) return fail_group(kind, g, "the gust must be two or three digits after G");
    }
    if (i != body.n) return fail_group(kind, g, "unexpected characters after the speed");
    if (mean_missing) return true; // wind not observed
    w_.flags |= CSK_METAR_FLAG_WIND;
    if (variable || direction_missing) w_.flags |= CSK_METAR_FLAG_WIND_VARIABLE;
    w_.wind_from_deg = float(from);
    w_.wind_speed_mps = float(mean) * factor;
    w_.wind_gust_mps = has_gust && !gust_missing ? float(gust) * factor : 0.0f;
    return true;
}

bool Parser::wind_sector(Text g) {
    if (w_.flags & CSK_METAR_FLAG_WIND_SECTOR)
        return fail_group("wind sector", g, "a second variable-direction group");
    const uint32_t a = value_of(g.sub(0, 3)), b = value_of(g.sub(4, 3));
    if (a > 360 || b > 360) return fail_group("wind sector", g, "directions must be 000..360 degrees");
    w_.flags |= CSK_METAR_FLAG_WIND_SECTOR;
    w_.wind_sector_from_deg = float(a);
    w_.wind_sector_to_deg = float(b);
    return true;
}

bool Parser::set_visibility(float metres, Text g) {
    if (w_.flags & CSK_METAR_FLAG_VISIBILITY) return fail_group("visibility", g, "a second prevailing visibility");
    w_.flags |= CSK_METAR_FLAG_VISIBILITY;
    w_.visibility_m = metres;
    return true;
}

// vvvv, vvvvNDV, or vvvvD (a lowest visibility toward a compass direction).
bool Parser::visibility_metres(Text g) {
    const uint32_t v = value_of(g.sub(0, 4));
    const float metres = v == 9999 ? 10000.0f : float(v);
    const Text suffix = g.sub(4, g.n);
    if (suffix.n == 0 || suffix.is("NDV")) return set_visibility(metres, g);
    static const char* const kDirections[] = {"N", "NE", "E", "SE", "S", "SW", "W", "NW"};
    for (const char* d : kDirections) {
        if (suffix.is(d)) {
            // The lowest visibility after the prevailing one is not kept; alone, it is the
            // visibility.
            if (w_.flags & CSK_METAR_FLAG_VISIBILITY) return true;
            return set_visibility(metres, g);
        }
    }
    return fail_group("visibility", g, "four digits (metres) may be followed only by NDV or a compass direction");
}

// [M|P]n[n]SM, [M]n/n[n]SM; `whole` the whole miles of a separate group before it.
bool Parser::visibility_miles(Text g, uint32_t whole, bool has_whole) {
    const char* kind = "visibility";
    Text v = g.drop_back(2);
    if (!has_whole && (v.at(0) == 'M' || v.at(0) == 'P')) v = v.sub(1, v.n);
    size_t slash = v.n;
    for (size_t i = 0; i < v.n; ++i)
        if (v.p[i] == '/') {
            slash = i;
            break;
        }
    double miles = 0.0;
    if (slash == v.n) {
        if (has_whole || v.n > 2 || !all_digits(v))
            return fail_group(kind, g, "statute miles must be 1-2 digits or a fraction before SM");
        miles = value_of(v);
    } else {
        const Text num = v.sub(0, slash), den = v.sub(slash + 1, v.n);
        if (num.n > 2 || den.n > 2 || !all_digits(num) || !all_digits(den) || value_of(den) == 0)
            return fail_group(kind, g, "a fraction of statute miles must be n/n before SM (1/2SM, 1/16SM)");
        miles = double(value_of(num)) / double(value_of(den));
    }
    if (has_whole) miles += whole;
    if (miles > 99.0) return fail_group(kind, g, "more than 99 statute miles");
    return set_visibility(float(miles * double(kMetresPerStatuteMile)), g);
}

// Rnn[L|C|R]/...: checked for form, not kept. The forms: a runway visual range
// [P|M]nnnn[V[P|M]nnnn][FT][/][U|D|N] (WMO FM 15 and FMH-1), one not observed (////, with
// its tendency ////N), and the runway state groups some reports carry there (CLRDnn,
// six digits or /, SNOCLO).
bool Parser::runway_visual_range(Text g) {
    const char* kind = "runway visual range";
    size_t i = 1;
    while (i < g.n && i < 3 && is_digit(g.p[i])) ++i;
    if (i != 3) return fail_group(kind, g, "expected Rnn[L|C|R]/...");
    if (g.at(i) == 'L' || g.at(i) == 'C' || g.at(i) == 'R') ++i;
    if (g.at(i) != '/' || i + 1 >= g.n) return fail_group(kind, g, "expected Rnn[L|C|R]/...");
    const Text v = g.sub(i + 1, g.n);
    if (all_slashes(v) || (v.n >= 2 && all_slashes(v.drop_back(1)) && (v.ends("U") || v.ends("D") || v.ends("N"))))
        return true; // not observed
    if ((v.n == 6 && [&] {
            for (size_t k = 0; k < v.n; ++k)
                if (!is_digit(v.p[k]) && v.p[k] != '/') return false;
            return true;
        }()) ||
        (v.n == 6 && v.starts("CLRD") && all_digits(v.sub(4, 2))) || v.is("SNOCLO"))
        return true; // runway state
    size_t k = 0;
    auto range = [&] {
        if (v.at(k) == 'P' || v.at(k) == 'M') ++k;
        if (k + 4 > v.n || !all_digits(v.sub(k, 4))) return false;
        k += 4;
        return true;
    };
    if (!range()) return fail_group(kind, g, "the range must be four digits after an optional P or M");
    if (v.at(k) == 'V') {
        ++k;
        if (!range()) return fail_group(kind, g, "the variation must be V and four digits after an optional P or M");
    }
    if (v.sub(k, 2).is("FT")) k += 2;
    if (v.at(k) == '/' && k + 1 < v.n) ++k;
    if (v.at(k) == 'U' || v.at(k) == 'D' || v.at(k) == 'N') ++k;
    if (k != v.n) return fail_group(kind, g, "unexpected characters after the range ([FT][U|D|N] may follow)");
    return true;
}

bool Parser::add_layer(csk_metar_cover cover, float base_m, csk_metar_convection convection, Text g) {
    if (w_.layer_count >= CSK_METAR_MAX_LAYERS) return fail_group("cloud", g, "more than 8 cloud groups");
    if (w_.flags & CSK_METAR_FLAG_SKY_CLEAR) { // CAVOK, SKC, CLR, NSC or NCD came first
        warn("cloud group '%.*s' after %s: the cloud groups are kept", int(g.n > 32 ? 32 : g.n), g.p, clear_word_);
        w_.flags &= ~CSK_METAR_FLAG_SKY_CLEAR;
    }
    csk_metar_layer& layer = w_.layers[w_.layer_count++];
    layer.cover = cover;
    layer.base_m = base_m;
    layer.convection = convection;
    return true;
}

// FEW|SCT|BKN|OVC nnn|/// [CB|TCU|///], VVnnn, VV///, and ///nnn... (amount unknown).
bool Parser::cloud(Text g) {
    const char* kind = "cloud";
    if (g.starts("VV")) {
        const Text height = g.sub(2, g.n);
        if (height.n != 3 || !(all_digits(height) || all_slashes(height)))
            return fail_group(kind, g, "a vertical visibility must be VV and three digits (hundreds of feet) or ///");
        const float base_m = all_digits(height) ? float(value_of(height)) * kMetresPerHundredFeet : -1.0f;
        return add_layer(CSK_METAR_COVER_VV, base_m, CSK_METAR_CONVECTION_NONE, g);
    }
    if (g.is("///CB") || g.is("///TCU")) // convection seen, amount and base not: a FEW layer
        return add_layer(CSK_METAR_COVER_FEW, -1.0f, g.is("///CB") ? CSK_METAR_CONVECTION_CB : CSK_METAR_CONVECTION_TCU,
                         g);
    if (g.n < 6) return fail_group(kind, g, "the base must be three digits (hundreds of feet) or ///");
    const Text base = g.sub(3, 3);
    if (!all_digits(base) && !all_slashes(base))
        return fail_group(kind, g, "the base must be three digits (hundreds of feet) or ///");
    const Text suffix = g.sub(6, g.n);
    csk_metar_convection convection = CSK_METAR_CONVECTION_NONE;
    if (suffix.is("CB")) {
        convection = CSK_METAR_CONVECTION_CB;
    } else if (suffix.is("TCU")) {
        convection = CSK_METAR_CONVECTION_TCU;
    } else if (suffix.n != 0 && !suffix.is("///")) {
        // A national cloud-type suffix (FEW025SC, BKN030AC): the amount and base decide the sky.
        warn("cloud group '%.*s': '%.*s' after the base is not CB, TCU or ///: the layer is kept without it",
             int(g.n > 32 ? 32 : g.n), g.p, int(suffix.n > 8 ? 8 : suffix.n), suffix.p);
    }
    if (g.starts("///")) {
        // Amount not observed: no layer, unless an automatic station saw convection
        // (//////CB, ///030TCU): then the least amount, FEW, so that the CB or TCU is drawn.
        if (convection == CSK_METAR_CONVECTION_NONE) return true;
        return add_layer(CSK_METAR_COVER_FEW, all_digits(base) ? float(value_of(base)) * kMetresPerHundredFeet : -1.0f,
                         convection, g);
    }
    const csk_metar_cover cover = g.starts("FEW")   ? CSK_METAR_COVER_FEW
                                  : g.starts("SCT") ? CSK_METAR_COVER_SCT
                                  : g.starts("BKN") ? CSK_METAR_COVER_BKN
                                                    : CSK_METAR_COVER_OVC;
    return add_layer(cover, all_digits(base) ? float(value_of(base)) * kMetresPerHundredFeet : -1.0f, convection, g);
}

// One half of TT/DD: [M]nn (M: minus); empty or // when not observed.
bool temperature_half(Text t, float& value, bool& present) {
    present = false;
    if (t.n == 0 || t.is("//")) return true;
    const bool minus = t.at(0) == 'M';
    const Text digits = minus ? t.sub(1, t.n) : t;
    if (digits.n != 2 || !all_digits(digits)) return false;
    const float v = float(value_of(digits));
    value = minus && v != 0.0f ? -v : v;
    present = true;
    return true;
}

// TT/DD, TT/, TT///, ///DD (// for a value not observed).
bool Parser::temperature(Text g) {
    const char* kind = "temperature";
    if (w_.flags & (CSK_METAR_FLAG_TEMPERATURE | CSK_METAR_FLAG_DEWPOINT))
        return fail_group(kind, g, "a second temperature group");
    const size_t slash = g.starts("//") ? 2 : [&] {
        size_t k = 0;
        while (k < g.n && g.p[k] != '/') ++k;
        return k;
    }();
    const Text t = g.sub(0, slash), d = g.sub(slash + 1, g.n);
    float tv = 0.0f, dv = 0.0f;
    bool tp = false, dp = false;
    if (g.at(slash) != '/' || !temperature_half(t, tv, tp) || !temperature_half(d, dv, dp))
        return fail_group(kind, g, "expected TT/DD, each two digits after an optional M (minus), or //");
    if (tp) {
        w_.flags |= CSK_METAR_FLAG_TEMPERATURE;
        w_.temperature_c = tv;
    }
    if (dp) {
        w_.flags |= CSK_METAR_FLAG_DEWPOINT;
        w_.dewpoint_c = dv;
    }
    return true;
}

bool Parser::pressure(Text g) {
    const Text v = g.sub(1, 4);
    if (all_slashes(v)) return true;
    if (!all_digits(v))
        return fail_group("pressure", g, "expected Qnnnn (hPa) or Annnn (hundredths of inHg)");
    w_.flags |= CSK_METAR_FLAG_PRESSURE;
    w_.pressure_hpa = g.p[0] == 'Q' ? float(value_of(v)) : float(value_of(v)) * 0.01f * kHpaPerInHg;
    return true;
}

// Present weather: [-|+][VC] then two-letter codes (descriptors, then phenomena); RE...
// (recent weather) and NSW are checked and not kept.
bool Parser::weather(Text g) {
    static const char* const kCodes[] = {
        "MI", "BC", "PR", "DR", "BL", "SH", "TS", "FZ",                   // descriptors
        "DZ", "RA", "SN", "SG", "IC", "PL", "GR", "GS", "UP",             // precipitation
        "BR", "FG", "FU", "VA", "DU", "SA", "HZ", "PY",                   // obscuration
        "PO", "SQ", "FC", "SS", "DS"};                                    // other
    constexpr int kFirstPrecipitation = 8, kEndPrecipitation = 17;
    if (g.is("NSW")) return true;
    size_t i = 0;
    uint32_t intensity = 2;
    if (g.at(0) == '-' || g.at(0) == '+') {
        intensity = g.at(0) == '-' ? 1 : 3;
        i = 1;
    }
    bool recent = false, vicinity = false;
    if (i == 0 && g.starts("RE") && g.n > 2) {
        recent = true;
        i = 2;
    }
    if (g.sub(i, 2).is("VC")) {
        vicinity = true;
        i += 2;
    }
    auto unknown = [&] {
        return fail("group '%.*s%s' is not a METAR group (wind, visibility, RVR, weather, cloud, temperature or "
                    "pressure)",
                    g.n > 32 ? 32 : int(g.n), g.p, g.n > 32 ? "..." : "");
    };
    if (i >= g.n || (g.n - i) % 2 != 0) return unknown();
    bool precipitation = false, thunder = false;
    for (; i < g.n; i += 2) {
        const Text code = g.sub(i, 2);
        int found = -1;
        for (int k = 0; k < int(sizeof kCodes / sizeof kCodes[0]); ++k)
            if (code.is(kCodes[k])) found = k;
        if (found < 0) return unknown();
        precipitation = precipitation || (found >= kFirstPrecipitation && found < kEndPrecipitation);
        thunder = thunder || code.is("TS");
    }
    if (recent) return true;
    if (precipitation && !vicinity && intensity > w_.precipitation) w_.precipitation = intensity;
    if (thunder) {
        const uint32_t t = vicinity ? 1u : 2u;
        if (t > w_.thunderstorm) w_.thunderstorm = t;
    }
    return true;
}

csk_result Parser::parse(const char* report, csk_metar_weather* out) {
    constexpr csk_result kMalformed = CSK_ERROR_INVALID_ARGUMENT;
    if (!report || !out) {
        fail("%s is NULL", report ? "out_weather" : "report");
        return kMalformed;
    }
    // Characters first, over the whole string: every index read is at most the terminator's.
    size_t length = 0;
    for (; report[length] != '\0'; ++length) {
        if (length >= kMaxReportLength) {
            fail("the report is longer than %u characters", unsigned(kMaxReportLength));
            return kMalformed;
        }
        const unsigned char c = static_cast<unsigned char>(report[length]);
        if (c >= 0x7F || (c < 0x20 && c != '\t' && c != '\n' && c != '\r')) {
            fail("character 0x%02X at offset %u is not printable ASCII", unsigned(c), unsigned(length));
            return kMalformed;
        }
    }
    // Upper case, up to the end-of-report marker '='.
    char text[kMaxReportLength + 1];
    size_t n = 0;
    for (; n < length && report[n] != '='; ++n) {
        const char c = report[n];
        text[n] = c >= 'a' && c <= 'z' ? char(c - 'a' + 'A') : c;
    }
    text[n] = '\0';

    w_ = csk_metar_weather{};
    warnings_[0] = '\0';
    warnings_length_ = 0;
    clear_word_[0] = '\0';
    Groups groups(text, n);
    if (!parse_header(groups) || !parse_body(groups)) return kMalformed;
    map_report(w_);
    *out = w_;
    std::memcpy(problem_.message, warnings_, warnings_length_ + 1); // "" without warnings
    return CSK_SUCCESS;
}

// ---- apply ---------------------------------------------------------------------------

// A small integer hash (for the map's variation only; not the noise volumes' PCG).
uint32_t mix32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7FEB352Du;
    x ^= x >> 15;
    x *= 0x846CA68Bu;
    x ^= x >> 16;
    return x;
}

constexpr int kVariationCells = 4;
constexpr uint32_t kMaxMapSize = 4096;
constexpr float kVariationAmplitude = 0.02f;

uint8_t to_byte(float v) {
    const float c = std::fmin(std::fmax(v, 0.0f), 1.0f);
    return uint8_t(c * 255.0f + 0.5f);
}

void fill_map(const csk_metar_weather& w, uint32_t seed, uint8_t* texels, uint32_t size) {
    const float c = w.coverage;
    const uint8_t type = to_byte(w.cloud_type);
    const float amplitude = std::fmin(kVariationAmplitude, std::fmin(c, 1.0f - c));
    if (!(amplitude > 0.0f)) {
        const uint8_t r = to_byte(c);
        const size_t count = size_t(size) * size;
        for (size_t i = 0; i < count; ++i) {
            texels[4 * i + 0] = r;
            texels[4 * i + 1] = 0;
            texels[4 * i + 2] = type;
            texels[4 * i + 3] = 255;
        }
        return;
    }
    // A tileable value-noise lattice, centred (its mean is the map's mean offset: 0) and
    // scaled to -1..1, so that R keeps the mean `c` and stays in c +- amplitude.
    float lattice[kVariationCells][kVariationCells];
    float mean = 0.0f;
    for (int j = 0; j < kVariationCells; ++j)
        for (int i = 0; i < kVariationCells; ++i) {
            const uint32_t h = mix32(seed * 0x9E3779B9u ^ mix32(uint32_t(j * kVariationCells + i) + 0x632BE5ABu));
            lattice[j][i] = float(h >> 8) * (1.0f / 16777216.0f) * 2.0f - 1.0f;
            mean += lattice[j][i];
        }
    mean /= float(kVariationCells * kVariationCells);
    float largest = 0.0f;
    for (auto& row : lattice)
        for (float& v : row) {
            v -= mean;
            largest = std::fmax(largest, std::fabs(v));
        }
    const float scale = largest > 0.0f ? amplitude / largest : 0.0f;
    for (auto& row : lattice)
        for (float& v : row) v *= scale;

    // Rows of the lattice interpolated per texel row, then across per column. The columns'
    // cells and weights are computed once per block of columns (a small stack array).
    auto smooth = [](float f) { return f * f * (3.0f - 2.0f * f); };
    const float cells_per_texel = float(kVariationCells) / float(size);
    constexpr uint32_t kBlock = 256;
    uint8_t column_cell[kBlock];
    float column_weight[kBlock];
    for (uint32_t x0 = 0; x0 < size; x0 += kBlock) {
        const uint32_t count = std::min(kBlock, size - x0);
        for (uint32_t k = 0; k < count; ++k) {
            const float u = (float(x0 + k) + 0.5f) * cells_per_texel;
            const int i0 = std::min(int(u), kVariationCells - 1);
            column_cell[k] = uint8_t(i0);
            column_weight[k] = smooth(u - float(i0));
        }
        for (uint32_t y = 0; y < size; ++y) {
            const float v = (float(y) + 0.5f) * cells_per_texel;
            const int j0 = std::min(int(v), kVariationCells - 1);
            const int j1 = (j0 + 1) % kVariationCells;
            const float sy = smooth(v - float(j0));
            // This row's R at the lattice columns, in bytes plus 0.5 (rounded down when
            // stored), with the first repeated after the last: the map tiles.
            float row[kVariationCells + 1];
            for (int i = 0; i < kVariationCells; ++i)
                row[i] = 255.0f * (c + lattice[j0][i] + (lattice[j1][i] - lattice[j0][i]) * sy) + 0.5f;
            row[kVariationCells] = row[0];
            uint8_t* out = texels + (size_t(y) * size + x0) * 4;
            for (uint32_t k = 0; k < count; ++k) {
                const int i0 = column_cell[k];
                const float r = row[i0] + (row[i0 + 1] - row[i0]) * column_weight[k];
                out[4 * k + 0] = uint8_t(std::fmin(std::fmax(r, 0.0f), 255.0f));
                out[4 * k + 1] = 0;
                out[4 * k + 2] = type;
                out[4 * k + 3] = 255;
            }
        }
    }
}

bool in_range(float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; }

void map_report(csk_metar_weather& w) {
    w.sky_cover = 0.0f;
    w.coverage = 0.0f;
    w.cloud_type = 0.0f;
    w.layer_bottom_m = 0.0f;
    w.layer_top_m = 0.0f;
    w.flags &= ~CSK_METAR_FLAG_LAYER_ALTITUDES;
    if (w.layer_count == 0) return;

    float octas = 0.0f;
    bool convective = false;
    bool any_base = false, any_significant = false;
    float lowest = 0.0f, lowest_significant = 0.0f, highest_top = 0.0f;
    // A CB or TCU whose base was not observed (FEW///TCU, //////CB): it still towers as deep as
    // a CB or TCU does, from the lowest known base.
    float unknown_base_convection_m = 0.0f;
    for (uint32_t i = 0; i < w.layer_count && i < CSK_METAR_MAX_LAYERS; ++i) {
        const csk_metar_layer& layer = w.layers[i];
        const uint32_t cover = raw_enum(layer.cover);
        const uint32_t convection = raw_enum(layer.convection);
        const bool vv = cover == uint32_t(CSK_METAR_COVER_VV);
        const float layer_octas = cover == CSK_METAR_COVER_FEW   ? 1.5f
                                  : cover == CSK_METAR_COVER_SCT ? 3.5f
                                  : cover == CSK_METAR_COVER_BKN ? 6.0f
                                  : cover == CSK_METAR_COVER_OVC || vv ? 8.0f
                                                                       : 0.0f;
        octas = std::fmax(octas, layer_octas);
        const bool cb = convection == uint32_t(CSK_METAR_CONVECTION_CB);
        const bool tcu = convection == uint32_t(CSK_METAR_CONVECTION_TCU);
        convective = convective || cb || tcu;
        const bool known = layer.base_m >= 0.0f && std::isfinite(layer.base_m);
        if (!known && !vv) { // unknown base: the cover, and a convective cloud's depth
            if (cb || tcu)
                unknown_base_convection_m = std::fmax(unknown_base_convection_m, cb ? kCbThicknessM : kTcuThicknessM);
            continue;
        }
        // A vertical visibility (VV/// counts as 0): the obscuration reaches the ground.
        const float base = vv ? 0.0f : layer.base_m;
        const float thickness = cb    ? kCbThicknessM
                                : tcu ? kTcuThicknessM
                                : vv  ? (known ? layer.base_m : 0.0f) + kObscurationAboveVvM
                                      : kLayerThicknessM;
        const bool significant = cover >= uint32_t(CSK_METAR_COVER_SCT) || cb || tcu;
        if (!any_base || base < lowest) lowest = base;
        if (significant && (!any_significant || base < lowest_significant)) lowest_significant = base;
        any_base = true;
        any_significant = any_significant || significant;
        highest_top = std::fmax(highest_top, base + thickness);
    }
    w.sky_cover = octas / 8.0f;
    if (!any_base) {
        w.cloud_type = convective ? 1.0f : 0.5f;
    } else {
        // A convective cloud of unknown base is significant, and starts with the lowest cloud.
        if (unknown_base_convection_m > 0.0f) {
            lowest_significant = lowest;
            any_significant = true;
        }
        const float bottom = std::fmin(any_significant ? lowest_significant : lowest, kMaxAltitudeM - 1.0f);
        highest_top = std::fmax(highest_top, bottom + unknown_base_convection_m);
        const float depth = std::fmax(highest_top - bottom, 1.0f);
        w.cloud_type = convective || depth > kStratocumulusDepthM ? 1.0f : depth > kStratusDepthM ? 0.5f : 0.0f;
        const float top = std::fmin(bottom + depth / profile_fill(w.cloud_type), kMaxAltitudeM);
        w.layer_bottom_m = bottom;
        w.layer_top_m = std::fmax(top, bottom + 1.0f);
        w.flags |= CSK_METAR_FLAG_LAYER_ALTITUDES;
    }
    // Without altitudes the depth is a typical one: a CB's or TCU's rendered layer (as if
    // its base were known), else the cumulus row's.
    const float unknown_depth =
        unknown_base_convection_m > 0.0f ? unknown_base_convection_m / profile_fill(1.0f) : kCumulusDepthM;
    w.coverage = coverage_for(w.sky_cover, w.cloud_type,
                              (w.flags & CSK_METAR_FLAG_LAYER_ALTITUDES) ? w.layer_top_m - w.layer_bottom_m
                                                                         : unknown_depth);
}

csk_result parse(const char* report, csk_metar_weather* out, Problem& problem) {
    Parser parser(problem);
    return parser.parse(report, out);
}

// ---- several layers (0.5): each reported layer of known base a deck of its own -----------
//
// A deck's cloud: FEW and SCT cumulus 1000 m deep, BKN stratocumulus 800 m, OVC stratus
// 500 m, a CB or TCU cumulus of its tower's depth (7000, 3000 m), VV stratus from the ground
// to 300 m above the vertical visibility; its layer reaches that depth over the type's
// profile fill (as the single layer's top), its coverage value is coverage_for() its own
// amount. Decks go by base; a deck's top stops at the next one's base, unless the lower is
// a CB or TCU, whose tower takes in the decks whose bases it reaches (they are not drawn
// apart). Beyond CSK_MAX_CLOUD_LAYERS decks the highest are folded into the last.
struct Deck {
    float bottom = 0.0f, top = 0.0f, type = 0.0f, coverage = 0.0f;
    bool convective = false;
};
constexpr float kFewSctDepthM = 1000.0f, kBknDepthM = 800.0f, kOvcDepthM = 500.0f;

uint32_t decks_of(const csk_metar_weather& w, Deck out[CSK_MAX_CLOUD_LAYERS]) {
    Deck decks[CSK_METAR_MAX_LAYERS];
    uint32_t n = 0;
    for (uint32_t i = 0; i < w.layer_count && i < CSK_METAR_MAX_LAYERS; ++i) {
        const csk_metar_layer& layer = w.layers[i];
        const uint32_t cover = raw_enum(layer.cover);
        const bool vv = cover == uint32_t(CSK_METAR_COVER_VV);
        const bool known = layer.base_m >= 0.0f && std::isfinite(layer.base_m);
        if (!known && !vv) continue;
        const bool cb = raw_enum(layer.convection) == uint32_t(CSK_METAR_CONVECTION_CB);
        const bool tcu = raw_enum(layer.convection) == uint32_t(CSK_METAR_CONVECTION_TCU);
        const float octas = cover == CSK_METAR_COVER_FEW   ? 1.5f
                            : cover == CSK_METAR_COVER_SCT ? 3.5f
                            : cover == CSK_METAR_COVER_BKN ? 6.0f
                                                           : 8.0f; // OVC, VV
        Deck d;
        d.convective = cb || tcu;
        d.type = d.convective || cover <= uint32_t(CSK_METAR_COVER_SCT) ? 1.0f
                 : cover == CSK_METAR_COVER_BKN                         ? 0.5f
                                                                        : 0.0f;
        const float depth = cb ? kCbThicknessM
                            : tcu ? kTcuThicknessM
                            : vv ? (known ? layer.base_m : 0.0f) + kObscurationAboveVvM
                            : cover <= uint32_t(CSK_METAR_COVER_SCT) ? kFewSctDepthM
                            : cover == CSK_METAR_COVER_BKN ? kBknDepthM
                                                           : kOvcDepthM;
        d.bottom = std::fmin(vv ? 0.0f : layer.base_m, kMaxAltitudeM - 1.0f);
        d.top = std::fmin(d.bottom + depth / profile_fill(d.type), kMaxAltitudeM);
        d.coverage = coverage_for(octas / 8.0f, d.type, d.top - d.bottom);
        decks[n++] = d;
    }
    for (uint32_t i = 1; i < n; ++i) // by base
        for (uint32_t j = i; j > 0 && decks[j].bottom < decks[j - 1].bottom; --j) std::swap(decks[j], decks[j - 1]);
    uint32_t count = 0;
    for (uint32_t i = 0; i < n; ++i) {
        Deck d = decks[i];
        if (count > 0) {
            Deck& below = out[count - 1];
            if (d.bottom < below.bottom + 1.0f || (below.convective && d.bottom < below.top)) {
                // The same base, or inside a tower: one deck, with the larger cover.
                below.coverage = std::fmax(below.coverage, d.coverage);
                below.top = std::fmax(below.top, d.top);
                continue;
            }
            below.top = std::fmin(below.top, d.bottom);
            if (count == CSK_MAX_CLOUD_LAYERS) { // fold into the last deck
                below.top = std::fmax(below.top, d.top);
                below.coverage = std::fmax(below.coverage, d.coverage);
                continue;
            }
        }
        out[count++] = d;
    }
    return count;
}

csk_result apply(const csk_metar_weather* w, uint32_t seed, csk_settings* s, uint8_t* texels, size_t texel_bytes,
                 uint32_t map_size, Problem& problem) {
    auto fail = [&](csk_result r, const char* fmt, auto... args) {
        if constexpr (sizeof...(args) == 0) {
            std::snprintf(problem.message, sizeof problem.message, "%s", fmt);
        } else {
            std::snprintf(problem.message, sizeof problem.message, fmt, args...);
        }
        return r;
    };
    if (!w) return fail(CSK_ERROR_INVALID_ARGUMENT, "weather is NULL");
    if (raw_enum(w->type) != 0)
        return fail(CSK_ERROR_INVALID_ARGUMENT, "weather.type is %u, expected 0", raw_enum(w->type));
    if (w->next) return fail(CSK_ERROR_INVALID_ARGUMENT, "weather.next is not NULL");
    if (s) {
        if (!has_type(*s, CSK_STRUCTURE_TYPE_SETTINGS))
            return fail(CSK_ERROR_INVALID_ARGUMENT,
                        "settings.type is %u, expected CSK_STRUCTURE_TYPE_SETTINGS (%d) or 0", raw_enum(s->type),
                        int(CSK_STRUCTURE_TYPE_SETTINGS));
        if (s->next) return fail(CSK_ERROR_INVALID_ARGUMENT, "settings.next is not NULL");
    }
    if (w->layer_count > CSK_METAR_MAX_LAYERS)
        return fail(CSK_ERROR_OUT_OF_RANGE, "weather.layer_count is %u, at most %d", w->layer_count,
                    CSK_METAR_MAX_LAYERS);
    if (!in_range(w->coverage, 0.0f, 1.0f))
        return fail(CSK_ERROR_OUT_OF_RANGE, "weather.coverage is %g, valid range is 0..1", double(w->coverage));
    if (!in_range(w->cloud_type, 0.0f, 1.0f))
        return fail(CSK_ERROR_OUT_OF_RANGE, "weather.cloud_type is %g, valid range is 0..1", double(w->cloud_type));
    const bool altitudes = (w->flags & CSK_METAR_FLAG_LAYER_ALTITUDES) != 0;
    if (altitudes) {
        if (!in_range(w->layer_bottom_m, 0.0f, kMaxAltitudeM - 1.0f))
            return fail(CSK_ERROR_OUT_OF_RANGE, "weather.layer_bottom_m is %g, valid range is 0..99999 m",
                        double(w->layer_bottom_m));
        if (!in_range(w->layer_top_m, 1.0f, kMaxAltitudeM) ||
            double(w->layer_top_m) - double(w->layer_bottom_m) < 1.0)
            return fail(CSK_ERROR_OUT_OF_RANGE,
                        "weather.layer_top_m is %g: at most 1e5 m and at least 1 m above layer_bottom_m (%g m)",
                        double(w->layer_top_m), double(w->layer_bottom_m));
    }
    const bool wind = (w->flags & CSK_METAR_FLAG_WIND) != 0;
    if (wind) {
        if (!in_range(w->wind_speed_mps, 0.0f, 1000.0f))
            return fail(CSK_ERROR_OUT_OF_RANGE, "weather.wind_speed_mps is %g, valid range is 0..1000 m/s",
                        double(w->wind_speed_mps));
        if (!in_range(w->wind_from_deg, 0.0f, 360.0f))
            return fail(CSK_ERROR_OUT_OF_RANGE, "weather.wind_from_deg is %g, valid range is 0..360",
                        double(w->wind_from_deg));
    }
    if (texels) {
        if (map_size < 1 || map_size > kMaxMapSize)
            return fail(CSK_ERROR_SIZE_MISMATCH, "map_size is %u, valid range is 1..4096", map_size);
        const size_t needed = size_t(map_size) * map_size * 4;
        if (texel_bytes < needed)
            return fail(CSK_ERROR_SIZE_MISMATCH, "texel_bytes is %zu, a %ux%u RGBA8 map needs %zu", texel_bytes,
                        map_size, map_size, needed);
    }

    // Two decks or more (0.5): the first in the settings' first layer (the map's type is its
    // type), the others in layer2..layer4; each layer's coverage multiplier scales the map's
    // coverage (w->coverage, the largest amount) to its own.
    Deck decks[CSK_MAX_CLOUD_LAYERS];
    const uint32_t deck_count = w->coverage > 0.0f && altitudes ? decks_of(*w, decks) : 0u;
    const bool layered = deck_count >= 2;
    if (s) {
        s->coverage = w->coverage > 0.0f ? 1.0f : 0.0f;
        if (altitudes) {
            s->layer_bottom_m = w->layer_bottom_m;
            s->layer_top_m = w->layer_top_m;
        }
        float* extra[3][4] = {{&s->layer2_bottom_m, &s->layer2_top_m, &s->layer2_coverage, &s->layer2_type},
                              {&s->layer3_bottom_m, &s->layer3_top_m, &s->layer3_coverage, &s->layer3_type},
                              {&s->layer4_bottom_m, &s->layer4_top_m, &s->layer4_coverage, &s->layer4_type}};
        for (auto& layer : extra)
            for (float* field : layer) *field = 0.0f;
        if (layered) {
            s->layer_bottom_m = decks[0].bottom;
            s->layer_top_m = std::fmax(decks[0].top, decks[0].bottom + 1.0f);
            s->coverage = std::fmin(decks[0].coverage / w->coverage, 4.0f);
            for (uint32_t k = 1; k < deck_count; ++k) {
                *extra[k - 1][0] = decks[k].bottom;
                *extra[k - 1][1] = std::fmax(decks[k].top, decks[k].bottom + 1.0f);
                *extra[k - 1][2] = std::fmin(decks[k].coverage / w->coverage, 4.0f);
                *extra[k - 1][3] = decks[k].type;
            }
        }
        if (wind) {
            s->wind_speed_mps = w->wind_speed_mps;
            if (!(w->flags & CSK_METAR_FLAG_WIND_VARIABLE) && w->wind_speed_mps > 0.0f) {
                float toward = std::fmod(w->wind_from_deg + 180.0f, 360.0f);
                if (!(toward >= 0.0f && toward <= 360.0f)) toward = 0.0f;
                s->wind_direction_deg = toward;
            }
        }
    }
    if (texels) {
        csk_metar_weather mapped = *w;
        if (layered) mapped.cloud_type = decks[0].type; // the first layer's type is the map's
        fill_map(mapped, seed, texels, map_size);
    }
    problem.message[0] = '\0';
    return CSK_SUCCESS;
}

} // namespace
} // namespace csk::metar

extern "C" {

CSK_API csk_result csk_metar_parse(const char* report, csk_metar_weather* out_weather, const char** message) {
    thread_local csk::metar::Problem problem;
    problem = csk::metar::Problem{};
    csk_result r = CSK_ERROR_INVALID_ARGUMENT;
    try {
        r = csk::metar::parse(report, out_weather, problem);
    } catch (...) { // nothing in the parser throws; nothing may leave the C API either
        std::snprintf(problem.message, sizeof problem.message, "internal error");
        r = CSK_ERROR_INVALID_ARGUMENT;
    }
    if (message) *message = problem.message; // on success "" or the warnings
    return r;
}

CSK_API csk_result csk_metar_apply(const csk_metar_weather* weather, uint32_t seed, csk_settings* inout_settings,
                                   uint8_t* texels, size_t texel_bytes, uint32_t map_size, const char** message) {
    thread_local csk::metar::Problem problem;
    problem = csk::metar::Problem{};
    csk_result r = CSK_ERROR_INVALID_ARGUMENT;
    try {
        r = csk::metar::apply(weather, seed, inout_settings, texels, texel_bytes, map_size, problem);
    } catch (...) {
        std::snprintf(problem.message, sizeof problem.message, "internal error");
        r = CSK_ERROR_INVALID_ARGUMENT;
    }
    if (message) *message = r == CSK_SUCCESS ? "" : problem.message;
    return r;
}

} // extern "C"
