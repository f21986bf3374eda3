// Several cloud layers (csk_settings layer2..layer4, 0.5): a layer alone renders what the
// single layer renders in its place, a camera between two decks sees the lower one below and
// the upper one above, empty layers change nothing, and the settings refuse overlapping
// layers. lavapipe, validation on. (The GPU against the CPU reference with three layers:
// ReferenceMatch.ThreeLayersMatchOnGpuAndCpu.)
#include "gpu_environment.h"

#include <cmath>
#include <cstdio>
#include <vector>

namespace {

constexpr uint32_t kMapSize = 512; // the context's default weather map

// A uniform host weather map: coverage `coverage` / 255 and cumulus (type 1) everywhere, so
// that a layer's own weather offset and type (1) match what the first layer reads.
void give_uniform_weather(host::CloudSession& session, uint8_t coverage) {
    std::vector<uint8_t> texels(size_t(kMapSize) * kMapSize * 4);
    for (size_t i = 0; i < texels.size(); i += 4) {
        texels[i] = coverage;
        texels[i + 1] = 0;
        texels[i + 2] = 255;
        texels[i + 3] = 255;
    }
    gpu::upload_weather(session, texels, kMapSize);
}

host::FrameResult render(const csk_settings& settings, const host::FrameRequest& request, uint8_t coverage = 120) {
    host::CloudSession session(gpu::vulkan());
    std::string error;
    host::FrameResult result;
    EXPECT_EQ(session.init(settings, 1, &error), CSK_SUCCESS) << error;
    give_uniform_weather(session, coverage);
    EXPECT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
    EXPECT_TRUE(session.log_messages().empty()) << session.log_messages().front().second;
    return result;
}

csk_settings high() {
    csk_settings s{};
    csk_settings_default(CSK_PRESET_HIGH, &s);
    s.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF; // one frame, every pixel: images to compare
    return s;
}

// Layer 2 alone, where the first layer was, renders the first layer's image bit for bit
// (uniform weather: its own offset and type change nothing), and layers of coverage 0 beside
// it change nothing either.
TEST(Layers, ALayerAloneEqualsTheSingleLayerBitForBit) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(48, 27);
    request.pose.pitch_deg = 25.0;
    csk_settings single = high();
    single.layer_bottom_m = 2000.0f;
    single.layer_top_m = 3500.0f;
    csk_settings alone = high();
    alone.coverage = 0.0f; // no first layer
    alone.layer2_bottom_m = 2000.0f;
    alone.layer2_top_m = 3500.0f;
    alone.layer2_coverage = single.coverage;
    alone.layer2_type = 1.0f;
    csk_settings with_empty = single;
    with_empty.layer3_bottom_m = 6000.0f;
    with_empty.layer3_top_m = 7000.0f; // layer 3 of coverage 0: none
    const host::FrameResult a = render(single, request), b = render(alone, request), c = render(with_empty, request);
    ASSERT_EQ(a.color.size(), b.color.size());
    double opacity = 0.0;
    for (size_t i = 3; i < a.cloud.size(); i += 4) opacity += a.cloud[i];
    EXPECT_GT(opacity / double(a.cloud.size() / 4), 0.05) << "the view shows the layer";
    EXPECT_EQ(a.color, b.color) << "layer 2 alone differs from the single layer in its place";
    EXPECT_EQ(a.cloud, b.cloud);
    EXPECT_EQ(a.color, c.color) << "an empty layer changed the image";
}

// Mean opacity and opacity-weighted distance of the cloud a view sees
// (CSK_DEBUG_OUTPUT_CLOUD_DISTANCE: R distance, G opacity).
struct Seen {
    double opacity = 0.0, distance = 0.0;
};
Seen seen(csk_settings settings, const host::FrameRequest& request) {
    settings.debug_output = CSK_DEBUG_OUTPUT_CLOUD_DISTANCE;
    const host::FrameResult r = render(settings, request, 150);
    Seen out;
    double weight = 0.0;
    for (size_t i = 0; i < r.cloud.size(); i += 4) {
        out.opacity += r.cloud[i + 1];
        out.distance += r.cloud[i] * r.cloud[i + 1];
        weight += r.cloud[i + 1];
    }
    out.distance = weight > 0.0 ? out.distance / weight : 0.0;
    out.opacity /= double(r.cloud.size() / 4);
    return out;
}

// Between a deck at 800..1500 m and one at 4000..5000 m, at 2500 m: looking up the cloud is
// the upper deck's (from 1500 m away vertically), looking down the lower's (1000 to 1700 m).
TEST(Layers, ACameraBetweenTwoDecksSeesTheLowerBelowAndTheUpperAbove) {
    gpu::ValidationCheck validation;
    csk_settings decks = high();
    decks.layer_bottom_m = 800.0f;
    decks.layer_top_m = 1500.0f;
    decks.layer2_bottom_m = 4000.0f;
    decks.layer2_top_m = 5000.0f;
    decks.layer2_coverage = 1.4f;
    decks.layer2_type = 0.5f;
    host::FrameRequest up = gpu::small_request(32, 18);
    up.camera = {0.0, 2500.0, 0.0};
    up.pose = {0.0, 70.0, 40.0};
    host::FrameRequest down = up;
    down.pose.pitch_deg = -70.0;
    const double to_vertical = std::sin(70.0 * M_PI / 180.0); // the middle rays' slant
    const Seen above = seen(decks, up), below = seen(decks, down);
    std::printf("between decks: above opacity %.3f at %.0f m, below opacity %.3f at %.0f m\n", above.opacity,
                above.distance, below.opacity, below.distance);
    EXPECT_GT(above.opacity, 0.3);
    EXPECT_GT(below.opacity, 0.3);
    EXPECT_GT(above.distance * to_vertical, 1500.0 * 0.9);
    EXPECT_LT(above.distance * to_vertical, 2500.0 * 1.1);
    EXPECT_GT(below.distance * to_vertical, 1000.0 * 0.9);
    EXPECT_LT(below.distance * to_vertical, 1700.0 * 1.1);
    // Without the upper deck nothing is above.
    csk_settings lower_only = decks;
    lower_only.layer2_coverage = 0.0f;
    EXPECT_LT(seen(lower_only, up).opacity, 1e-4);
}

// The thin high layer alone: seen where the ray crosses 9000 m (its cloud's distance there),
// thin (opacity at most 0.5), and with coverage 0 nothing at all (the empty sky bit for bit).
TEST(Layers, TheThinHighLayerIsDrawnWhereTheRayCrossesIt) {
    gpu::ValidationCheck validation;
    csk_settings sheet = high();
    sheet.coverage = 0.0f; // no volumetric layer
    sheet.cirrus_coverage = 0.7f;
    host::FrameRequest up = gpu::small_request(32, 18);
    up.camera = {0.0, 100.0, 0.0};
    up.pose = {0.0, 60.0, 30.0};
    sheet.debug_output = CSK_DEBUG_OUTPUT_CLOUD_DISTANCE;
    const host::FrameResult r = render(sheet, up);
    double opacity = 0.0, most = 0.0, seen_pixels = 0.0, distance_error = 0.0;
    for (uint32_t y = 0; y < up.height; ++y)
        for (uint32_t x = 0; x < up.width; ++x) {
            const size_t i = (size_t(y) * up.width + x) * 4;
            const double a = r.cloud[i + 1];
            opacity += a;
            most = std::max(most, a);
            // (Below 1e-3 the distance is the quotient of two tiny numbers.)
            if (a <= 1e-3) continue;
            seen_pixels += 1.0;
            const std::array<double, 3> dir = host::pixel_ray(up, x, y);
            const double expected = (9000.0 - 100.0) / dir[1]; // flat enough at these angles
            distance_error = std::max(distance_error, std::abs(r.cloud[i] - expected) / expected);
        }
    opacity /= double(up.width * up.height);
    std::printf("thin high layer: mean opacity %.3f, most %.3f, %0.f pixels, distance off by %.2f%% at most\n",
                opacity, most, seen_pixels, 100.0 * distance_error);
    EXPECT_GT(opacity, 0.02);
    EXPECT_LE(most, 0.5 + 1e-4);
    EXPECT_LT(distance_error, 0.01);
    csk_settings none = sheet, off = sheet;
    none.cirrus_coverage = 0.0f;
    none.debug_output = off.debug_output = CSK_DEBUG_OUTPUT_NONE;
    off.cirrus_coverage = 0.0f;
    off.cirrus_altitude_m = 12000.0f;
    const host::FrameResult a = render(none, up), b = render(off, up);
    EXPECT_EQ(a.color, b.color);
    for (size_t i = 3; i < a.cloud.size(); i += 4) EXPECT_EQ(a.cloud[i], 0.0f);
}

TEST(Layers, OverlappingOrThinLayersAreRefused) {
    csk_settings s = high();
    s.layer2_bottom_m = 3000.0f; // inside the first layer (1500..4000)
    s.layer2_top_m = 5000.0f;
    s.layer2_coverage = 1.0f;
    const char* message = nullptr;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_NE(std::string(message).find("overlaps"), std::string::npos) << message;
    s.layer2_bottom_m = 6000.0f;
    s.layer2_top_m = 6000.5f;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_ERROR_OUT_OF_RANGE);
    EXPECT_NE(std::string(message).find("layer2_top_m"), std::string::npos) << message;
    s.layer2_top_m = 7000.0f;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_SUCCESS) << message;
    // Overlap with an empty first layer is no overlap.
    s.coverage = 0.0f;
    s.layer2_bottom_m = 2000.0f;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_SUCCESS) << message;
    // Named like every field.
    uint32_t index = 0;
    EXPECT_EQ(csk_param_find("layer4_type", &index), CSK_SUCCESS);
    s.layer2_type = 2.0f;
    EXPECT_EQ(csk_settings_validate(&s, nullptr, &message), CSK_ERROR_OUT_OF_RANGE);
}

} // namespace
