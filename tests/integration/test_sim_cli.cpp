// cloudsky-sim as scripts use it: exit statuses, and the EXR/PNG/JSON files it writes.
// Runs the real binary (CSK_SIM_PATH) with the validation layer on.
#include "image_io.h" // the sample's one image module, OpenEXR underneath

#include <gtest/gtest.h>

#include "../common/gltf_writer.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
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

SimRun run_sim(const std::string& args) {
    SimRun r;
    const std::string command = std::string(CSK_SIM_PATH) + " " + args + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    char buffer[4096];
    size_t n;
    while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) r.output.append(buffer, n);
    const int raw = pclose(pipe);
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return r;
}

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

TEST(SimCli, WindowedModeIsRefusedClearly) {
    const SimRun r = run_sim("--width 32");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("--headless"), std::string::npos) << r.output;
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

} // namespace
