// The glTF corpus table (tests/data/gltf/cases.tsv): what each file of the corpus must give.
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace testgltf {

struct CorpusCase {
    std::string file;    // relative to the corpus folder
    bool loads = false;  // else refused
    std::string message; // refused: part of the message; loads: part of a stderr note, or ""
    bool render_ci = false;
    std::string what;
};

// The rows of `dir`/cases.tsv (empty when it cannot be read).
inline std::vector<CorpusCase> corpus_cases(const std::string& dir) {
    std::vector<CorpusCase> cases;
    std::ifstream in(dir + "/cases.tsv");
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        if (header) { // the column names
            header = false;
            continue;
        }
        std::vector<std::string> f;
        std::stringstream s(line);
        std::string cell;
        while (std::getline(s, cell, '\t')) f.push_back(cell);
        if (f.size() != 5) {
            cases.push_back({"malformed row: " + line, false, "", false, ""});
            continue;
        }
        CorpusCase c;
        c.file = f[0];
        c.loads = f[1] == "loads";
        c.message = f[2] == "-" ? "" : f[2];
        c.render_ci = f[3] == "ci";
        c.what = f[4];
        cases.push_back(c);
    }
    return cases;
}

} // namespace testgltf
