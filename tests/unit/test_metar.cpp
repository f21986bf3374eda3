// METAR parsing and the mapping to settings and a weather map (cloudsky_metar.h), and the
// calibration of the coverage table against the cloud model.
#include <cloudsky/cloudsky_metar.h>

#include "model/cloud_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace m = csk::model;

namespace {

constexpr float kKt = 0.514444f;
constexpr float kFt100 = 30.48f;
constexpr float kSm = 1609.344f;
constexpr float kInHg = 33.8639f;

// The calibrated coverage values the table gives (metar.cpp), for the expectations below.
constexpr float kStratus[9] = {0.0f, 0.3909f, 0.4266f, 0.4536f, 0.4777f, 0.5012f, 0.5274f, 0.5626f, 1.0f};
constexpr float kStratocumulus[9] = {0.0f, 0.3547f, 0.3911f, 0.4176f, 0.4407f, 0.4636f, 0.4889f, 0.5213f, 1.0f};
constexpr float kCumulus[9] = {0.0f, 0.3161f, 0.3453f, 0.3673f, 0.3869f, 0.4062f, 0.4268f, 0.4544f, 1.0f};
// Cumulus in a 9000 m layer; CB layers (9032 m) are at the end of the depth interpolation.
constexpr float kDeepCumulus[9] = {0.0f, 0.2986f, 0.3264f, 0.3468f, 0.3648f, 0.3827f, 0.4029f, 0.4283f, 1.0f};
float half(const float* table, int octas) { return 0.5f * (table[octas] + table[octas + 1]); }

struct Layer {
    csk_metar_cover cover;
    float base_m;
    csk_metar_convection convection;
};

constexpr float kNone = -1000.0f; // an expectation that does not apply (flag not set)

struct Case {
    const char* report;
    const char* station;
    uint32_t day, hour, minute;
    uint32_t flags; // exactly these flags
    float wind_from_deg, wind_speed_mps, wind_gust_mps;
    float visibility_m;
    uint32_t precipitation, thunderstorm;
    std::vector<Layer> layers;
    float temperature_c, dewpoint_c, pressure_hpa;
    // The mapping.
    float sky_cover, coverage, cloud_type, layer_bottom_m, layer_top_m;
    float toward_deg; // settings.wind_direction_deg after apply (kNone: left as it was)
};

constexpr uint32_t W = CSK_METAR_FLAG_WIND, VIS = CSK_METAR_FLAG_VISIBILITY, T = CSK_METAR_FLAG_TEMPERATURE,
                   D = CSK_METAR_FLAG_DEWPOINT, P = CSK_METAR_FLAG_PRESSURE, ALT = CSK_METAR_FLAG_LAYER_ALTITUDES,
                   CLR = CSK_METAR_FLAG_SKY_CLEAR, CAVOK = CSK_METAR_FLAG_CAVOK, VRB = CSK_METAR_FLAG_WIND_VARIABLE,
                   SECTOR = CSK_METAR_FLAG_WIND_SECTOR;
constexpr csk_metar_cover FEW = CSK_METAR_COVER_FEW, SCT = CSK_METAR_COVER_SCT, BKN = CSK_METAR_COVER_BKN,
                          OVC = CSK_METAR_COVER_OVC, VV = CSK_METAR_COVER_VV;
constexpr csk_metar_convection NO = CSK_METAR_CONVECTION_NONE, TCU = CSK_METAR_CONVECTION_TCU,
                               CB = CSK_METAR_CONVECTION_CB;

// Layer tops by the documented rule: bottom + depth / fill (stratus 0.17, stratocumulus
// 0.425, cumulus 0.775).
float top_of(float bottom, float depth, float fill) { return bottom + depth / fill; }

const std::vector<Case>& cases() {
    static const std::vector<Case> list = {
        // London Heathrow: the brief's example. Bottom: SCT025 (FEW012 below is not
        // significant); depth to BKN040's top 1219.2 + 500 - 762 = 957.2 m: stratocumulus.
        {"EGLL 151250Z 24012KT 9999 FEW012 SCT025 BKN040 12/08 Q1012", "EGLL", 15, 12, 50, W | VIS | T | D | P | ALT,
         240, 12 * kKt, 0, 10000, 0, 0, {{FEW, 12 * kFt100, NO}, {SCT, 25 * kFt100, NO}, {BKN, 40 * kFt100, NO}}, 12,
         8, 1012, 0.75f, kStratocumulus[6], 0.5f, 762.0f, top_of(762.0f, 957.2f, 0.425f), 60},
        // New York JFK, US style: METAR prefix, gusts, statute miles, M temperatures, A
        // altimeter, remarks. SCT250 alone is significant: a thin layer (stratus) at 7620 m.
        {"METAR KJFK 151251Z 31015G25KT 10SM FEW050 SCT250 M02/M13 A3012 RMK AO2 SLP201 T10221133", "KJFK", 15, 12,
         51, W | VIS | T | D | P | ALT, 310, 15 * kKt, 25 * kKt, 10 * kSm, 0, 0,
         {{FEW, 50 * kFt100, NO}, {SCT, 250 * kFt100, NO}}, -2, -13, 30.12f * kInHg, 3.5f / 8, half(kStratus, 3),
         0.0f, 7620.0f, top_of(7620.0f, 500.0f, 0.17f), 130},
        // Paris CDG: CAVOK, NOSIG. No cloud: coverage 0, the layer left as it was.
        {"LFPG 151300Z 18005KT CAVOK 22/12 Q1018 NOSIG", "LFPG", 15, 13, 0, W | VIS | CAVOK | CLR | T | D | P, 180,
         5 * kKt, 0, 10000, 0, 0, {}, 22, 12, 1018, 0, 0, 0, 0, 0, 0},
        // San Francisco in fog: calm, 1/4SM, VV002 (the obscuration from the ground up to
        // 300 m above the vertical visibility: 360.96 m deep, stratus).
        {"KSFO 151256Z 00000KT 1/4SM FG VV002 11/11 A2998 RMK AO2", "KSFO", 15, 12, 56, W | VIS | T | D | P | ALT, 0,
         0, 0, 0.25f * kSm, 0, 0, {{VV, 2 * kFt100, NO}}, 11, 11, 29.98f * kInHg, 1.0f, 1.0f, 0.0f, 0.0f,
         top_of(0.0f, 2 * kFt100 + 300.0f, 0.17f), kNone},
        // Frankfurt: VRB wind, FEW CB (significant, cumulus, 7000 m deep); TEMPO ends it.
        {"EDDF 151250Z VRB03KT 9999 FEW040CB 25/15 Q1015 TEMPO TSRA", "EDDF", 15, 12, 50,
         W | VRB | VIS | T | D | P | ALT, 0, 3 * kKt, 0, 10000, 0, 0, {{FEW, 40 * kFt100, CB}}, 25, 15, 1015,
         1.5f / 8, half(kDeepCumulus, 1), 1.0f, 1219.2f, top_of(1219.2f, 7000.0f, 0.775f), kNone},
        // Moscow Sheremetyevo: MPS, M temperatures, a runway state group after the QNH.
        {"UUEE 151300Z 27005MPS 9999 BKN020 OVC050 M05/M08 Q1025 R24L/290050 NOSIG", "UUEE", 15, 13, 0,
         W | VIS | T | D | P | ALT, 270, 5, 0, 10000, 0, 0, {{BKN, 20 * kFt100, NO}, {OVC, 50 * kFt100, NO}}, -5, -8,
         1025, 1.0f, 1.0f, 0.5f, 609.6f, top_of(609.6f, 1414.4f, 0.425f), 90},
        // Tokyo Haneda: TCU (cumulus; 3000 m above its base).
        {"RJTT 151300Z 34010KT 9999 FEW020 SCT030TCU BKN100 18/10 Q1020 NOSIG", "RJTT", 15, 13, 0,
         W | VIS | T | D | P | ALT, 340, 10 * kKt, 0, 10000, 0, 0,
         {{FEW, 20 * kFt100, NO}, {SCT, 30 * kFt100, TCU}, {BKN, 100 * kFt100, NO}}, 18, 10, 1020, 0.75f,
         kCumulus[6], 1.0f, 914.4f, top_of(914.4f, 3000.0f, 0.775f), 160},
        // Sydney: light showers, Australian remarks.
        {"YSSY 151300Z 16015KT 9999 -SHRA SCT020 BKN035 15/11 Q1016 RMK RF00.2/000.4", "YSSY", 15, 13, 0,
         W | VIS | T | D | P | ALT, 160, 15 * kKt, 0, 10000, 1, 0, {{SCT, 20 * kFt100, NO}, {BKN, 35 * kFt100, NO}},
         15, 11, 1016, 0.75f, kStratocumulus[6], 0.5f, 609.6f, top_of(609.6f, 957.2f, 0.425f), 340},
        // Chicago O'Hare in snow: gusts, 1 1/2SM (two groups), two obscurations.
        {"KORD 151251Z 27018G29KT 1 1/2SM -SN BR BKN008 OVC015 M06/M08 A2980 RMK AO2 PK WND 28032/1215", "KORD", 15,
         12, 51, W | VIS | T | D | P | ALT, 270, 18 * kKt, 29 * kKt, 1.5f * kSm, 1, 0,
         {{BKN, 8 * kFt100, NO}, {OVC, 15 * kFt100, NO}}, -6, -8, 29.80f * kInHg, 1.0f, 1.0f, 0.5f, 243.84f,
         top_of(243.84f, 713.36f, 0.425f), 90},
        // London Gatwick: SPECI, AUTO, a variable sector, moderate rain, low overcast (stratus).
        {"SPECI EGKK 151320Z AUTO 22015G27KT 190V250 4000 RA BKN007 OVC012 10/09 Q0998", "EGKK", 15, 13, 20,
         CSK_METAR_FLAG_SPECI | CSK_METAR_FLAG_AUTO | W | SECTOR | VIS | T | D | P | ALT, 220, 15 * kKt, 27 * kKt,
         4000, 2, 0, {{BKN, 7 * kFt100, NO}, {OVC, 12 * kFt100, NO}}, 10, 9, 998, 1.0f, 1.0f, 0.0f, 213.36f,
         top_of(213.36f, 652.4f, 0.17f), 40},
        // Beijing: a correction before the station, MPS, mist, NSC.
        {"METAR COR ZBAA 151300Z 36004MPS 2500 BR NSC 03/01 Q1030 NOSIG", "ZBAA", 15, 13, 0,
         CSK_METAR_FLAG_CORRECTED | W | VIS | CLR | T | D | P, 360, 4, 0, 2500, 0, 0, {}, 3, 1, 1030, 0, 0, 0, 0, 0,
         180},
        // Dubai: dust, a variable sector up to 360.
        {"OMDB 151300Z 33012KT 290V360 6000 DU NSC 38/10 Q1008 NOSIG", "OMDB", 15, 13, 0,
         W | SECTOR | VIS | CLR | T | D | P, 330, 12 * kKt, 0, 6000, 0, 0, {}, 38, 10, 1008, 0, 0, 0, 0, 0, 150},
        // Sao Paulo Guarulhos: a thunderstorm, showers in the vicinity, FEW CB the bottom.
        {"SBGR 151300Z 12008KT 9000 TS VCSH FEW025CB SCT030 BKN080 27/20 Q1015", "SBGR", 15, 13, 0,
         W | VIS | T | D | P | ALT, 120, 8 * kKt, 0, 9000, 0, 2,
         {{FEW, 25 * kFt100, CB}, {SCT, 30 * kFt100, NO}, {BKN, 80 * kFt100, NO}}, 27, 20, 1015, 0.75f,
         kDeepCumulus[6], 1.0f, 762.0f, top_of(762.0f, 7000.0f, 0.775f), 300},
        // Toronto: Canadian SKC, 15SM, cold.
        {"CYYZ 151300Z 25020G30KT 15SM SKC M15/M22 A3035 RMK SLP289", "CYYZ", 15, 13, 0, W | VIS | CLR | T | D | P,
         250, 20 * kKt, 30 * kKt, 15 * kSm, 0, 0, {}, -15, -22, 30.35f * kInHg, 0, 0, 0, 0, 0, 70},
        // Denver: CLR, dew point below zero.
        {"KDEN 151253Z 20012KT 10SM CLR 25/M01 A3015 RMK AO2", "KDEN", 15, 12, 53, W | VIS | CLR | T | D | P, 200,
         12 * kKt, 0, 10 * kSm, 0, 0, {}, 25, -1, 30.15f * kInHg, 0, 0, 0, 0, 0, 20},
        // Amsterdam: KMH, heavy rain, three layers, a BECMG trend.
        {"EHAM 151255Z 23020G32KMH 7000 +RA SCT008 BKN012 OVC020 08/07 Q0985 BECMG 9999", "EHAM", 15, 12, 55,
         W | VIS | T | D | P | ALT, 230, 20 / 3.6f, 32 / 3.6f, 7000, 3, 0,
         {{SCT, 8 * kFt100, NO}, {BKN, 12 * kFt100, NO}, {OVC, 20 * kFt100, NO}}, 8, 7, 985, 1.0f, 1.0f, 0.5f,
         243.84f, top_of(243.84f, 865.76f, 0.425f), 50},
        // Los Angeles: P6SM.
        {"KLAX 151253Z 25008KT P6SM SKC 20/12 A2996", "KLAX", 15, 12, 53, W | VIS | CLR | T | D | P, 250, 8 * kKt, 0,
         6 * kSm, 0, 0, {}, 20, 12, 29.96f * kInHg, 0, 0, 0, 0, 0, 70},
        // Innsbruck: NDV, a variable sector.
        {"LOWI 151250Z 08003KT 050V120 9999NDV FEW060 SCT110 19/06 Q1022", "LOWI", 15, 12, 50,
         W | SECTOR | VIS | T | D | P | ALT, 80, 3 * kKt, 0, 10000, 0, 0,
         {{FEW, 60 * kFt100, NO}, {SCT, 110 * kFt100, NO}}, 19, 6, 1022, 3.5f / 8, half(kStratus, 3), 0.0f, 3352.8f,
         top_of(3352.8f, 500.0f, 0.17f), 260},
        // Bergen in fog: runway visual ranges, VV001.
        {"ENBR 151250Z 17008KT 0600 R17/0900N R35/P1500U FG VV001 06/06 Q1003", "ENBR", 15, 12, 50,
         W | VIS | T | D | P | ALT, 170, 8 * kKt, 0, 600, 0, 0, {{VV, kFt100, NO}}, 6, 6, 1003, 1.0f, 1.0f, 0.0f,
         0.0f, top_of(0.0f, kFt100 + 300.0f, 0.17f), 350},
        // Miami: SCT CB above a FEW layer; cirrus BKN250 below the CB's top.
        {"KMIA 151253Z 09010KT 10SM FEW025 SCT045CB BKN250 31/24 A3001 RMK AO2 CB SE MOV NE", "KMIA", 15, 12, 53,
         W | VIS | T | D | P | ALT, 90, 10 * kKt, 0, 10 * kSm, 0, 0,
         {{FEW, 25 * kFt100, NO}, {SCT, 45 * kFt100, CB}, {BKN, 250 * kFt100, NO}}, 31, 24, 30.01f * kInHg, 0.75f,
         kDeepCumulus[6], 1.0f, 1371.6f, top_of(1371.6f, 7000.0f, 0.775f), 270},
        // NOAA's file format: a date line first, '=' at the end. FEW only: its base is the bottom.
        {"2024/01/15 12:50\nEGLL 151250Z 24012KT 9999 FEW012 12/08 Q1012=", "EGLL", 15, 12, 50,
         W | VIS | T | D | P | ALT, 240, 12 * kKt, 0, 10000, 0, 0, {{FEW, 12 * kFt100, NO}}, 12, 8, 1012, 1.5f / 8,
         half(kStratus, 1), 0.0f, 365.76f, top_of(365.76f, 500.0f, 0.17f), 60},
        // An automatic station with nothing observed but the temperature.
        {"EGXX 151250Z AUTO /////KT //// // ////// 12/08 Q////", "EGXX", 15, 12, 50, CSK_METAR_FLAG_AUTO | T | D, 0,
         0, 0, 0, 0, 0, {}, 12, 8, 0, 0, 0, 0, 0, 0, kNone},
        // Lower case, a single BKN layer (stratus).
        {"egll 151250z 24012kt 9999 bkn040 12/08 q1012", "EGLL", 15, 12, 50, W | VIS | T | D | P | ALT, 240, 12 * kKt,
         0, 10000, 0, 0, {{BKN, 40 * kFt100, NO}}, 12, 8, 1012, 0.75f, kStratus[6], 0.0f, 1219.2f,
         top_of(1219.2f, 500.0f, 0.17f), 60},
        // Zurich AUTO: a base not observed (BKN///): cover counts, no altitudes; the
        // missing CB/TCU observation (///) after a base.
        {"LSZH 151250Z AUTO 24005KT 9999 BKN/// FEW080/// 05/03 Q1020", "LSZH", 15, 12, 50,
         CSK_METAR_FLAG_AUTO | W | VIS | T | D | P | ALT, 240, 5 * kKt, 0, 10000, 0, 0,
         {{BKN, -1.0f, NO}, {FEW, 80 * kFt100, NO}}, 5, 3, 1020, 0.75f, kStratus[6], 0.0f, 2438.4f,
         top_of(2438.4f, 500.0f, 0.17f), 60},
        // Fog with the vertical visibility not observed: the obscuration from the ground, 300 m.
        {"EGXX 151250Z 00000KT 0100 FG VV/// 05/05 Q1020", "EGXX", 15, 12, 50, W | VIS | T | D | P | ALT, 0, 0, 0,
         100, 0, 0, {{VV, -1.0f, NO}}, 5, 5, 1020, 1.0f, 1.0f, 0.0f, 0.0f, top_of(0.0f, 300.0f, 0.17f), kNone},
        // Strong wind with P (more than 99 kt), a 360 direction, and temperatures of zero.
        {"KXYZ 010000Z 360P99KT 1SM +TSRAGR OVC005CB 00/M00 A2950", "KXYZ", 1, 0, 0, W | VIS | T | D | P | ALT, 360,
         99 * kKt, 0, kSm, 3, 2, {{OVC, 5 * kFt100, CB}}, 0, 0, 29.50f * kInHg, 1.0f, 1.0f, 1.0f, 152.4f,
         top_of(152.4f, 7000.0f, 0.775f), 180},
    };
    return list;
}

csk_metar_weather parse_ok(const char* report) {
    csk_metar_weather w{};
    const char* message = nullptr;
    EXPECT_EQ(csk_metar_parse(report, &w, &message), CSK_SUCCESS) << report << ": " << (message ? message : "");
    EXPECT_STREQ(message, "");
    return w;
}

csk_settings high() {
    csk_settings s{};
    EXPECT_EQ(csk_settings_default(CSK_PRESET_HIGH, &s), CSK_SUCCESS);
    return s;
}

TEST(Metar, ParsesRealFormatReports) {
    ASSERT_GE(cases().size(), 15u);
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.report);
        const csk_metar_weather w = parse_ok(c.report);
        EXPECT_EQ(w.type, CSK_STRUCTURE_TYPE_DEFAULT);
        EXPECT_EQ(w.next, nullptr);
        EXPECT_STREQ(w.station, c.station);
        EXPECT_EQ(w.day, c.day);
        EXPECT_EQ(w.hour, c.hour);
        EXPECT_EQ(w.minute, c.minute);
        EXPECT_EQ(w.flags, c.flags) << std::hex << "got 0x" << w.flags << " expected 0x" << c.flags;
        EXPECT_NEAR(w.wind_from_deg, c.wind_from_deg, 1e-4);
        EXPECT_NEAR(w.wind_speed_mps, c.wind_speed_mps, 1e-3);
        EXPECT_NEAR(w.wind_gust_mps, c.wind_gust_mps, 1e-3);
        EXPECT_NEAR(w.visibility_m, c.visibility_m, 0.01);
        EXPECT_EQ(w.precipitation, c.precipitation);
        EXPECT_EQ(w.thunderstorm, c.thunderstorm);
        ASSERT_EQ(w.layer_count, c.layers.size());
        for (size_t i = 0; i < c.layers.size(); ++i) {
            EXPECT_EQ(w.layers[i].cover, c.layers[i].cover) << "layer " << i;
            EXPECT_NEAR(w.layers[i].base_m, c.layers[i].base_m, 0.01) << "layer " << i;
            EXPECT_EQ(w.layers[i].convection, c.layers[i].convection) << "layer " << i;
        }
        for (size_t i = c.layers.size(); i < CSK_METAR_MAX_LAYERS; ++i)
            EXPECT_EQ(w.layers[i].cover, CSK_METAR_COVER_NONE);
        EXPECT_EQ(w.temperature_c, c.temperature_c);
        EXPECT_EQ(w.dewpoint_c, c.dewpoint_c);
        EXPECT_NEAR(w.pressure_hpa, c.pressure_hpa, 0.01);
        // The mapping.
        EXPECT_NEAR(w.sky_cover, c.sky_cover, 1e-6);
        EXPECT_NEAR(w.coverage, c.coverage, 1e-5);
        EXPECT_EQ(w.cloud_type, c.cloud_type);
        EXPECT_NEAR(w.layer_bottom_m, c.layer_bottom_m, 0.01);
        EXPECT_NEAR(w.layer_top_m, c.layer_top_m, 0.05);
    }
}

TEST(Metar, AppliesReportsToSettings) {
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.report);
        const csk_metar_weather w = parse_ok(c.report);
        const csk_settings before = high();
        csk_settings s = before;
        const char* message = nullptr;
        ASSERT_EQ(csk_metar_apply(&w, 7, &s, nullptr, 0, 0, &message), CSK_SUCCESS) << message;
        EXPECT_STREQ(message, "");
        // Reports of two decks or more fill the further layers (Metar.SeveralLayersBecomeDecks).
        const bool layered = s.layer2_coverage > 0.0f;
        if (!layered) {
            EXPECT_EQ(s.coverage, c.coverage > 0.0f ? 1.0f : 0.0f);
        }
        if (layered) {
            EXPECT_GT(s.coverage, 0.0f);
        } else if (c.flags & CSK_METAR_FLAG_LAYER_ALTITUDES) {
            EXPECT_NEAR(s.layer_bottom_m, c.layer_bottom_m, 0.01);
            EXPECT_NEAR(s.layer_top_m, c.layer_top_m, 0.05);
        } else {
            EXPECT_EQ(s.layer_bottom_m, before.layer_bottom_m);
            EXPECT_EQ(s.layer_top_m, before.layer_top_m);
        }
        EXPECT_NEAR(s.wind_speed_mps, (c.flags & CSK_METAR_FLAG_WIND) ? c.wind_speed_mps : before.wind_speed_mps,
                    1e-3);
        EXPECT_NEAR(s.wind_direction_deg, c.toward_deg == kNone ? before.wind_direction_deg : c.toward_deg, 1e-3);
        // Nothing else changed, and the result is a valid parameter set.
        csk_settings expected = before;
        expected.coverage = s.coverage;
        expected.layer_bottom_m = s.layer_bottom_m;
        expected.layer_top_m = s.layer_top_m;
        expected.wind_speed_mps = s.wind_speed_mps;
        expected.wind_direction_deg = s.wind_direction_deg;
        if (layered) {
            std::memcpy(&expected.layer2_bottom_m, &s.layer2_bottom_m,
                        sizeof(float) * 12); // layer2_bottom_m .. layer4_type
        }
        EXPECT_EQ(std::memcmp(&expected, &s, sizeof s), 0) << "only the documented fields change";
        EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_SUCCESS) << message;
    }
}

// Reports of several cloud groups (0.5): each deck its layer, with the bases the report gives,
// the types and the order of amounts; one-deck reports keep the single layer.
TEST(Metar, SeveralLayersBecomeDecks) {
    struct Expected {
        const char* report;
        uint32_t layers;           // 1: the single layer (layer2 empty)
        float bottoms[4];          // m above the station
        float types[4];            // layer 2.. (the first layer's is the map's)
        bool tower;                // the lowest deck is a CB or TCU tower (its top above 3000 m)
    };
    const Expected table[] = {
        {"EGLL 151250Z 24012KT 9999 FEW012 SCT025 BKN080 12/08 Q1012", 3, {365.76f, 762.0f, 2438.4f}, {0, 1.0f, 0.5f}},
        {"KJFK 121651Z 31015KT 10SM FEW050 SCT120 BKN250 05/M08 A3012", 3, {1524.0f, 3657.6f, 7620.0f}, {0, 1.0f, 0.5f}},
        {"LFPG 081200Z 20010KT 6000 BKN015 OVC030 08/06 Q1003", 2, {457.2f, 914.4f}, {0, 0.0f}},
        {"KMIA 021753Z 09012KT 10SM SCT020CB BKN100 30/22 A2998", 1, {609.6f}, {0}, true},
        {"EDDF 101020Z 25008KT 9999 FEW020 SCT020 BKN040 OVC060 OVC080 OVC100 10/05 Q1015", 4,
         {609.6f, 1219.2f, 1828.8f, 2438.4f}, {0, 0.5f, 0.0f, 0.0f}},
        {"EGCC 011250Z 24005KT 0200 FG VV001 08/08 Q1020", 1, {0.0f}, {0}},
        {"KSFO 011756Z 29012KT 10SM FEW200 15/08 A3002", 1, {6096.0f}, {0}},
    };
    for (const Expected& e : table) {
        SCOPED_TRACE(e.report);
        const csk_metar_weather w = parse_ok(e.report);
        csk_settings s = high();
        const char* message = nullptr;
        ASSERT_EQ(csk_metar_apply(&w, 7, &s, nullptr, 0, 0, &message), CSK_SUCCESS) << message;
        const float bottoms[4] = {s.layer_bottom_m, s.layer2_bottom_m, s.layer3_bottom_m, s.layer4_bottom_m};
        const float tops[4] = {s.layer_top_m, s.layer2_top_m, s.layer3_top_m, s.layer4_top_m};
        const float coverages[4] = {s.coverage, s.layer2_coverage, s.layer3_coverage, s.layer4_coverage};
        const float types[4] = {0.0f, s.layer2_type, s.layer3_type, s.layer4_type};
        uint32_t layers = 0;
        for (float c : coverages) layers += c > 0.0f;
        EXPECT_EQ(layers, e.layers);
        for (uint32_t k = 0; k < e.layers; ++k) {
            EXPECT_NEAR(bottoms[k], e.bottoms[k], 0.05) << "layer " << k + 1;
            EXPECT_GT(tops[k], bottoms[k]) << "layer " << k + 1;
            if (k > 0) {
                EXPECT_FLOAT_EQ(types[k], e.types[k]) << "layer " << k + 1;
                EXPECT_LE(tops[k - 1], bottoms[k]) << "layers " << k << " and " << k + 1 << " overlap";
            }
        }
        if (e.tower) {
            EXPECT_GT(tops[0] - bottoms[0], 3000.0f) << "the CB's tower reaches through BKN100";
        }
        EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_SUCCESS) << message;
    }
    // Amounts order the decks' coverage: FEW below SCT below BKN (EGLL's three decks).
    csk_settings s = high();
    const csk_metar_weather egll = parse_ok("EGLL 151250Z 24012KT 9999 FEW012 SCT025 BKN080 12/08 Q1012");
    ASSERT_EQ(csk_metar_apply(&egll, 7, &s, nullptr, 0, 0, nullptr), CSK_SUCCESS);
    EXPECT_LT(s.coverage, s.layer2_coverage);
    EXPECT_LT(s.layer2_coverage, s.layer3_coverage * 1.2f); // SCT cumulus vs BKN stratocumulus
    // A one-deck report after a layered one clears the further layers.
    const csk_metar_weather one = parse_ok("KSFO 011756Z 29012KT 10SM SCT030 15/08 A3002");
    ASSERT_EQ(csk_metar_apply(&one, 7, &s, nullptr, 0, 0, nullptr), CSK_SUCCESS);
    EXPECT_EQ(s.layer2_coverage, 0.0f);
    EXPECT_EQ(s.layer3_coverage, 0.0f);
}

TEST(Metar, WindDirectionIsWhereItBlowsToward) {
    struct {
        const char* wind;
        float toward;
    } const table[] = {{"00010KT", 180}, {"09010KT", 270}, {"18010KT", 0}, {"27010KT", 90}, {"36010KT", 180},
                       {"04510KT", 225}};
    for (const auto& t : table) {
        const std::string report = std::string("EGLL 151250Z ") + t.wind + " 9999 FEW010";
        const csk_metar_weather w = parse_ok(report.c_str());
        csk_settings s = high();
        ASSERT_EQ(csk_metar_apply(&w, 0, &s, nullptr, 0, 0, nullptr), CSK_SUCCESS);
        EXPECT_NEAR(s.wind_direction_deg, t.toward, 1e-4) << t.wind;
        EXPECT_NEAR(s.wind_speed_mps, 10 * kKt, 1e-4) << t.wind;
    }
}

TEST(Metar, CoverageGrowsWithCoverAndTypeOrderIsStable) {
    // Single layers are stratus; per type, more octas give more coverage.
    float previous = 0.0f;
    for (const char* cover : {"FEW030", "SCT030", "BKN030", "OVC030"}) {
        const csk_metar_weather w = parse_ok((std::string("EGLL 151250Z 24012KT 9999 ") + cover).c_str());
        EXPECT_EQ(w.cloud_type, 0.0f);
        EXPECT_GT(w.coverage, previous) << cover;
        previous = w.coverage;
    }
    EXPECT_EQ(previous, 1.0f);
}

TEST(Metar, RefusesMalformedReports) {
    const std::string too_long = "EGLL 151250Z 24012KT 9999 " + std::string(5000, 'A');
    std::string many_layers = "EGLL 151250Z 24012KT 9999";
    for (int i = 1; i <= 9; ++i) many_layers += " FEW0" + std::to_string(i) + "0";
    // A report within the length limit that is all spaces after the time, then garbage.
    struct Bad {
        std::string report;
        const char* names; // a word the message must hold (the group), or nullptr
    };
    const std::vector<Bad> bad = {
        {"", "empty"},
        {"   \t\n ", "empty"},
        {"METAR", "station"},
        {"151250Z 24012KT 9999", "station"},
        {"EGLL", "time"},
        {"EGLL 24012KT", "time"},
        {"EGLL 321250Z 24012KT", "day"},
        {"EGLL 001250Z 24012KT", "day"},
        {"EGLL 152450Z 24012KT", "hour"},
        {"EGLL 151260Z 24012KT", "minute"},
        {"EGLL 1512Z 24012KT", "time"},
        {"EGLL 151250Z NIL", "NIL"},
        {"EGLL 151250Z 24012KT 9999 BKN0A0", "cloud"},
        {"EGLL 151250Z 24012KT 9999 FEW12", "cloud"},
        {"EGLL 151250Z 24012KT 9999 VV01", "cloud"},
        {many_layers, "more than 8"},
        {"hello world", "station"},
        {"EGLL 151250Z 24012KT 9999 caf\xC3\xA9", "ASCII"},
        {std::string("EGLL 151250Z 24012KT\x01 9999"), "ASCII"},
        {"EGLL 151250Z 24012KT\x7F", "ASCII"},
        {too_long, "longer than 4096"},
        {"EGLL 151250Z AUTO NIL", "NIL"},
        {"TAF EGLL 151100Z 1512/1618 24012KT 9999 SCT030", "TAF"},
        {"EGLL 151100Z 1512/1618 24012KT 9999 SCT030", "TAF"},
    };
    for (const Bad& b : bad) {
        SCOPED_TRACE(b.report.substr(0, 80));
        csk_metar_weather w{};
        w.day = 12345; // a sentinel: an error leaves the output unchanged
        const char* message = nullptr;
        EXPECT_EQ(csk_metar_parse(b.report.c_str(), &w, &message), CSK_ERROR_INVALID_ARGUMENT);
        ASSERT_NE(message, nullptr);
        EXPECT_GT(std::strlen(message), 0u);
        EXPECT_LT(std::strlen(message), 256u);
        if (b.names) {
            EXPECT_NE(std::string(message).find(b.names), std::string::npos) << message;
        }
        EXPECT_EQ(w.day, 12345u);
    }
    const char* message = nullptr;
    csk_metar_weather w{};
    EXPECT_EQ(csk_metar_parse(nullptr, &w, &message), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(message).find("NULL"), std::string::npos);
    EXPECT_EQ(csk_metar_parse("EGLL 151250Z 24012KT", nullptr, &message), CSK_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(csk_metar_parse("EGLL 151250Z", nullptr, nullptr), CSK_ERROR_INVALID_ARGUMENT);
    // Exactly at the length limit is fine; a report needs only a station and a time.
    const std::string at_limit = "EGLL 151250Z" + std::string(4096 - 12, ' ');
    ASSERT_EQ(at_limit.size(), 4096u);
    EXPECT_EQ(csk_metar_parse(at_limit.c_str(), &w, &message), CSK_SUCCESS) << message;
    EXPECT_EQ(w.layer_count, 0u);
    EXPECT_EQ(w.flags, 0u);
}

// Only what the sky depends on refuses a report (issue 27): every other malformed or unknown
// group is skipped with a warning naming it, and the sky comes out as the report says.
TEST(Metar, GroupsTheSkyDoesNotDependOnAreSkippedWithAWarning) {
    const std::string long_but_spaces = "EGLL 151250Z" + std::string(4000, ' ') + "ZZZZZ";
    struct Lenient {
        std::string report;
        const char* names;   // in the warnings
        uint32_t layers;     // cloud layers read
        uint32_t clear;      // CSK_METAR_FLAG_SKY_CLEAR expected (0/1)
    };
    const std::vector<Lenient> lenient = {
        {"EGLL 151250Z 24O12KT 9999 SCT025", "24O12KT", 1, 0},
        {"EGLL 151250Z ABCDEKT 9999 SCT025", "ABCDEKT", 1, 0},
        {"EGLL 151250Z 37012KT 9999 SCT025", "37012KT", 1, 0},
        {"EGLL 151250Z 2401KT 9999 SCT025", "2401KT", 1, 0},
        {"EGLL 151250Z 24012GKT 9999 SCT025", "24012GKT", 1, 0},
        {"EGLL 151250Z 240120000KT 9999 SCT025", "240120000KT", 1, 0},
        {"EGLL 151250Z 24012KT 24015KT 9999 SCT025", "24015KT", 1, 0},
        {"EGLL 151250Z 24012KT 400V120 9999 SCT025", "400V120", 1, 0},
        {"EGLL 151250Z 24012KT 9999 9999 SCT025", "9999", 1, 0},
        {"EGLL 151250Z 24012KT 9999XY SCT025", "9999XY", 1, 0},
        {"EGLL 151250Z 24012KT 1/0SM SCT025", "1/0SM", 1, 0},
        {"EGLL 151250Z 24012KT 1 9999 SCT025", "'1'", 1, 0},
        {"EGLL 151250Z 24012KT 100SM SCT025", "100SM", 1, 0},
        {"EGLL 151250Z 24012KT R2/1200 9999 SCT025", "R2/1200", 1, 0},
        {"EGLL 151250Z 24012KT 9999 SCT025 12/8 Q1012", "12/8", 1, 0},
        {"EGLL 151250Z 24012KT 9999 SCT025 12/08 12/08", "temperature", 1, 0},
        {"EGLL 151250Z 24012KT 9999 SCT025 12/08 Q10A2", "Q10A2", 1, 0},
        {"EGLL 151250Z 24012KT 9999 XYZZY SCT025", "XYZZY", 1, 0},
        {"EGLL 151250Z 24012KT 9999 @@@ SCT025", "@@@", 1, 0},
        {"EGLL 151250Z 24012KT 9999 +XX SCT025", "+XX", 1, 0},
        // The forms of issue 27: a unit-less wind, 20KMH-style oddities, ///V///, a lone M.
        {"UUEE 151230Z 24012 20KM BKN020 M05/M08 Q1020", "24012", 1, 0},
        {"EGLL 151250Z 24012KT ///V/// 9999 FEW030 12/08 Q1012", "///V///", 1, 0},
        {"EGLL 151250Z 24012KT 9999 FEW030 M Q1012", "'M'", 1, 0},
        {"KJFK 151251Z 24012KT 10SM FEW025SC BKN250 12/08 A2992", "FEW025SC", 2, 0},
        {"EGLL 151250Z 24012KT CAVOK FEW030 12/08 Q1012", "CAVOK", 1, 0},
        {"EGLL 151250Z 24012KT 9999 FEW030 NCD 12/08 Q1012", "NCD", 1, 0},
        // Found by the corpus and issue 27: contradicting sky words name themselves whichever
        // comes first; a malformed RVR is skipped naming it; ////10 is no cloud group.
        {"EGLL 151250Z 24012KT 9999 FEW030 CAVOK 12/08 Q1012", "CAVOK after cloud groups", 1, 0},
        {"EGLL 151250Z 24012KT 9999 NCD FEW030 12/08 Q1012", "'FEW030' after NCD", 1, 0},
        {"EGLL 151250Z 24012KT 9999 SKC FEW030 12/08 Q1012", "'FEW030' after SKC", 1, 0},
        {"EGLL 151250Z 24012KT CAVOK BKN030 12/08 Q1012", "'BKN030' after CAVOK", 1, 0},
        {"EGLL 151250Z 24012KT R27L/ABCD 9999 SCT025", "R27L/ABCD", 1, 0},
        {"EGLL 151250Z 24012KT R27/1200X 9999 SCT025", "R27/1200X", 1, 0},
        {"EGLL 151250Z 24012KT R27/12 9999 SCT025", "R27/12", 1, 0},
        {"EGLL 151250Z 24012KT R27/CCCC 9999 SCT025", "R27/CCCC", 1, 0},
        {"EGLL 151250Z 24012KT R27/1200V 9999 SCT025", "R27/1200V", 1, 0},
        {"EGLL 151250Z 24012KT R27LL/1200 9999 SCT025", "R27LL/1200", 1, 0},
        {"KJFK 121151Z 24016G28KT 10SM ////10 Q1012", "////10", 0, 0},
        {long_but_spaces, "ZZZZZ", 0, 0},
    };
    for (const Lenient& l : lenient) {
        SCOPED_TRACE(l.report.substr(0, 80));
        csk_metar_weather w{};
        const char* message = nullptr;
        ASSERT_EQ(csk_metar_parse(l.report.c_str(), &w, &message), CSK_SUCCESS) << (message ? message : "");
        ASSERT_NE(message, nullptr);
        EXPECT_NE(std::string(message).find(l.names), std::string::npos) << message;
        EXPECT_TRUE(w.flags & CSK_METAR_FLAG_WARNINGS);
        EXPECT_EQ(w.layer_count, l.layers);
        EXPECT_EQ((w.flags & CSK_METAR_FLAG_SKY_CLEAR) != 0, l.clear != 0);
    }
    // What is read around a skipped group is kept: the wind, the visibility in km, the layer.
    csk_metar_weather w{};
    const char* message = nullptr;
    ASSERT_EQ(csk_metar_parse("UUEE 151230Z 24006MPS 20KM XYZZY BKN020 M05/M08 Q1020", &w, &message), CSK_SUCCESS);
    EXPECT_NEAR(w.wind_speed_mps, 6.0f, 1e-4);
    EXPECT_NEAR(w.visibility_m, 20000.0f, 0.01);
    ASSERT_EQ(w.layer_count, 1u);
    EXPECT_EQ(w.layers[0].cover, CSK_METAR_COVER_BKN);
    EXPECT_EQ(w.temperature_c, -5.0f);
    EXPECT_NE(std::string(message).find("XYZZY"), std::string::npos);
    // Automatic stations' convection with an unknown amount is drawn, as the least amount.
    ASSERT_EQ(csk_metar_parse("EGXX 151250Z AUTO 24012KT 9999 //////CB 12/08 Q1012", &w, &message), CSK_SUCCESS);
    ASSERT_EQ(w.layer_count, 1u);
    EXPECT_EQ(w.layers[0].cover, CSK_METAR_COVER_FEW);
    EXPECT_EQ(w.layers[0].convection, CSK_METAR_CONVECTION_CB);
    EXPECT_EQ(w.cloud_type, 1.0f) << "a CB makes the layer cumulus";
    EXPECT_STREQ(message, "");
    // ///TCU and ///CB (French automatic stations: convection, amount and base not observed)
    // are FEW layers like //////CB.
    ASSERT_EQ(csk_metar_parse("LFBA 020100Z AUTO 26009KT 9999 ///TCU 17/14 Q1013", &w, &message), CSK_SUCCESS);
    ASSERT_EQ(w.layer_count, 1u);
    EXPECT_EQ(w.layers[0].cover, CSK_METAR_COVER_FEW);
    EXPECT_EQ(w.layers[0].base_m, -1.0f);
    EXPECT_EQ(w.layers[0].convection, CSK_METAR_CONVECTION_TCU);
    EXPECT_STREQ(message, "");
    // The forms of runway visual range (and the runway state groups found before the pressure)
    // pass without warnings.
    ASSERT_EQ(csk_metar_parse("EGLL 151250Z 24012KT 0600 R27L/1200V1800FT/U R33///// R24/P1500N R09R/M0050 "
                              "R16/CLRD70 R14R/590335 R01L/29//95 R27////N FG VV002 12/12 Q1012",
                              &w, &message),
              CSK_SUCCESS);
    EXPECT_STREQ(message, "");
    // A clean report has no warnings.
    ASSERT_EQ(csk_metar_parse("EGLL 151250Z 24012KT 9999 FEW012 SCT025 BKN040 12/08 Q1012", &w, &message),
              CSK_SUCCESS);
    EXPECT_STREQ(message, "");
    EXPECT_FALSE(w.flags & CSK_METAR_FLAG_WARNINGS);
}

// A CB or TCU whose base was not observed (FEW///TCU, //////CB: automatic stations) towers
// from the rendered layer's bottom as deep as one with a base (issue 27: BKN009 FEW///TCU was a
// 645 m cumulus layer, the BKN's 500 m spread over the cumulus profile).
TEST(Metar, ConvectionWithAnUnknownBaseKeepsItsDepth) {
    struct Deep {
        const char* report;
        float bottom_m, cloud_depth_m;
    };
    const Deep deep[] = {
        {"EDDK 240850Z AUTO 24008KT 9000 SHRA BKN009 FEW///TCU 18/17 Q1008", 9 * kFt100, 3000.0f},
        {"EGGD 061920Z AUTO 14007KT 9999 SCT035/// //////CB 07/06 Q0997", 35 * kFt100, 7000.0f},
        {"EGXX 061920Z AUTO 14007KT 9999 FEW010 SCT///TCU BKN200 07/06 Q0997", 10 * kFt100, 200 * kFt100 + 500.0f - 10 * kFt100},
        {"EGXX 061920Z AUTO 14007KT 9999 FEW010 BKN///CB 07/06 Q0997", 10 * kFt100, 7000.0f},
    };
    for (const Deep& d : deep) {
        SCOPED_TRACE(d.report);
        csk_metar_weather w{};
        const char* message = nullptr;
        ASSERT_EQ(csk_metar_parse(d.report, &w, &message), CSK_SUCCESS) << message;
        ASSERT_TRUE(w.flags & CSK_METAR_FLAG_LAYER_ALTITUDES);
        EXPECT_EQ(w.cloud_type, 1.0f);
        EXPECT_NEAR(w.layer_bottom_m, d.bottom_m, 0.01f);
        // The cumulus profile fills 0.775 of the layer: the top holds the convective depth.
        EXPECT_NEAR(w.layer_top_m - w.layer_bottom_m, d.cloud_depth_m / 0.775f, 1.0f);
    }
    // Alone (no base known) the altitudes stay the host's, and the coverage is a TCU's or CB's
    // at its usual depth: as for the same layer with a base.
    auto coverage = [](const char* report) {
        csk_metar_weather w{};
        EXPECT_EQ(csk_metar_parse(report, &w, nullptr), CSK_SUCCESS) << report;
        EXPECT_EQ(w.cloud_type, 1.0f) << report;
        return w;
    };
    const csk_metar_weather tcu = coverage("EGXX 061920Z AUTO 14007KT 9999 FEW///TCU 07/06 Q0997");
    const csk_metar_weather cb = coverage("EGXX 061920Z AUTO 14007KT 9999 //////CB 07/06 Q0997");
    EXPECT_FALSE(tcu.flags & CSK_METAR_FLAG_LAYER_ALTITUDES);
    EXPECT_FALSE(cb.flags & CSK_METAR_FLAG_LAYER_ALTITUDES);
    EXPECT_NEAR(tcu.coverage, coverage("EGXX 061920Z AUTO 14007KT 9999 FEW030TCU 07/06 Q0997").coverage, 1e-5f);
    EXPECT_NEAR(cb.coverage, coverage("EGXX 061920Z AUTO 14007KT 9999 FEW030CB 07/06 Q0997").coverage, 1e-5f);
}

TEST(Metar, ApplyRefusesBadArgumentsAndWritesNothing) {
    const csk_metar_weather good = parse_ok("EGLL 151250Z 24012KT 9999 FEW012 SCT025 BKN040 12/08 Q1012");
    std::vector<uint8_t> map(16 * 16 * 4, 0xAB);
    const csk_settings before = high();
    struct Bad {
        const char* what;
        csk_result expected;
        csk_metar_weather weather;
        bool null_weather;
        csk_settings settings;
        uint32_t map_size;
        size_t bytes;
    };
    // One bad call: the good arguments with one change.
    auto make = [&](const char* what, csk_result expected, auto change) {
        Bad b{what, expected, good, false, before, 16, map.size()};
        change(b);
        return b;
    };
    const csk_result invalid = CSK_ERROR_INVALID_ARGUMENT, range = CSK_ERROR_OUT_OF_RANGE,
                     size = CSK_ERROR_SIZE_MISMATCH;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    static const csk_chain_header chained{CSK_STRUCTURE_TYPE_SETTINGS, nullptr};
    const std::vector<Bad> bad = {
        make("NULL weather", invalid, [](Bad& b) { b.null_weather = true; }),
        make("type", invalid, [](Bad& b) { b.weather.type = CSK_STRUCTURE_TYPE_SETTINGS; }),
        make("raw type", invalid,
             [](Bad& b) {
                 const uint32_t raw = 0xFFFFFFFFu;
                 std::memcpy(&b.weather.type, &raw, sizeof raw);
             }),
        make("next", invalid, [](Bad& b) { b.weather.next = &chained; }),
        make("settings type", invalid, [](Bad& b) { b.settings.type = CSK_STRUCTURE_TYPE_FRAME; }),
        make("settings next", invalid, [](Bad& b) { b.settings.next = &chained; }),
        make("layer_count", range, [](Bad& b) { b.weather.layer_count = 9; }),
        make("coverage NaN", range, [&](Bad& b) { b.weather.coverage = nan; }),
        make("coverage > 1", range, [](Bad& b) { b.weather.coverage = 1.5f; }),
        make("coverage < 0", range, [](Bad& b) { b.weather.coverage = -0.1f; }),
        make("cloud_type inf", range, [&](Bad& b) { b.weather.cloud_type = inf; }),
        make("cloud_type < 0", range, [](Bad& b) { b.weather.cloud_type = -0.5f; }),
        make("bottom NaN", range, [&](Bad& b) { b.weather.layer_bottom_m = nan; }),
        make("bottom < 0", range, [](Bad& b) { b.weather.layer_bottom_m = -1.0f; }),
        make("top too low", range, [](Bad& b) { b.weather.layer_top_m = b.weather.layer_bottom_m + 0.5f; }),
        make("top too high", range, [](Bad& b) { b.weather.layer_top_m = 2e5f; }),
        make("wind NaN", range, [&](Bad& b) { b.weather.wind_speed_mps = nan; }),
        make("wind > 1000", range, [](Bad& b) { b.weather.wind_speed_mps = 1001.0f; }),
        make("wind from", range, [](Bad& b) { b.weather.wind_from_deg = 400.0f; }),
        make("map 0", size, [](Bad& b) { b.map_size = 0; }),
        make("map 4097", size, [](Bad& b) { b.map_size = 4097; }),
        make("small buffer", size, [&](Bad& b) { b.bytes = map.size() - 1; }),
        make("no buffer bytes", size, [](Bad& b) { b.bytes = 0; }),
    };
    for (const Bad& b : bad) {
        SCOPED_TRACE(b.what);
        csk_settings s = b.settings;
        std::fill(map.begin(), map.end(), uint8_t(0xAB));
        const char* message = nullptr;
        EXPECT_EQ(csk_metar_apply(b.null_weather ? nullptr : &b.weather, 1, &s, map.data(), b.bytes, b.map_size,
                                  &message),
                  b.expected);
        ASSERT_NE(message, nullptr);
        EXPECT_GT(std::strlen(message), 0u);
        EXPECT_EQ(std::memcmp(&s, &b.settings, sizeof s), 0) << "settings written on error";
        EXPECT_TRUE(std::all_of(map.begin(), map.end(), [](uint8_t v) { return v == 0xAB; }))
            << "map written on error";
    }
    // Fields that are not read are not checked: altitudes without their flag, the wind
    // without its flag.
    csk_metar_weather w = good;
    w.flags &= ~(CSK_METAR_FLAG_LAYER_ALTITUDES | CSK_METAR_FLAG_WIND);
    w.layer_bottom_m = nan;
    w.wind_speed_mps = nan;
    csk_settings s = before;
    EXPECT_EQ(csk_metar_apply(&w, 0, &s, nullptr, 0, 0, nullptr), CSK_SUCCESS);
    EXPECT_EQ(s.layer_bottom_m, before.layer_bottom_m);
    EXPECT_EQ(s.wind_speed_mps, before.wind_speed_mps);
    // No settings, no map, or neither: fine. A NULL map ignores its size.
    EXPECT_EQ(csk_metar_apply(&good, 0, nullptr, map.data(), map.size(), 16, nullptr), CSK_SUCCESS);
    EXPECT_EQ(csk_metar_apply(&good, 0, &s, nullptr, 123, 99999, nullptr), CSK_SUCCESS);
    EXPECT_EQ(csk_metar_apply(&good, 0, nullptr, nullptr, 0, 0, nullptr), CSK_SUCCESS);
    // A zeroed struct (a host's own, no cloud) is valid: clear sky.
    const csk_metar_weather zeroed{};
    s = before;
    EXPECT_EQ(csk_metar_apply(&zeroed, 0, &s, map.data(), map.size(), 16, nullptr), CSK_SUCCESS);
    EXPECT_EQ(s.coverage, 0.0f);
    for (size_t i = 0; i < map.size(); i += 4) {
        ASSERT_EQ(map[i], 0);
        ASSERT_EQ(map[i + 3], 255);
    }
}

TEST(Metar, WeatherMapKeepsTheCoverageOnAverageAndTiles) {
    for (const char* report : {"EGLL 151250Z 24012KT 9999 SCT025 12/08 Q1012",
                               "RJTT 151300Z 34010KT 9999 FEW020 SCT030TCU BKN100 18/10 Q1020",
                               "UUEE 151300Z 27005MPS 9999 BKN020 OVC050 M05/M08 Q1025",
                               "LFPG 151300Z 18005KT CAVOK"}) {
        SCOPED_TRACE(report);
        const csk_metar_weather w = parse_ok(report);
        for (uint32_t size : {1u, 3u, 64u, 256u}) {
            std::vector<uint8_t> map(size * size * 4);
            ASSERT_EQ(csk_metar_apply(&w, 11, nullptr, map.data(), map.size(), size, nullptr), CSK_SUCCESS);
            double sum = 0.0;
            int lo = 255, hi = 0;
            for (size_t i = 0; i < map.size(); i += 4) {
                sum += map[i];
                lo = std::min(lo, int(map[i]));
                hi = std::max(hi, int(map[i]));
                ASSERT_EQ(map[i + 1], 0);
                ASSERT_EQ(map[i + 2], uint8_t(w.cloud_type * 255.0f + 0.5f));
                ASSERT_EQ(map[i + 3], 255);
            }
            const double amplitude = std::min({0.02, double(w.coverage), 1.0 - double(w.coverage)});
            EXPECT_GE(lo, std::floor((w.coverage - amplitude) * 255.0) - 1) << size;
            EXPECT_LE(hi, std::ceil((w.coverage + amplitude) * 255.0) + 1) << size;
            if (size >= 64) {
                EXPECT_NEAR(sum / (size * size) / 255.0, w.coverage, 0.5 / 255.0 + 1e-3) << size;
                // Tileable: the first and last column (and row) differ by one texel's change.
                int worst = 0;
                for (uint32_t k = 0; k < size; ++k) {
                    worst = std::max(worst, std::abs(int(map[(k * size) * 4]) - int(map[(k * size + size - 1) * 4])));
                    worst = std::max(worst, std::abs(int(map[k * 4]) - int(map[((size - 1) * size + k) * 4])));
                }
                EXPECT_LE(worst, 2) << size;
            }
        }
    }
    // The seed chooses the variation; the same seed gives the same map.
    const csk_metar_weather w = parse_ok("EGLL 151250Z 24012KT 9999 SCT025");
    std::vector<uint8_t> a(64 * 64 * 4), b(a.size()), c(a.size());
    ASSERT_EQ(csk_metar_apply(&w, 1, nullptr, a.data(), a.size(), 64, nullptr), CSK_SUCCESS);
    ASSERT_EQ(csk_metar_apply(&w, 1, nullptr, b.data(), b.size(), 64, nullptr), CSK_SUCCESS);
    ASSERT_EQ(csk_metar_apply(&w, 2, nullptr, c.data(), c.size(), 64, nullptr), CSK_SUCCESS);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
}

TEST(Metar, ApplyFillsA1024MapFast) {
    const csk_metar_weather w = parse_ok("EGLL 151250Z 24012KT 9999 FEW012 SCT025 BKN040 12/08 Q1012");
    std::vector<uint8_t> map(1024 * 1024 * 4);
    double best_ms = 1e9;
    for (int run = 0; run < 5; ++run) {
        const auto t0 = std::chrono::steady_clock::now();
        ASSERT_EQ(csk_metar_apply(&w, uint32_t(run), nullptr, map.data(), map.size(), 1024, nullptr), CSK_SUCCESS);
        const auto t1 = std::chrono::steady_clock::now();
        best_ms = std::min(best_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    RecordProperty("fill_1024_ms", std::to_string(best_ms));
    std::printf("[ timing ] 1024x1024 weather map: %.2f ms (best of 5)\n", best_ms);
    EXPECT_LT(best_ms, 50.0);
}

// ---- calibration: the coverage table against the cloud model ----------------------------
//
// For one vertical column (x, z in base-noise tiles) of a layer: the least weather-map
// coverage c at which the column holds cloud, i.e. the detailed density (base noise, the
// type's height gradient, the detail noise's erosion) is above zero at some height:
// c > min over h of (1 + erosion threshold - shape * gradient).
double least_coverage(double x, double z, double bottom_m, double depth_m, double type, const csk_settings& s,
                      uint32_t seed, int levels) {
    const double base_tile = double(s.world_period_m) / s.base_noise_tiles;
    const double detail_tile = double(s.world_period_m) / s.detail_noise_tiles;
    double least = 2.0;
    for (int k = 0; k < levels; ++k) {
        const double h = (k + 0.5) / levels;
        const double gradient = m::csk_height_gradient(h, type);
        if (1.0 - gradient >= least) continue; // shape <= 1: cannot go lower here
        const double altitude = bottom_m + h * depth_m;
        const double y = altitude / base_tile;
        const m::vec4 base = m::csk_base_noise_texel(m::vec3(x, y - std::floor(y), z), seed);
        // csk_base_density's shape before the coverage cut.
        const double fbm = base.y * 0.625 + base.z * 0.25 + base.w * 0.125;
        const double shape = (base.x - (fbm - 1.0)) / (2.0 - fbm) * gradient;
        if (1.0 - shape >= least) continue;
        const double dx = x * base_tile / detail_tile, dy = altitude / detail_tile, dz = z * base_tile / detail_tile;
        const m::vec4 detail = m::csk_detail_noise_texel(
            m::vec3(dx - std::floor(dx), dy - std::floor(dy), dz - std::floor(dz)), seed);
        // csk_detailed_density's threshold: (base - threshold) / (1 - threshold) > 0.
        const double dfbm = detail.x * 0.625 + detail.y * 0.25 + detail.z * 0.125;
        const double modifier = dfbm + ((1.0 - dfbm) - dfbm) * std::clamp(h * 10.0, 0.0, 1.0);
        const double threshold = std::min(modifier * s.erosion, 0.999);
        least = std::min(least, 1.0 + threshold - shape);
    }
    return least;
}

TEST(Metar, CoverageTableMatchesTheCloudModel) {
    // The model's covered fraction, recomputed with the CPU model over 4 x 14 x 14 columns
    // for the layer each report maps to (seed s with the layer raised by 1024 s m, so that
    // the samples spread over the noise's height as the table's do): the coverage value
    // that covers sky_cover of the columns (its quantile) must be the table's within 0.03
    // (single seeds scatter about 0.02; a change of the noise or density formulas moves it
    // further).
    const csk_settings s = high();
    ASSERT_NEAR(s.erosion, 0.35f, 1e-6) << "the table is calibrated for the presets' erosion";
    const char* reports[] = {
        "ZZZZ 011200Z 00000KT FEW030",           // stratus, 1.5 octas
        "ZZZZ 011200Z 00000KT SCT030",           // stratus, 3.5
        "ZZZZ 011200Z 00000KT BKN030",           // stratus, 6
        "ZZZZ 011200Z 00000KT FEW030 FEW060",    // stratocumulus, 1.5
        "ZZZZ 011200Z 00000KT SCT030 SCT060",    // stratocumulus, 3.5
        "ZZZZ 011200Z 00000KT SCT030 BKN050",    // stratocumulus, 6
        "ZZZZ 011200Z 00000KT FEW030TCU",        // cumulus, 1.5
        "ZZZZ 011200Z 00000KT SCT030TCU",        // cumulus, 3.5
        "ZZZZ 011200Z 00000KT BKN030TCU",        // cumulus, 6
        "ZZZZ 011200Z 00000KT FEW030CB",         // cumulus (CB, 9032 m deep), 1.5
        "ZZZZ 011200Z 00000KT SCT030CB",         // 3.5
        "ZZZZ 011200Z 00000KT BKN030CB",         // 6
        "ZZZZ 011200Z 00000KT OVC030",           // 8 octas: every column
    };
    const int n = 14, levels = 128;
    for (const char* report : reports) {
        const csk_metar_weather w = parse_ok(report);
        ASSERT_TRUE(w.flags & CSK_METAR_FLAG_LAYER_ALTITUDES);
        std::vector<double> least;
        for (uint32_t seed = 0; seed < 4; ++seed)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i)
                    least.push_back(least_coverage((i + 0.5) / n, (j + 0.5) / n, w.layer_bottom_m + 1024.0 * seed,
                                                   double(w.layer_top_m) - w.layer_bottom_m, w.cloud_type, s, seed,
                                                   levels));
        std::sort(least.begin(), least.end());
        const double covered =
            double(std::lower_bound(least.begin(), least.end(), double(w.coverage)) - least.begin()) / least.size();
        if (w.sky_cover >= 1.0f) {
            EXPECT_EQ(covered, 1.0) << report << ": overcast covers every column";
            continue;
        }
        const double position = w.sky_cover * (least.size() - 1);
        const size_t index = size_t(position);
        const double quantile = least[index] + (least[index + 1] - least[index]) * (position - index);
        std::printf("[ calibration ] %-40s type %.1f depth %5.0f m: sky %.4f table c %.4f model c %.4f "
                    "(covered at table c %.3f)\n",
                    report, double(w.cloud_type), double(w.layer_top_m - w.layer_bottom_m), double(w.sky_cover),
                    double(w.coverage), quantile, covered);
        EXPECT_NEAR(w.coverage, quantile, 0.03) << report;
        EXPECT_NEAR(covered, w.sky_cover, 0.15) << report;
    }
}

} // namespace
