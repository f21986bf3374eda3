// cloudsky-sim as scripts use it: exit statuses, and the EXR/PNG/JSON files it writes.
// Runs the real binary (CSK_SIM_PATH) with the validation layer on.
#include "image_io.h" // the sample's one image module, OpenEXR underneath

#include <stb/stb_image_write.h> // compiled into the sample's image module

#include <gtest/gtest.h>

#include "../common/gltf_corpus.h"
#include "../common/gltf_writer.h"
#include "scene/scene.h"

#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace {

// An EXR cloudsky-sim wrote (the test fails when it cannot be read).
sim::ExrImage read_exr(const std::string& path) {
    sim::ExrImage image;
    std::string error;
    EXPECT_TRUE(sim::read_exr(path, &image, &error)) << error;
    return image;
}

std::set<std::string> channel_names(const sim::ExrImage& image) {
    std::set<std::string> names;
    for (const auto& [name, values] : image.channels) names.insert(name);
    return names;
}

struct SimRun {
    int status = -1;
    std::string output; // stdout and stderr
};

// cloudsky-sim run through `wrapper` (env, xvfb-run...), stdout and stderr together.
SimRun run_sim_in(const std::string& wrapper, const std::string& args) {
    SimRun r;
    const std::string command = wrapper + " " + std::string(CSK_SIM_PATH) + " " + args + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    char buffer[4096];
    size_t n;
    while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) r.output.append(buffer, n);
    const int raw = pclose(pipe);
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return r;
}

SimRun run_sim(const std::string& args) { return run_sim_in("", args); }

std::string temp_dir() {
    const auto dir = std::filesystem::temp_directory_path() / ("csk_cli_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir.string();
}

TEST(SimCli, BadArgumentsExitWithTwoAndNameTheArgument) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"--headless --width 0", "--width"},
        {"--headless --set coverage=nan", "coverage"},
        {"--headless --set no_such_thing=1", "no_such_thing"},
        {"--headless --preset nope", "--preset"},
        {"--headless --out picture.bmp", "--out"},
        {"--headless --camera 1,2", "--camera"},
        {"--headless --frobnicate", "--frobnicate"},
        {"--headless --set layer_top_m=10", "layer_top_m"},
        {"--headless --view sideways", "--view"},
        {"--headless --flight", "--flight"},
        {"--headless --out-sequence", "--out-sequence"},
    };
    for (const auto& [args, name] : cases) {
        const SimRun r = run_sim(args);
        EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(name), std::string::npos) << args << ": " << r.output;
    }
}

TEST(SimCli, ListingsExitWithZero) {
    SimRun r = run_sim("--list-params");
    EXPECT_EQ(r.status, 0);
    for (const char* name : {"coverage", "absorption", "ambient", "sun_intensity", "phase_g", "layer_bottom_m",
                             "layer_top_m", "wind_speed_mps", "wind_direction_deg", "long_step_m"})
        EXPECT_NE(r.output.find(name), std::string::npos) << name;
    r = run_sim("--list-presets");
    EXPECT_EQ(r.status, 0);
    for (const char* p : {"reference", "ultra", "high", "medium", "low", "paper"})
        EXPECT_NE(r.output.find(p), std::string::npos) << p;
}

TEST(SimCli, WritesTheContractChannelsAndStats) {
    const std::string dir = temp_dir();
    const std::string exr = dir + "/frame.exr", png = dir + "/frame.png", json = dir + "/stats.json";
    const SimRun r = run_sim("--headless --validation --width 48 --height 27 --frames 2 --out " + exr + " --out " + png +
                          " --stats " + json);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("clouds"), std::string::npos) << "per-pass times are printed: " << r.output;
    EXPECT_GT(std::filesystem::file_size(png), 100u);

    sim::ExrImage image = read_exr(exr);
    const std::set<std::string> expected = {"R", "G", "B", "cloud.R", "cloud.G", "cloud.B", "cloud.A", "Z"};
    ASSERT_EQ(channel_names(image), expected);
    const int w = int(image.width), h = int(image.height);
    ASSERT_EQ(w, 48);
    ASSERT_EQ(h, 27);
    const std::vector<float>&R = image.channels["R"], &A = image.channels["cloud.A"], &Z = image.channels["Z"];
    int sky = 0, ground = 0;
    for (size_t i = 0; i < R.size(); ++i) {
        ASSERT_TRUE(std::isfinite(R[i]));
        ASSERT_GE(A[i], 0.0f);
        ASSERT_LE(A[i], 1.0f);
        if (std::isinf(Z[i])) {
            ++sky;
        } else {
            ++ground;
            ASSERT_GT(Z[i], 0.0f);
        }
    }
    // The default view looks slightly up from 350 m: mostly sky, ground at the bottom.
    EXPECT_GT(sky, 0);
    EXPECT_GT(ground, 0);
    // Ground pixels are in the bottom rows, sky at the top.
    EXPECT_TRUE(std::isinf(Z[0]));
    EXPECT_FALSE(std::isinf(Z[size_t(w) * (h - 1)]));

    std::ifstream stats(json);
    const std::string text((std::istreambuf_iterator<char>(stats)), std::istreambuf_iterator<char>());
    for (const char* key : {"\"device\"", "\"passes\"", "\"gpu_ms_median\"", "\"clouds\"", "\"memory\""})
        EXPECT_NE(text.find(key), std::string::npos) << key << " in " << text;
    std::filesystem::remove_all(dir);
}

TEST(SimCli, CoverageZeroGivesAnEmptyCloudLayer) {
    const std::string dir = temp_dir();
    const std::string exr = dir + "/empty.exr";
    const SimRun r = run_sim("--headless --validation --width 32 --height 18 --set coverage=0 --out " + exr);
    ASSERT_EQ(r.status, 0) << r.output;
    sim::ExrImage image = read_exr(exr);
    const std::vector<float>& A = image.channels["cloud.A"];
    ASSERT_EQ(A.size(), size_t(32 * 18));
    for (float a : A) ASSERT_EQ(a, 0.0f);
    std::filesystem::remove_all(dir);
}

TEST(SimCli, ReferenceRendererWritesTheSameChannelsAndRefusesTheSameInput) {
    const std::string dir = temp_dir();
    const std::string exr = dir + "/reference.exr";
    SimRun r = run_sim("--headless --reference --width 24 --height 14 --out " + exr);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(channel_names(read_exr(exr)),
              (std::set<std::string>{"R", "G", "B", "cloud.R", "cloud.G", "cloud.B", "cloud.A", "Z"}));
    for (const char* args : {"--headless --reference --width 0", "--headless --reference --set phase_g=3",
                             "--headless --reference --camera 1,nan,2"}) {
        r = run_sim(args);
        EXPECT_EQ(r.status, 2) << args << ": " << r.output;
    }
    std::filesystem::remove_all(dir);
}

TEST(SimCli, WindowedModeWithoutADisplaySaysSo) {
    const SimRun r = run_sim_in("env -u DISPLAY -u WAYLAND_DISPLAY", "--width 32");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("--headless"), std::string::npos) << r.output;
}

// The window under Xvfb (Debian xvfb): a scripted flight presented for 12 frames, written
// with --out, validation on; every pixel of it equals the headless run's last frame
// (temporal pattern off: the history's first frames depend on GPU timing, see above).
TEST(SimCli, TheWindowPresentsAFlightAndMatchesHeadless) {
    ASSERT_EQ(std::system("command -v xvfb-run > /dev/null"), 0) << "xvfb-run missing (scripts/install-deps.sh installs xvfb)";
    const std::string dir = temp_dir();
    const std::string args = "--validation --width 96 --height 54 --frames 12 --flight default --set temporal_pattern=1 ";
    const SimRun windowed =
        run_sim_in("xvfb-run -a -s '-screen 0 640x480x24'", args + "--out " + dir + "/window.exr --out " + dir + "/window.png");
    ASSERT_EQ(windowed.status, 0) << windowed.output;
    EXPECT_NE(windowed.output.find("12 frame(s)"), std::string::npos) << windowed.output;
    EXPECT_NE(windowed.output.find("(12 frames)"), std::string::npos) << "every presented frame timed: " << windowed.output;
    EXPECT_TRUE(std::filesystem::exists(dir + "/window.png"));
    const SimRun headless = run_sim("--headless " + args + "--out " + dir + "/headless.exr");
    ASSERT_EQ(headless.status, 0) << headless.output;
    sim::ExrImage a = read_exr(dir + "/window.exr"), b = read_exr(dir + "/headless.exr");
    ASSERT_EQ(channel_names(a), channel_names(b));
    for (const auto& [name, values] : a.channels)
        EXPECT_EQ(values, b.channels[name]) << "channel " << name << " differs between windowed and headless";
    std::filesystem::remove_all(dir);
}

} // namespace

namespace {

TEST(SimCli, SceneZIsTheDistanceToTheSurface) {
    // A quad 500 m ahead (the default camera at (0, 350, 0) looks along -Z, 8 degrees up; here
    // level), spanning the middle of the view: Z is the distance along each pixel's ray.
    const std::string dir = temp_dir();
    const std::string gltf = dir + "/quad.gltf", exr = dir + "/quad.exr";
    std::ofstream(gltf) << testgltf::quad_document(-200.0, 200.0, 250.0, 450.0, -500.0).dump();
    const SimRun r = run_sim("--headless --validation --width 64 --height 36 --pitch 0 --camera 0,350,0 --scene " +
                             gltf + " --out " + exr);
    ASSERT_EQ(r.status, 0) << r.output;
    sim::ExrImage image = read_exr(exr);
    const int w = int(image.width), h = int(image.height);
    const std::vector<float>& Z = image.channels["Z"];
    ASSERT_EQ(Z.size(), size_t(w) * size_t(h));
    const double tan_half = std::tan(30.0 * 3.14159265358979323846 / 180.0), aspect = double(w) / h;
    size_t on_quad = 0;
    double worst = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // The pixel ray, level camera looking along -Z: (nx, ny, -1) normalised.
            const double nx = ((x + 0.5) / w * 2.0 - 1.0) * tan_half * aspect, ny = -((y + 0.5) / h * 2.0 - 1.0) * tan_half;
            const double px = 500.0 * nx, py = 350.0 + 500.0 * ny;
            const bool inside = px > -199.0 && px < 199.0 && py > 251.0 && py < 449.0; // clear of the edges
            if (!inside) continue;
            ++on_quad;
            const double expected = 500.0 * std::sqrt(nx * nx + ny * ny + 1.0);
            worst = std::max(worst, std::fabs(Z[size_t(y) * w + x] - expected) / expected);
        }
    EXPECT_GT(on_quad, 100u);
    EXPECT_LT(worst, 1e-3) << "relative error of Z on the quad";
    EXPECT_TRUE(std::isinf(Z[0])) << "sky above the quad";
    std::filesystem::remove_all(dir);
}

TEST(SimCli, BadScenesExitWithTwoAndNameTheFile) {
    const std::string dir = temp_dir();
    const std::string truncated = dir + "/truncated.gltf", broken = dir + "/broken.glb", absent_buffer = dir + "/nobuf.gltf";
    const std::string text = testgltf::quad_document(-1, 1, 0, 1, -5).dump();
    std::ofstream(truncated) << text.substr(0, text.size() / 2);
    std::ofstream(broken) << "glTF\x02\x00\x00\x00garbage";
    nlohmann::json doc = testgltf::quad_document(-1, 1, 0, 1, -5);
    doc["buffers"][0]["uri"] = "missing.bin";
    std::ofstream(absent_buffer) << doc.dump();
    for (const std::string& path : {truncated, broken, absent_buffer, dir + "/nothing-here.glb"}) {
        const SimRun r = run_sim("--headless --width 16 --height 9 --scene " + path);
        EXPECT_EQ(r.status, 2) << path << ": " << r.output;
        EXPECT_NE(r.output.find(path), std::string::npos) << "the message names the file: " << r.output;
    }
    const SimRun r = run_sim("--headless --width 16 --height 9 --scene scene.obj");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("--scene"), std::string::npos) << r.output;
    std::filesystem::remove_all(dir);
}

// A weather image of one value: an EXR (R coverage, B type) through the sample's writer.
void write_weather_exr(const std::string& path, uint32_t w, uint32_t h, float coverage, float type) {
    std::vector<float> rgba(size_t(w) * h * 4);
    for (size_t i = 0; i < rgba.size(); i += 4) {
        rgba[i] = coverage;
        rgba[i + 1] = 0.0f;
        rgba[i + 2] = type;
        rgba[i + 3] = 1.0f;
    }
    std::string error;
    ASSERT_TRUE(sim::write_exr(path, w, h, rgba, rgba, std::vector<float>(size_t(w) * h, 0.0f), &error)) << error;
}

double mean_cloud_opacity(const std::string& exr) {
    sim::ExrImage image = read_exr(exr);
    const std::vector<float>& A = image.channels["cloud.A"];
    double sum = 0.0;
    for (float a : A) sum += a;
    return A.empty() ? -1.0 : sum / double(A.size());
}

TEST(SimCli, WeatherFilesDriveTheClouds) {
    const std::string dir = temp_dir();
    const std::string empty = dir + "/empty.exr", full = dir + "/full.exr", png = dir + "/full.png";
    write_weather_exr(empty, 40, 30, 0.0f, 1.0f);
    write_weather_exr(full, 7, 5, 1.0f, 1.0f); // any size: resampled to the map
    std::vector<uint8_t> rgba(size_t(16) * 16 * 4, 255);
    ASSERT_NE(stbi_write_png(png.c_str(), 16, 16, 4, rgba.data(), 16 * 4), 0);
    // One frame: the second frame's use of the history depends on whether the GPU finished
    // the first before it was recorded (the history's layouts are proven by markers), which
    // varies with the machine's load; images compared for equality must not.
    const std::string args = "--headless --validation --width 32 --height 18 --frames 1 --scene none ";
    double opacity[3];
    int k = 0;
    for (const std::string& weather : {empty, full, png}) {
        const std::string out = dir + "/out" + std::to_string(k) + ".exr";
        const SimRun r = run_sim(args + "--weather " + weather + " --out " + out);
        ASSERT_EQ(r.status, 0) << weather << ": " << r.output;
        opacity[k++] = mean_cloud_opacity(out);
    }
    std::printf("mean cloud opacity: empty map %.4f, full map (EXR) %.4f, full map (PNG) %.4f\n", opacity[0],
                opacity[1], opacity[2]);
    EXPECT_EQ(opacity[0], 0.0);
    EXPECT_GT(opacity[1], 0.2);
    EXPECT_NEAR(opacity[2], opacity[1], 1e-6); // the same full cumulus map, however it came
    // The CPU reference renders the given map too.
    const std::string ref_empty = dir + "/ref_empty.exr", ref_full = dir + "/ref_full.exr";
    SimRun r = run_sim("--headless --reference --width 16 --height 9 --weather " + empty + " --out " + ref_empty);
    ASSERT_EQ(r.status, 0) << r.output;
    r = run_sim("--headless --reference --width 16 --height 9 --weather " + full + " --out " + ref_full);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(mean_cloud_opacity(ref_empty), 0.0);
    EXPECT_GT(mean_cloud_opacity(ref_full), 0.2);
    std::filesystem::remove_all(dir);
}

TEST(SimCli, BadWeatherFilesExitWithTwoAndNameTheFile) {
    const std::string dir = temp_dir();
    const std::string not_png = dir + "/text.png", nan_exr = dir + "/nan.exr", high_exr = dir + "/high.exr";
    std::ofstream(not_png) << "this is not an image";
    write_weather_exr(nan_exr, 8, 8, std::nanf(""), 0.5f);
    write_weather_exr(high_exr, 8, 8, 1.5f, 0.5f);
    for (const std::string& path : {not_png, nan_exr, high_exr, dir + "/missing.exr"}) {
        const SimRun r = run_sim("--headless --width 16 --height 9 --scene none --weather " + path);
        EXPECT_EQ(r.status, 2) << path << ": " << r.output;
        EXPECT_NE(r.output.find(path), std::string::npos) << "the message names the file: " << r.output;
    }
    for (const char* args : {"--headless --weather map.tif", "--headless --weather", "--headless --weather-drift 9",
                             "--headless --weather a.png --metar \"EGLL 151250Z 24012KT 9999 SCT025 12/08 Q1012\"",
                             "--headless --reference --weather a.png", "--headless --reference --weather-drift 1"}) {
        const SimRun r = run_sim(args);
        EXPECT_EQ(r.status, 2) << args << ": " << r.output;
    }
    std::filesystem::remove_all(dir);
}

TEST(SimCli, MetarReportsSetTheWeather) {
    const std::string dir = temp_dir();
    const std::string cavok = dir + "/cavok.exr", broken = dir + "/broken.exr";
    const std::string args = "--headless --validation --width 32 --height 18 --frames 2 --scene none ";
    SimRun r = run_sim(args + "--metar \"LIRF 151250Z 24008KT CAVOK 14/06 Q1021\" --out " + cavok);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(mean_cloud_opacity(cavok), 0.0);
    r = run_sim(args + "--metar \"EGLL 151250Z 24012KT 9999 BKN012 OVC025 12/08 Q1012\" --out " + broken);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_GT(mean_cloud_opacity(broken), 0.0);
    for (const char* report : {"\"\"", "\"EGLL\"", "\"EGLL 151250Z 24012KT 9999 BKNXYZ 12/08 Q1012\"",
                               "\"not a report at all\""}) {
        r = run_sim(std::string("--headless --width 16 --height 9 --metar ") + report);
        EXPECT_EQ(r.status, 2) << report << ": " << r.output;
        EXPECT_NE(r.output.find("--metar"), std::string::npos) << r.output;
    }
    std::filesystem::remove_all(dir);
}

TEST(SimCli, FlightsAndFrameSequences) {
    const std::string dir = temp_dir();
    const std::string seq = dir + "/seq", last = dir + "/last.exr";
    SimRun r = run_sim("--headless --validation --width 32 --height 18 --frames 3 --flight default --out-sequence " +
                       seq + " --out " + last);
    ASSERT_EQ(r.status, 0) << r.output;
    for (int k = 0; k < 3; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05d.png", k);
        EXPECT_TRUE(std::filesystem::exists(seq + name)) << name;
    }
    EXPECT_FALSE(std::filesystem::exists(seq + "/frame_00003.png"));
    EXPECT_EQ(channel_names(read_exr(last)).count("cloud.A"), 1u);

    const std::string unknown = dir + "/unknown.json", order = dir + "/order.json", broken = dir + "/broken.json";
    std::ofstream(unknown) << R"({"version": 1, "keyframes": [{"t": 0, "position": [0, 500, 0], "heading": 3}]})";
    std::ofstream(order) << R"({"version": 1, "keyframes": [{"t": 2, "position": [0, 500, 0]}, {"t": 1, "position": [0, 600, 0]}]})";
    std::ofstream(broken) << R"({"version": 1, "keyframes": [)";
    for (const std::string& path : {unknown, order, broken, dir + "/missing.json"}) {
        r = run_sim("--headless --width 16 --height 9 --scene none --flight " + path);
        EXPECT_EQ(r.status, 2) << path << ": " << r.output;
        EXPECT_NE(r.output.find(path), std::string::npos) << "the message names the file: " << r.output;
    }
    r = run_sim("--headless --flight flight.txt");
    EXPECT_EQ(r.status, 2) << r.output;
    std::filesystem::remove_all(dir);
}

// The glTF corpus (tests/data/gltf): every file cases.tsv says loads is rendered by
// cloudsky-sim (headless, validation on) placed in front of the camera by --scene-scale and
// --scene-offset (its bounds from the loader: about 50 m across, 150 m ahead), and must cover
// pixels that differ from the same view without a scene. The rows marked ci run always;
// CSK_GLTF_CORPUS_ALL=1 renders all of them.
TEST(SimCli, TheCorpusRendersEveryValidFileInView) {
    const std::string corpus = CSK_GLTF_CORPUS;
    const std::vector<testgltf::CorpusCase> cases = testgltf::corpus_cases(corpus);
    ASSERT_GE(cases.size(), 40u);
    const bool all = std::getenv("CSK_GLTF_CORPUS_ALL") && std::string(std::getenv("CSK_GLTF_CORPUS_ALL")) == "1";
    const std::string dir = temp_dir();
    // Looking 15 degrees down from 400 m; no clouds, no shadows: the background is the sky and
    // the ground, alike in every run.
    const std::string view = "--headless --validation --width 64 --height 36 --frames 1 --camera 0,400,0 --pitch -15 "
                             "--set coverage=0 --cloud-shadows off ";
    const double pitch = -15.0 * 3.14159265358979323846 / 180.0;
    const double target[3] = {0.0, 400.0 + 150.0 * std::sin(pitch), -150.0 * std::cos(pitch)};
    const SimRun empty = run_sim(view + "--scene none --out " + dir + "/empty.exr");
    ASSERT_EQ(empty.status, 0) << empty.output;
    sim::ExrImage background = read_exr(dir + "/empty.exr");
    const auto start = std::chrono::steady_clock::now();
    size_t rendered = 0;
    for (const auto& c : cases) {
        if (!c.loads || (!c.render_ci && !all)) continue;
        const std::string path = corpus + "/" + c.file;
        scene::Scene s;
        std::string error;
        ASSERT_TRUE(scene::load_gltf(path, &s, &error)) << error;
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (const scene::Mesh& m : s.meshes)
            for (size_t i = 0; i < m.positions.size(); i += 3)
                for (int k = 0; k < 3; ++k) {
                    lo[k] = std::min(lo[k], m.origin[size_t(k)] + double(m.positions[i + size_t(k)]));
                    hi[k] = std::max(hi[k], m.origin[size_t(k)] + double(m.positions[i + size_t(k)]));
                }
        const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-9});
        const double scale = 50.0 / extent;
        // --scene-ground (the centred case) puts the lowest point at y = 0 after the scale.
        const bool ground = c.file.find("centred_on_origin") != std::string::npos;
        const double centre_y = ground ? scale * (hi[1] - lo[1]) / 2.0 : scale * (lo[1] + hi[1]) / 2.0;
        char placement[256];
        std::snprintf(placement, sizeof placement, "--scene-scale %.9g %s--scene-offset %.9g,%.9g,%.9g ", scale,
                      ground ? "--scene-ground " : "", target[0] - scale * (lo[0] + hi[0]) / 2.0, target[1] - centre_y,
                      target[2] - scale * (lo[2] + hi[2]) / 2.0);
        const std::string out = dir + "/case.exr";
        const SimRun r = run_sim(view + placement + "--scene \"" + path + "\" --out " + out);
        EXPECT_EQ(r.status, 0) << c.file << ": " << r.output;
        if (r.status != 0) continue;
        if (!c.message.empty()) {
            EXPECT_NE(r.output.find(c.message), std::string::npos) << c.file << ": " << r.output;
        }
        sim::ExrImage image = read_exr(out);
        const std::vector<float>&R = image.channels["R"], &G = image.channels["G"], &B = image.channels["B"];
        const std::vector<float>&R0 = background.channels["R"], &G0 = background.channels["G"],
                          &B0 = background.channels["B"];
        ASSERT_EQ(R.size(), R0.size());
        size_t differ = 0, central = 0;
        for (size_t i = 0; i < R.size(); ++i) {
            const float d = std::fabs(R[i] - R0[i]) + std::fabs(G[i] - G0[i]) + std::fabs(B[i] - B0[i]);
            if (!(d > 1e-3f * (R0[i] + G0[i] + B0[i] + 1e-3f))) continue;
            ++differ;
            const size_t x = i % image.width, y = i / image.width;
            central += x >= image.width / 4 && x < image.width * 3 / 4 && y >= image.height / 4 && y < image.height * 3 / 4;
        }
        // About 50 m across at 150 m: a box covers 156 of the 2304 pixels, the thinnest model
        // (DracoSparseMesh, a curved wire) 5; most of them in the middle half of the image,
        // where it was put.
        EXPECT_GE(differ, 4u) << c.file << " (" << c.what << "): the object is not in view";
        EXPECT_GE(central * 10, differ * 8) << c.file << ": the object is not where it was placed";
        std::printf("%-62s %4zu pixels differ from the empty scene\n", c.file.c_str(), differ);
        ++rendered;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%zu corpus files rendered in %.1f s (%s)\n", rendered, seconds, all ? "all" : "the ci rows");
    EXPECT_GE(rendered, all ? 40u : 15u);
    std::filesystem::remove_all(dir);
}

} // namespace
