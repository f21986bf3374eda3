/*
 * cloudsky: METAR reports to cloud settings and a weather map.
 *
 * A CPU-only helper for hosts that feed live weather (flight simulators): parse one METAR
 * or SPECI report (WMO/ICAO Annex 3 format, with the US variants of FMH-1), then turn it
 * into cloudsky's settings and an RGBA8 weather map. No Vulkan and no context is involved.
 * docs/weather-metar.md describes the mapping and its calibration in full.
 *
 *   csk_metar_weather weather;
 *   const char* message;
 *   if (csk_metar_parse("EGLL 151250Z 24012KT 9999 FEW012 SCT025 BKN040 12/08 Q1012",
 *                       &weather, &message) == CSK_SUCCESS)
 *       csk_metar_apply(&weather, 0, &settings, texels, sizeof texels, 512, &message);
 *
 * Threads: both functions are thread-safe; they hold no state but the message of the
 * calling thread (see `message`). They need no context and never log; they never allocate
 * memory and never throw.
 *
 * Units: metres, metres per second, degrees, degrees Celsius, hectopascals. Heights in a
 * report are above the station (aerodrome elevation); settings altitudes are above the
 * planet surface. A host whose ground lies at sea level adds the station elevation to
 * layer_bottom_m and layer_top_m after csk_metar_apply.
 */
#ifndef CLOUDSKY_METAR_H
#define CLOUDSKY_METAR_H

#include "cloudsky.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sky cover of one cloud group (the amount in eighths of the sky, "octas"). */
typedef enum csk_metar_cover {
    CSK_METAR_COVER_NONE = 0, /* not a layer (the unused entries of `layers`) */
    CSK_METAR_COVER_FEW = 1,  /* FEW: 1-2 octas */
    CSK_METAR_COVER_SCT = 2,  /* SCT, scattered: 3-4 octas */
    CSK_METAR_COVER_BKN = 3,  /* BKN, broken: 5-7 octas */
    CSK_METAR_COVER_OVC = 4,  /* OVC, overcast: 8 octas */
    /* VVnnn: the sky is obscured (fog, snow); base_m is the vertical visibility. */
    CSK_METAR_COVER_VV = 5,
    CSK_METAR_COVER_MAX_ENUM = 0x7FFFFFFF
} csk_metar_cover;

/* The convective cloud named after a cloud group's base. */
typedef enum csk_metar_convection {
    CSK_METAR_CONVECTION_NONE = 0, /* none named, or "///" (not observed by an AUTO station) */
    CSK_METAR_CONVECTION_TCU = 1,  /* TCU: towering cumulus */
    CSK_METAR_CONVECTION_CB = 2,   /* CB: cumulonimbus */
    CSK_METAR_CONVECTION_MAX_ENUM = 0x7FFFFFFF
} csk_metar_convection;

/* One cloud group: FEW/SCT/BKN/OVC nnn [CB|TCU|///], or VVnnn. */
typedef struct csk_metar_layer {
    csk_metar_cover cover;
    /* Cloud base (for VV: the vertical visibility) above the station, m: the report's
     * hundreds of feet times 30.48, 0..30449.52; -1 when the base is reported as "///"
     * (unknown). */
    float base_m;
    csk_metar_convection convection;
} csk_metar_layer;

#define CSK_METAR_MAX_LAYERS 8

/* csk_metar_weather.flags: what the report said, and which fields hold values. A field
 * whose flag is not set holds 0. Other bits are 0. */
#define CSK_METAR_FLAG_SPECI 0x0001u         /* a SPECI (special) report, not a METAR */
#define CSK_METAR_FLAG_AUTO 0x0002u          /* AUTO: a fully automated observation */
#define CSK_METAR_FLAG_CORRECTED 0x0004u     /* COR or CCx: a correction */
#define CSK_METAR_FLAG_WIND 0x0008u          /* wind_speed_mps, wind_gust_mps (and wind_from_deg) */
#define CSK_METAR_FLAG_WIND_VARIABLE 0x0010u /* VRB or ///ff: no mean direction (from_deg 0) */
#define CSK_METAR_FLAG_WIND_SECTOR 0x0020u   /* dddVddd: wind_sector_from_deg, _to_deg */
#define CSK_METAR_FLAG_VISIBILITY 0x0040u    /* visibility_m */
#define CSK_METAR_FLAG_CAVOK 0x0080u         /* CAVOK: visibility 10 km or more, no cloud below
                                              * 5000 ft, no CB or TCU, no significant weather */
#define CSK_METAR_FLAG_SKY_CLEAR 0x0100u     /* CAVOK, SKC, CLR, NSC or NCD: no cloud reported */
#define CSK_METAR_FLAG_TEMPERATURE 0x0200u   /* temperature_c */
#define CSK_METAR_FLAG_DEWPOINT 0x0400u      /* dewpoint_c */
#define CSK_METAR_FLAG_PRESSURE 0x0800u      /* pressure_hpa */
#define CSK_METAR_FLAG_LAYER_ALTITUDES 0x1000u /* the mapping set layer_bottom_m, layer_top_m */
/* 0.4.1: the report was accepted with warnings (groups skipped, a cloud group taken in part,
 * a contradiction resolved), listed in csk_metar_parse's `message`. */
#define CSK_METAR_FLAG_WARNINGS 0x2000u

/*
 * A parsed report and its mapping to cloudsky. csk_metar_parse fills every field; a host
 * may change what csk_metar_apply reads (flags, the wind, coverage, cloud_type,
 * layer_bottom_m, layer_top_m) before calling it, or build the struct itself (zeroed,
 * then filled).
 */
typedef struct csk_metar_weather {
    csk_structure_type type; /* 0 (no structure type tag is defined for this struct) */
    const void* next;        /* NULL */
    uint32_t flags;          /* CSK_METAR_FLAG_* bits */
    char station[8];         /* ICAO location indicator ("EGLL"): 4 characters, NUL-terminated */
    uint32_t day;            /* day of the month of the observation, 1..31 (UTC) */
    uint32_t hour;           /* 0..23 (UTC) */
    uint32_t minute;         /* 0..59 */

    /* --- wind (CSK_METAR_FLAG_WIND; calm is 00000KT: speed 0) ---------------------------
     * Speeds in m/s from the report's unit: KT x 0.514444, MPS as is, KMH / 3.6; a "P"
     * (more than) speed is stored as the number given. A missing wind (/////KT) sets no
     * flag; a speed without an observed direction (///15KT) counts as VRB. */
    float wind_from_deg;  /* direction the wind blows FROM, degrees clockwise from true north,
                           * 0..360 as reported; 0 for VRB and for calm */
    float wind_speed_mps; /* mean speed, 0..999 m/s */
    float wind_gust_mps;  /* gust speed (Gff), 0..999 m/s; 0 when no gust is reported */
    float wind_sector_from_deg, wind_sector_to_deg; /* dddVddd: the direction varies between,
                                                     * clockwise, 0..360 (FLAG_WIND_SECTOR) */

    /* --- visibility and weather ----------------------------------------------------------- */
    /* Prevailing visibility, 0..160000 m (FLAG_VISIBILITY): four digits in metres (9999,
     * "10 km or more", and CAVOK are stored as 10000), or statute miles x 1609.344 (10SM,
     * 1/2SM, 1 1/2SM; M1/4SM "less than" and P6SM "more than" as the number given). */
    float visibility_m;
    /* Strongest precipitation (DZ RA SN SG IC PL GR GS UP) at the station, from the present
     * weather groups: 0 none, 1 light (-), 2 moderate, 3 heavy (+). In the vicinity (VC)
     * does not count. */
    uint32_t precipitation;
    /* Thunderstorm (TS): 0 none, 1 in the vicinity (VCTS), 2 at the station. */
    uint32_t thunderstorm;

    /* --- clouds --------------------------------------------------------------------------- */
    uint32_t layer_count;                     /* 0..CSK_METAR_MAX_LAYERS */
    csk_metar_layer layers[CSK_METAR_MAX_LAYERS]; /* in the report's order (normally by base);
                                                   * entries past layer_count are zero */

    /* --- temperature and pressure --------------------------------------------------------- */
    float temperature_c; /* air temperature, -99..99 C (FLAG_TEMPERATURE; M02 is -2) */
    float dewpoint_c;    /* dew point, -99..99 C (FLAG_DEWPOINT) */
    float pressure_hpa;  /* QNH: Qnnnn in hPa, or Annnn in hundredths of inHg x 33.8639,
                          * 0..9999 hPa (FLAG_PRESSURE) */

    /* --- the mapping to cloudsky (docs/weather-metar.md) ----------------------------------
     * Filled by csk_metar_parse from the fields above; read by csk_metar_apply. */
    /* Fraction of the sky covered, 0..1: the octas of the layer with the most cover, over 8
     * (FEW 1.5, SCT 3.5, BKN 6, OVC and VV 8). Reported amounts follow the summation
     * principle (a layer's amount includes the layers below it), so the largest is the
     * total. 0 without cloud groups. */
    float sky_cover;
    /* The weather-map coverage value (texel R) that makes the cloud model cover `sky_cover`
     * of the sky, 0..1: a table calibrated against the model (the fraction of vertical
     * columns through the layer that hold cloud, with the presets' world and erosion 0.35),
     * interpolated by octas, cloud type and, for cumulus, the layer's depth. 0 for no
     * cloud; 1 for 8 octas. */
    float coverage;
    /* Cloud type, 0..1 (texel B): 1 (cumulus) when a layer is CB or TCU; otherwise from the
     * depth of the reported cloud, from the layer bottom (below) to the highest top of a
     * layer (its base plus 500 m; CB 7000 m, TCU 3000 m; VV: the vertical visibility, 0 for
     * VV///, plus 300 m above the ground): up to 700 m 0 (stratus), up to 1700 m 0.5
     * (stratocumulus), deeper 1 (cumulus). 0.5 when no layer has a known base, 0 without
     * layers. */
    float cloud_type;
    /* The cloud layer, 0..1e5 m above the station, top at least 1 m above the bottom
     * (FLAG_LAYER_ALTITUDES: a layer has a known base, or is VV; else both 0). Bottom: the
     * lowest base of a significant layer (SCT or more, CB or TCU; VV: 0, the ground), else
     * the lowest base. Top: the bottom plus the depth of the reported cloud (above) divided
     * by the fraction of the layer that the type's height profile fills (stratus 0.17,
     * stratocumulus 0.425, cumulus 0.775), so that the rendered cloud spans that depth. */
    float layer_bottom_m, layer_top_m;
} csk_metar_weather;

/*
 * Parses one report: "[METAR|SPECI] [COR] CCCC ddhhmmZ [NIL] [AUTO|COR] wind [dddVddd]
 * visibility|CAVOK [RVR...] [weather...] [clouds...] [TT/DD] [Qnnnn|Annnn] ...", in upper
 * or lower case, groups separated by spaces, tabs or line breaks, optionally ended by '='
 * (what follows it is not interpreted; like the rest, it must be printable ASCII). A first
 * line "yyyy/mm/dd hh:mm" (NOAA's files) is skipped. Groups are recognised by their form;
 * the groups after the pressure group (recent weather, wind shear, runway state), and
 * everything from a trend or remarks keyword on (NOSIG, BECMG, TEMPO, INTER, PROB30,
 * PROB40, RMK), are not interpreted. Runway visual range groups (Rnn/...) are checked and
 * skipped; "/" groups (not observed) are skipped; cloud groups with an unknown amount
 * (//////, ///nnn) are skipped, unless they name a CB or TCU (//////CB, ///030TCU: an
 * automatic station saw convection), which counts as FEW. nnKM is a visibility in km.
 *
 * What may refuse a report (0.4.1): only what the sky depends on. A malformed cloud or
 * vertical-visibility group (amount or base not readable), more than CSK_METAR_MAX_LAYERS of
 * them, a broken header (station, time) or a NIL report or a TAF refuse it. Every other group
 * that is malformed or not recognised (a wind without its unit, 20KMH..., a second
 * visibility or temperature, a lone M, an unknown weather code, a bad RVR) is skipped with a
 * warning naming it; a cloud group with an unknown suffix after its base (FEW025SC) keeps
 * its layer with a warning; CAVOK, SKC, CLR, NSC or NCD alongside cloud groups keep the cloud
 * groups with a warning. A report with warnings sets CSK_METAR_FLAG_WARNINGS.
 *
 * On success *out_weather holds the report and its mapping; on error it is unchanged.
 * `message`, when not NULL, receives on success "" or the warnings ("skipped wind group
 * '24015': ...; ..."), on error which group is wrong and why; the string stays valid until
 * the next csk_metar_parse on this thread.
 *
 * CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: `report` or `out_weather` is NULL, or the
 * report cannot be read: empty, longer than 4096 characters, a character outside printable
 * ASCII (tab, CR and LF allowed), no station or time group, a day, hour or minute out of
 * range, a NIL report, a TAF, a malformed cloud group, more than CSK_METAR_MAX_LAYERS cloud
 * groups.
 */
CSK_API csk_result csk_metar_parse(const char* report, csk_metar_weather* out_weather,
                                   const char** message);

/*
 * Applies a report to cloudsky's settings and, optionally, a weather map.
 *
 * `inout_settings` (NULL: no settings are written): only these fields change:
 *   coverage           1 when weather->coverage > 0 (the map carries the coverage as is),
 *                      else 0 (no cloud, whatever weather map is used);
 *   layer_bottom_m, layer_top_m   weather's, when CSK_METAR_FLAG_LAYER_ALTITUDES is set;
 *   layer2_* .. layer4_* (0.5)    0, unless CSK_METAR_FLAG_LAYER_ALTITUDES is set and two
 *                      or more cloud groups of known base (or VV) make two or more decks: then each deck is a layer, lowest first, in
 *                      the first layer (layer_bottom_m, layer_top_m, and `coverage` as its
 *                      multiplier: its own amount's coverage value over weather->coverage)
 *                      and layer2..layer4 (bottom, top, coverage multiplier, type). A deck:
 *                      FEW/SCT cumulus 1000 m deep, BKN stratocumulus 800 m, OVC stratus
 *                      500 m, CB/TCU cumulus 7000/3000 m, VV stratus from the ground, its
 *                      layer reaching that depth over the type's profile; its top stops at
 *                      the next deck's base, except a CB's or TCU's, which takes in the decks
 *                      whose bases it reaches; groups of one base are one deck; a fifth deck
 *                      and beyond fold into the fourth (docs/weather-metar.md);
 *   wind_speed_mps     weather's, when CSK_METAR_FLAG_WIND is set;
 *   wind_direction_deg the direction the wind blows toward, (wind_from_deg + 180) mod 360,
 *                      0..360, when CSK_METAR_FLAG_WIND is set, the wind is not VRB and its
 *                      speed is not 0 (calm and VRB leave the direction as it was).
 * Settings altitudes are above the planet surface (see the top of this header).
 *
 * `texels` (NULL: no map is written; then texel_bytes and map_size are ignored): a
 * map_size x map_size RGBA8 weather map, tileable, texel (x, y) starting at byte
 * 4 * (y * map_size + x): the layout csk_update_weather takes (format
 * CSK_WEATHER_FORMAT_RGBA8_UNORM, tightly packed; y grows with world z) with the channels
 * of the library's own map (R coverage, G 0, B cloud type, A 255). R is weather->coverage
 * plus a gentle low-frequency variation that keeps its mean: a smooth tileable value noise
 * of 4 x 4 cells across the map, chosen by `seed`, of amplitude min(0.02, coverage,
 * 1 - coverage) (so 0 and 1 stay uniform); B is cloud_type (with decks: the first deck's
 * type). Values are rounded to the
 * nearest of 255 steps. A 1024 x 1024 map takes a few milliseconds.
 *
 * `message`, when not NULL, receives "" on success, else what is wrong; the string stays
 * valid until the next csk_metar_apply on this thread. On error nothing is written.
 *
 * CSK_SUCCESS; CSK_ERROR_INVALID_ARGUMENT: `weather` is NULL, weather->type is not 0 or
 * weather->next is not NULL, or inout_settings has a wrong `type` (not 0 or
 * CSK_STRUCTURE_TYPE_SETTINGS) or a `next` chain; CSK_ERROR_OUT_OF_RANGE: a field that is
 * read is NaN, infinite or outside its documented range (layer_count, coverage,
 * cloud_type, the layer altitudes and their order when FLAG_LAYER_ALTITUDES is set, the
 * wind when FLAG_WIND is set: wind_speed_mps up to 1000); CSK_ERROR_SIZE_MISMATCH: texels
 * is not NULL and map_size is outside 1..4096, or texel_bytes < map_size * map_size * 4.
 */
CSK_API csk_result csk_metar_apply(const csk_metar_weather* weather, uint32_t seed,
                                   csk_settings* inout_settings, uint8_t* texels,
                                   size_t texel_bytes, uint32_t map_size, const char** message);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CLOUDSKY_METAR_H */
