// cloudsky-sim's command line contract, parsed without a GPU.
#include "cli.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

sim::ParseStatus parse(std::vector<const char*> args, sim::Options* options, std::string* error) {
    args.insert(args.begin(), "cloudsky-sim");
    return sim::parse_command_line(int(args.size()), args.data(), options, error);
}

TEST(Cli, DefaultsAndTheContractFlags) {
    sim::Options o;
    std::string error;
    ASSERT_EQ(parse({"--headless"}, &o, &error), sim::ParseStatus::Ok) << error;
    EXPECT_EQ(o.request.width, 1280u);
    EXPECT_EQ(o.request.height, 720u);
    EXPECT_EQ(o.request.fps, 60.0);
    EXPECT_EQ(o.preset_name, "high");

    ASSERT_EQ(parse({"--headless", "--width", "320", "--height", "180", "--frames", "5", "--fps", "30", "--preset",
                     "low", "--set", "coverage=0", "--set", "absorption=0.1", "--set", "jitter=off", "--camera",
                     "1,2000.5,-3", "--yaw", "45", "--pitch", "-10", "--fov", "75", "--sun-azimuth", "45",
                     "--sun-elevation", "5", "--time", "12.5", "--out", "a.exr", "--out", "b.png", "--stats",
                     "s.json"},
                    &o, &error),
              sim::ParseStatus::Ok)
        << error;
    EXPECT_EQ(o.request.width, 320u);
    EXPECT_EQ(o.request.frames, 5u);
    EXPECT_EQ(o.settings.coverage, 0.0f) << "coverage=0 means no cloud, not 'default'";
    EXPECT_FLOAT_EQ(o.settings.absorption, 0.1f);
    EXPECT_EQ(o.settings.jitter, CSK_TOGGLE_OFF);
    EXPECT_EQ(o.settings.preset, CSK_PRESET_LOW);
    EXPECT_DOUBLE_EQ(o.request.camera[1], 2000.5);
    EXPECT_DOUBLE_EQ(o.request.pose.yaw_deg, 45.0);
    EXPECT_DOUBLE_EQ(o.request.sun_elevation_deg, 5.0);
    EXPECT_DOUBLE_EQ(o.request.time_s, 12.5);
    ASSERT_EQ(o.outputs.size(), 2u);
    EXPECT_EQ(o.stats_path, "s.json");
    EXPECT_EQ(o.scene_scale, 1.0);
    EXPECT_FALSE(o.scene_on_ground);

    sim::Options placed;
    ASSERT_EQ(parse({"--headless", "--scene-scale", "0.01", "--scene-ground", "--scene-offset", "100,-5,2.5"}, &placed,
                    &error),
              sim::ParseStatus::Ok)
        << error;
    EXPECT_DOUBLE_EQ(placed.scene_scale, 0.01);
    EXPECT_TRUE(placed.scene_on_ground);
    EXPECT_DOUBLE_EQ(placed.scene_offset[0], 100.0);
    EXPECT_DOUBLE_EQ(placed.scene_offset[1], -5.0);
}

TEST(Cli, BadArgumentsNameTheArgument) {
    const std::vector<std::pair<std::vector<const char*>, std::string>> cases = {
        {{"--width", "0"}, "--width"},
        {{"--width", "abc"}, "--width"},
        {{"--height", "1e9"}, "--height"},
        {{"--frames", "2.5"}, "--frames"},
        {{"--fps", "-1"}, "--fps"},
        {{"--fov", "180"}, "--fov"},
        {{"--pitch", "91"}, "--pitch"},
        {{"--camera", "1,2"}, "--camera"},
        {{"--camera", "1,2,nan"}, "--camera"},
        {{"--time", "inf"}, "--time"},
        {{"--preset", "ultra-mega"}, "--preset"},
        {{"--set", "nonsense=1"}, "nonsense"},
        {{"--set", "coverage"}, "--set"},
        {{"--set", "coverage=-1"}, "coverage"},
        {{"--set", "absorption=abc"}, "absorption"},
        {{"--set", "layer_top_m=100"}, "layer_top_m"},
        {{"--out", "picture.jpg"}, "--out"},
        {{"--stats", "stats.txt"}, "--stats"},
        {{"--width"}, "--width"},
        {{"--scene-offset", "1,2"}, "--scene-offset"},
        {{"--scene-offset", "1,2,1e9"}, "--scene-offset"},
        {{"--scene-scale", "0"}, "--scene-scale"},
        {{"--scene-scale", "nan"}, "--scene-scale"},
        {{"--bogus"}, "--bogus"},
    };
    for (const auto& [args, expected] : cases) {
        sim::Options o;
        std::string error;
        std::vector<const char*> full = {"--headless"};
        full.insert(full.end(), args.begin(), args.end());
        EXPECT_EQ(parse(full, &o, &error), sim::ParseStatus::BadArguments) << args[0];
        EXPECT_NE(error.find(expected), std::string::npos) << "'" << error << "' should name " << expected;
    }
}

TEST(Cli, ListingsNameEveryParameterAndPreset) {
    const std::string params = sim::params_text();
    for (uint32_t i = 0; i < csk_param_count(); ++i) {
        csk_param_info info{};
        csk_param_get_info(i, &info);
        EXPECT_NE(params.find(std::string(info.name) + "\t"), std::string::npos) << info.name;
    }
    const std::string presets = sim::presets_text();
    for (const char* p : {"reference", "ultra", "high", "medium", "low", "paper"})
        EXPECT_NE(presets.find(p), std::string::npos) << p;
}

} // namespace
