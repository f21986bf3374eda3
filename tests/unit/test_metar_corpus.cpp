// The METAR corpus (tests/data/metar/corpus.tsv, issue 27): several hundred report strings
// from the test suites of public METAR parsers, each with the sky a reference reader gets
// from it. Every row is parsed; the layers csk_metar_parse gives must be the table's, no
// report whose sky groups are valid may be refused, and every accepted report must map
// (csk_metar_apply). A summary per category is printed.
#include <cloudsky/cloudsky_metar.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Row {
    int line = 0;
    std::string report, expected, categories, source;
};

std::string trim(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return "";
    const size_t b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
}

std::vector<Row> load_corpus() {
    std::vector<Row> rows;
    std::ifstream in(CSK_TEST_DATA_DIR "/metar/corpus.tsv");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> fields;
        std::stringstream stream(line);
        std::string field;
        while (std::getline(stream, field, '\t')) fields.push_back(trim(field));
        Row row;
        row.line = number;
        if (fields.size() == 4) {
            row.report = fields[0];
            row.expected = fields[1];
            row.categories = fields[2];
            row.source = fields[3];
        }
        rows.push_back(row);
    }
    return rows;
}

// The parse in the table's notation: REFUSED, NONE, CLEAR or "FEW012 SCT025CB VV002 BKN///".
std::string sky_of(csk_result r, const csk_metar_weather& w) {
    if (r != CSK_SUCCESS) return "REFUSED";
    if (w.layer_count == 0) return (w.flags & CSK_METAR_FLAG_SKY_CLEAR) ? "CLEAR" : "NONE";
    std::string out;
    for (uint32_t i = 0; i < w.layer_count && i < CSK_METAR_MAX_LAYERS; ++i) {
        const csk_metar_layer& layer = w.layers[i];
        if (!out.empty()) out += ' ';
        switch (layer.cover) {
        case CSK_METAR_COVER_FEW: out += "FEW"; break;
        case CSK_METAR_COVER_SCT: out += "SCT"; break;
        case CSK_METAR_COVER_BKN: out += "BKN"; break;
        case CSK_METAR_COVER_OVC: out += "OVC"; break;
        case CSK_METAR_COVER_VV: out += "VV"; break;
        default: out += "?"; break;
        }
        if (layer.base_m < 0.0f) {
            out += "///";
        } else {
            char base[16];
            std::snprintf(base, sizeof base, "%03ld", std::lround(double(layer.base_m) / 30.48));
            out += base;
        }
        if (layer.convection == CSK_METAR_CONVECTION_CB) out += "CB";
        if (layer.convection == CSK_METAR_CONVECTION_TCU) out += "TCU";
    }
    return out;
}

struct Tally {
    int reports = 0, accepted = 0, refused = 0, as_expected = 0, warnings = 0;
};

} // namespace

TEST(MetarCorpus, EveryReportGivesTheReferenceSky) {
    const std::vector<Row> rows = load_corpus();
    ASSERT_GE(rows.size(), 300u) << "tests/data/metar/corpus.tsv is missing or short";

    std::map<std::string, Tally> by_category;
    Tally total;
    int wrongly_refused = 0;
    for (const Row& row : rows) {
        ASSERT_FALSE(row.report.empty()) << "corpus.tsv line " << row.line << ": expected 4 tab-separated fields";
        csk_metar_weather w{};
        const char* message = nullptr;
        const csk_result r = csk_metar_parse(row.report.c_str(), &w, &message);
        const std::string sky = sky_of(r, w);
        const bool ok = sky == row.expected;
        EXPECT_EQ(sky, row.expected) << "corpus.tsv line " << row.line << ": " << row.report
                                     << "\n  parser's message: " << (message ? message : "(null)");
        if (r != CSK_SUCCESS && row.expected != "REFUSED") ++wrongly_refused;
        if (r == CSK_SUCCESS) {
            // Every accepted report maps to settings within their ranges.
            csk_settings settings{};
            const char* apply_message = nullptr;
            EXPECT_EQ(csk_metar_apply(&w, 0, &settings, nullptr, 0, 0, &apply_message), CSK_SUCCESS)
                << "corpus.tsv line " << row.line << ": " << row.report << ": " << apply_message;
        }

        std::vector<std::string> categories{"all"};
        std::stringstream stream(row.categories);
        std::string category;
        while (std::getline(stream, category, ',')) categories.push_back(category);
        for (const std::string& c : categories) {
            Tally& t = c == "all" ? total : by_category[c];
            ++t.reports;
            ++(r == CSK_SUCCESS ? t.accepted : t.refused);
            t.as_expected += ok ? 1 : 0;
            t.warnings += (r == CSK_SUCCESS && (w.flags & CSK_METAR_FLAG_WARNINGS)) ? 1 : 0;
        }
    }
    EXPECT_EQ(wrongly_refused, 0) << "reports whose sky groups are valid were refused";

    std::printf("\nMETAR corpus (%zu reports): per category\n", rows.size());
    std::printf("  %-12s %8s %9s %8s %12s %14s\n", "category", "reports", "accepted", "refused", "with warnings",
                "sky as expected");
    auto line = [](const char* name, const Tally& t) {
        std::printf("  %-12s %8d %9d %8d %12d %14d\n", name, t.reports, t.accepted, t.refused, t.warnings,
                    t.as_expected);
    };
    for (const auto& [name, t] : by_category) line(name.c_str(), t);
    line("all", total);
    EXPECT_EQ(total.as_expected, total.reports);
}
