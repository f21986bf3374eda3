// Several cloud layers (csk_settings layer2..layer4, 0.5): a layer alone renders what the
// single layer renders in its place, a camera between two decks sees the lower one below and
// the upper one above, empty layers change nothing, and the settings refuse overlapping
// layers. lavapipe, validation on. (The GPU against the CPU reference with three layers:
// ReferenceMatch.ThreeLayersMatchOnGpuAndCpu.)
#include "gpu_environment.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

constexpr uint32_t kMapSize = 512; // the context's default weather map

// A uniform weather map as texels: coverage `coverage` / 255 and cumulus (type 1) everywhere,
// so that a layer's own weather offset and type (1) match what the first layer reads.
std::vector<uint8_t> uniform_map(uint8_t coverage) {
    std::vector<uint8_t> texels(size_t(kMapSize) * kMapSize * 4);
    for (size_t i = 0; i < texels.size(); i += 4) {
        texels[i] = coverage;
        texels[i + 2] = 255;
        texels[i + 3] = 255;
    }
    return texels;
}

void give_uniform_weather(host::CloudSession& session, uint8_t coverage) {
    gpu::upload_weather(session, uniform_map(coverage), kMapSize);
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

// A deck above shadows the one below (0.5.1: the light march crosses the other layers): seen
// from between the decks, the lower deck under an overcast upper one keeps its opacity bit for
// bit and loses its sunlight: all of the single-scattered sun, and with the octaves of
// multiple scattering (which see 0.15^i of the optical depth) a good part; under an upper deck
// of coverage 0 nothing changes.
TEST(Layers, ADeckAboveShadowsTheDeckBelow) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(48, 27);
    request.camera = {0.0, 2500.0, 0.0};
    request.pose.pitch_deg = -60.0; // the lower deck only: no view ray reaches the upper one
    for (uint32_t octaves : {1u, 4u}) {
        csk_settings lower = high();
        lower.layer_bottom_m = 600.0f;
        lower.layer_top_m = 1400.0f;
        lower.ambient = 0.0f; // the sun's light alone (the deck above does not dim the sky's)
        lower.aerial_perspective = CSK_TOGGLE_OFF; // and none of the air's in front
        lower.scattering_octaves = octaves;
        csk_settings overcast = lower;
        overcast.layer2_bottom_m = 4000.0f;
        overcast.layer2_top_m = 5000.0f;
        overcast.layer2_coverage = 4.0f; // every cell full
        overcast.layer2_type = 0.5f;     // stratocumulus
        csk_settings empty_above = overcast;
        empty_above.layer2_coverage = 0.0f;
        const host::FrameResult alone = render(lower, request, 200), shadowed = render(overcast, request, 200),
                                unshadowed = render(empty_above, request, 200);
        double light_alone = 0.0, light_shadowed = 0.0, opacity = 0.0;
        for (size_t i = 0; i < alone.cloud.size(); i += 4) {
            light_alone += alone.cloud[i] + alone.cloud[i + 1] + alone.cloud[i + 2];
            light_shadowed += shadowed.cloud[i] + shadowed.cloud[i + 1] + shadowed.cloud[i + 2];
            opacity += alone.cloud[i + 3];
            EXPECT_EQ(alone.cloud[i + 3], shadowed.cloud[i + 3]) << "the deck above changed the opacity below";
        }
        std::printf("%u octave(s): the lower deck's light under an overcast deck is %.3f of its own (mean opacity "
                    "%.3f)\n",
                    octaves, light_shadowed / light_alone, opacity / double(alone.cloud.size() / 4));
        EXPECT_GT(opacity / double(alone.cloud.size() / 4), 0.5) << "the view shows the lower deck";
        // Measured on lavapipe: 0.0000 with single scattering, 0.61 with the octaves.
        EXPECT_LT(light_shadowed, (octaves == 1 ? 0.01 : 0.75) * light_alone)
            << octaves << " octave(s): the overcast above left the deck below sunlit";
        EXPECT_EQ(alone.color, unshadowed.color) << "an empty deck above changed the image";
    }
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

// ---- weather maps of their own (0.5.1) ------------------------------------------------

constexpr int kEveryMap = -1;

// csk_update_weather of the whole map, in layer `layer`'s map (kEveryMap: no csk_weather_layer).
csk_result update_map(host::CloudSession& session, const std::vector<uint8_t>& texels, int layer) {
    csk_weather_layer target{};
    target.type = CSK_STRUCTURE_TYPE_WEATHER_LAYER;
    target.layer = uint32_t(layer);
    csk_weather_update update{};
    update.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
    update.next = layer != kEveryMap ? &target : nullptr;
    update.width = update.height = kMapSize;
    update.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
    update.texels = texels.data();
    update.data_bytes = texels.size();
    return csk_update_weather(session.context(), &update);
}

// A context with `map_count` weather maps (csk_vk_layer_weather_create_info).
csk_result init_with_maps(host::CloudSession& session, const csk_settings& settings, uint32_t map_count,
                          std::string* error) {
    csk_vk_layer_weather_create_info maps{};
    maps.type = CSK_STRUCTURE_TYPE_VK_LAYER_WEATHER_CREATE_INFO;
    maps.map_count = map_count;
    return session.init(settings, 1, error, [&](csk_vk_context_create_info& info) { info.next = &maps; });
}

// Two decks, each with a map of its own: emptying the upper deck's map removes that deck
// alone (the image is then the lower deck's alone, bit for bit), and an update without a
// layer replaces every map again (the first image comes back, bit for bit).
TEST(Layers, AnUpdateForOneLayerChangesThatLayerAlone) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(48, 27);
    request.camera = {0.0, 1300.0, 0.0}; // between the decks
    request.pose.pitch_deg = 0.0;
    csk_settings two = high();
    two.jitter = CSK_TOGGLE_OFF; // the session's later frames march as its first
    two.layer_bottom_m = 400.0f;
    two.layer_top_m = 1100.0f;
    two.layer2_bottom_m = 1800.0f;
    two.layer2_top_m = 3000.0f;
    two.layer2_coverage = two.coverage;
    two.layer2_type = 1.0f;
    csk_settings lower_alone = two;
    lower_alone.layer2_coverage = 0.0f;
    const host::FrameResult reference_two = render(two, request), reference_lower = render(lower_alone, request);
    ASSERT_NE(reference_two.color, reference_lower.color) << "the upper deck shows in the view";

    host::CloudSession session(gpu::vulkan());
    std::string error;
    ASSERT_EQ(init_with_maps(session, two, 4, &error), CSK_SUCCESS) << error;
    ASSERT_EQ(update_map(session, uniform_map(120), kEveryMap), CSK_SUCCESS);
    host::FrameResult both, upper_emptied, lower_emptied, all_again;
    ASSERT_EQ(session.render(request, &both, &error), CSK_SUCCESS) << error;
    EXPECT_EQ(both.color, reference_two.color) << "four maps holding one map's texels render as one map";
    ASSERT_EQ(update_map(session, uniform_map(0), 2), CSK_SUCCESS);
    ASSERT_EQ(session.render(request, &upper_emptied, &error), CSK_SUCCESS) << error;
    EXPECT_EQ(upper_emptied.color, reference_lower.color) << "an empty map for layer 2 left more than layer 1";
    EXPECT_EQ(upper_emptied.cloud, reference_lower.cloud);
    ASSERT_EQ(update_map(session, uniform_map(0), 1), CSK_SUCCESS);
    ASSERT_EQ(session.render(request, &lower_emptied, &error), CSK_SUCCESS) << error;
    double opacity = 0.0;
    for (size_t i = 3; i < lower_emptied.cloud.size(); i += 4) opacity += lower_emptied.cloud[i];
    EXPECT_EQ(opacity, 0.0) << "both maps empty: no cloud";
    ASSERT_EQ(update_map(session, uniform_map(120), kEveryMap), CSK_SUCCESS);
    ASSERT_EQ(session.render(request, &all_again, &error), CSK_SUCCESS) << error;
    EXPECT_EQ(all_again.color, reference_two.color) << "an update without a layer replaces every map";
    EXPECT_TRUE(session.log_messages().empty()) << session.log_messages().front().second;
}

// What a host can get wrong: a layer outside 1..4, a layer without a map of its own, a
// map_count outside 1..4. Refused with CSK_LOG_ID_WEATHER_NO_LAYER_MAP (or the setting's ID),
// the weather unchanged; the memory the maps take is reported.
TEST(Layers, LayerUpdatesWithoutAMapOfTheirOwnAreRefused) {
    gpu::ValidationCheck validation;
    csk_settings s{};
    csk_settings_default(CSK_PRESET_LOW, &s);
    const std::vector<uint8_t> texels = uniform_map(200);
    {
        host::CloudSession session(gpu::vulkan());
        std::string error;
        ASSERT_EQ(session.init(s, 1, &error), CSK_SUCCESS) << error; // one map
        EXPECT_EQ(update_map(session, texels, 1), CSK_SUCCESS) << "layer 1 reads map 1";
        for (int layer : {2, 4, 0, 5}) {
            EXPECT_EQ(update_map(session, texels, layer), CSK_ERROR_OUT_OF_RANGE) << layer;
            ASSERT_FALSE(session.log_messages().empty());
            EXPECT_EQ(session.log_messages().back().first, CSK_LOG_ID_WEATHER_NO_LAYER_MAP) << layer;
        }
        csk_weather_state state{};
        state.type = CSK_STRUCTURE_TYPE_WEATHER_STATE;
        ASSERT_EQ(csk_get_weather_state(session.context(), &state), CSK_SUCCESS);
        EXPECT_EQ(state.updates_staged, 1u) << "the refused updates staged nothing";
    }
    {
        host::CloudSession session(gpu::vulkan());
        std::string error;
        ASSERT_EQ(init_with_maps(session, s, 2, &error), CSK_SUCCESS) << error;
        EXPECT_EQ(update_map(session, texels, 2), CSK_SUCCESS);
        EXPECT_EQ(update_map(session, texels, 3), CSK_ERROR_OUT_OF_RANGE) << "layer 3 reads map 1 of 2";
        csk_memory_usage usage{};
        usage.type = CSK_STRUCTURE_TYPE_MEMORY_USAGE;
        ASSERT_EQ(csk_get_memory_usage(session.context(), &usage), CSK_SUCCESS);
        EXPECT_EQ(usage.gpu_weather_bytes, 2ull * 2 * kMapSize * kMapSize * 4 + 2ull * kMapSize * kMapSize * 4)
            << "two images of two maps, and the staging ring (frames_in_flight 1 + 1)";
        host::FrameResult result;
        EXPECT_EQ(session.render(gpu::small_request(32, 18), &result, &error), CSK_SUCCESS) << error;
    }
    for (uint32_t count : {5u, 64u}) {
        host::CloudSession session(gpu::vulkan());
        std::string error;
        EXPECT_EQ(init_with_maps(session, s, count, &error), CSK_ERROR_OUT_OF_RANGE) << count;
    }
    {
        // Both create-info extensions at once, and map_count 0 (a map per layer).
        host::CloudSession session(gpu::vulkan());
        std::string error;
        csk_vk_weather_map_create_info map{};
        map.type = CSK_STRUCTURE_TYPE_VK_WEATHER_MAP_CREATE_INFO;
        map.map_size = 256;
        csk_vk_layer_weather_create_info maps{};
        maps.type = CSK_STRUCTURE_TYPE_VK_LAYER_WEATHER_CREATE_INFO;
        maps.next = &map;
        ASSERT_EQ(session.init(s, 1, &error, [&](csk_vk_context_create_info& info) { info.next = &maps; }),
                  CSK_SUCCESS)
            << error;
        csk_memory_usage usage{};
        usage.type = CSK_STRUCTURE_TYPE_MEMORY_USAGE;
        ASSERT_EQ(csk_get_memory_usage(session.context(), &usage), CSK_SUCCESS);
        EXPECT_EQ(usage.gpu_weather_bytes, 2ull * CSK_MAX_CLOUD_LAYERS * 256 * 256 * 4);
        const std::vector<uint8_t> small(size_t(256) * 256 * 4, 0);
        csk_weather_layer target{};
        target.type = CSK_STRUCTURE_TYPE_WEATHER_LAYER;
        target.layer = 4;
        csk_weather_update update{};
        update.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
        update.next = &target;
        update.width = update.height = 256;
        update.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
        update.texels = small.data();
        update.data_bytes = small.size();
        EXPECT_EQ(csk_update_weather(session.context(), &update), CSK_SUCCESS);
        target.next = &map; // the layer struct extends nothing
        EXPECT_EQ(csk_update_weather(session.context(), &update), CSK_ERROR_INVALID_ARGUMENT);
        EXPECT_EQ(session.log_messages().back().first, CSK_LOG_ID_UNKNOWN_STRUCTURE);
    }
}

// ---- the layer shadow map (0.5.2) ----------------------------------------------------------

// CLOUDSKY_LAYER_SHADOW_MAP for the contexts made while it lives (lavapipe marches the decks
// above a point unless told otherwise: Context::layer_shadow_map).
struct LayerShadowMap {
    explicit LayerShadowMap(bool on) { setenv("CLOUDSKY_LAYER_SHADOW_MAP", on ? "on" : "off", 1); }
    ~LayerShadowMap() { unsetenv("CLOUDSKY_LAYER_SHADOW_MAP"); }
};

// The context's own messages but the INFO line of the environment override.
bool only_override_logged(const host::CloudSession& session) {
    for (const auto& message : session.log_messages())
        if (message.first != CSK_LOG_ID_ENVIRONMENT_OVERRIDE) return false;
    return true;
}

host::FrameResult render_layer_map(bool on, const csk_settings& settings, const host::FrameRequest& request,
                                   uint8_t coverage) {
    host::CloudSession session(gpu::vulkan());
    std::string error;
    host::FrameResult result;
    {
        LayerShadowMap map(on);
        EXPECT_EQ(session.init(settings, 1, &error), CSK_SUCCESS) << error;
    }
    give_uniform_weather(session, coverage);
    EXPECT_EQ(session.render(request, &result, &error), CSK_SUCCESS) << error;
    EXPECT_TRUE(only_override_logged(session)) << session.log_messages().back().second;
    return result;
}

double cloud_light(const host::FrameResult& r) {
    double light = 0.0;
    for (size_t i = 0; i < r.cloud.size(); i += 4) light += r.cloud[i] + r.cloud[i + 1] + r.cloud[i + 2];
    return light;
}

// Relative RMSE of the cloud images' premultiplied light (RGB).
double cloud_rel_rmse(const host::FrameResult& a, const host::FrameResult& b) {
    double diff = 0.0, norm = 0.0;
    for (size_t i = 0; i < a.cloud.size(); ++i) {
        if (i % 4 == 3) continue;
        diff += (double(a.cloud[i]) - b.cloud[i]) * (double(a.cloud[i]) - b.cloud[i]);
        norm += double(b.cloud[i]) * b.cloud[i];
    }
    return std::sqrt(diff / std::max(norm, 1e-30));
}

// The decks above a point read from the layer shadow map shadow the deck below as marching them
// does: under an overcast deck the lower deck keeps its opacity and loses its sunlight (all of
// the single-scattered sun), and the light it keeps with the octaves is the marched one's; three
// decks seen from between them render the marched image within a few per cent.
TEST(Layers, TheLayerShadowMapShadowsTheDecksBelowAsTheMarchDoes) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(48, 27);
    request.camera = {0.0, 2500.0, 0.0};
    request.pose.pitch_deg = -60.0;
    for (uint32_t octaves : {1u, 4u}) {
        csk_settings overcast = high();
        overcast.layer_bottom_m = 600.0f;
        overcast.layer_top_m = 1400.0f;
        overcast.ambient = 0.0f;
        overcast.aerial_perspective = CSK_TOGGLE_OFF;
        overcast.scattering_octaves = octaves;
        csk_settings lower = overcast;
        overcast.layer2_bottom_m = 4000.0f;
        overcast.layer2_top_m = 5000.0f;
        overcast.layer2_coverage = 4.0f;
        overcast.layer2_type = 0.5f;
        const host::FrameResult alone = render(lower, request, 200);
        const host::FrameResult marched = render_layer_map(false, overcast, request, 200);
        const host::FrameResult mapped = render_layer_map(true, overcast, request, 200);
        for (size_t i = 3; i < alone.cloud.size(); i += 4)
            ASSERT_EQ(alone.cloud[i], mapped.cloud[i]) << "the layer shadow map changed the opacity below";
        const double kept_marched = cloud_light(marched) / cloud_light(alone);
        const double kept_mapped = cloud_light(mapped) / cloud_light(alone);
        std::printf("%u octave(s): the lower deck keeps %.4f of its light with the layer shadow map, %.4f marched\n",
                    octaves, kept_mapped, kept_marched);
        if (octaves == 1) EXPECT_LT(kept_mapped, 0.01) << "the overcast above left the deck below sunlit";
        else EXPECT_NEAR(kept_mapped, kept_marched, 0.03) << "the map's shadow is not the marched one";
    }

    // Three decks (the METAR FEW012 SCT025 BKN080's altitudes) between the lower and the upper.
    csk_settings three = high();
    gpu::metar_three_decks(&three);
    host::FrameRequest between = gpu::small_request(64, 36);
    between.camera = {0.0, 2250.0, 0.0};
    between.pose.pitch_deg = -20.0;
    csk_settings truth{};
    csk_settings_default(CSK_PRESET_REFERENCE, &truth);
    truth.temporal_pattern = CSK_TEMPORAL_PATTERN_OFF;
    gpu::metar_three_decks(&truth);
    const host::FrameResult reference = render(truth, between, 140); // marched in full, every sample
    const host::FrameResult marched = render_layer_map(false, three, between, 140);
    const host::FrameResult mapped = render_layer_map(true, three, between, 140);
    const double error_mapped = cloud_rel_rmse(mapped, reference), error_marched = cloud_rel_rmse(marched, reference);
    std::printf("three decks from 2250 m, against `reference`: %.4f relative RMSE with the layer shadow map, %.4f "
                "marched (%.4f between them)\n",
                error_mapped, error_marched, cloud_rel_rmse(mapped, marched));
    EXPECT_NE(mapped.cloud, marched.cloud) << "the layer shadow map was not used";
    EXPECT_LT(error_mapped, 1.1 * error_marched) << "the layer shadow map is further from `reference` than the march";
}

// The map follows what the clouds are made of: emptying the upper deck's weather map, then
// filling it again, gives the lower deck its sunlight back and takes it away again on the very
// next frame (the map is made whole again after a weather update, not in turn).
TEST(Layers, TheLayerShadowMapFollowsAWeatherUpdateAtOnce) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(48, 27);
    request.camera = {0.0, 2500.0, 0.0};
    request.pose.pitch_deg = -60.0;
    csk_settings two = high();
    two.jitter = CSK_TOGGLE_OFF;
    two.layer_bottom_m = 600.0f;
    two.layer_top_m = 1400.0f;
    two.ambient = 0.0f;
    two.aerial_perspective = CSK_TOGGLE_OFF;
    two.scattering_octaves = 1;
    csk_settings lower = two;
    two.layer2_bottom_m = 4000.0f;
    two.layer2_top_m = 5000.0f;
    two.layer2_coverage = 4.0f;
    two.layer2_type = 0.5f;
    const double open_sky = cloud_light(render(lower, request, 200));

    host::CloudSession session(gpu::vulkan());
    std::string error;
    {
        LayerShadowMap map(true);
        ASSERT_EQ(init_with_maps(session, two, 2, &error), CSK_SUCCESS) << error;
    }
    ASSERT_EQ(update_map(session, uniform_map(200), kEveryMap), CSK_SUCCESS);
    host::FrameResult shadowed, emptied, filled;
    ASSERT_EQ(session.render(request, &shadowed, &error), CSK_SUCCESS) << error;
    request.reset_history = false; // the later frames continue the sequence: no reset makes the map again
    ASSERT_EQ(update_map(session, uniform_map(0), 2), CSK_SUCCESS);
    ASSERT_EQ(session.render(request, &emptied, &error), CSK_SUCCESS) << error;
    ASSERT_EQ(update_map(session, uniform_map(200), 2), CSK_SUCCESS);
    ASSERT_EQ(session.render(request, &filled, &error), CSK_SUCCESS) << error;
    std::printf("the lower deck's light under the upper deck: %.4f, emptied %.4f, filled again %.4f of the open sky's\n",
                cloud_light(shadowed) / open_sky, cloud_light(emptied) / open_sky, cloud_light(filled) / open_sky);
    EXPECT_LT(cloud_light(shadowed), 0.01 * open_sky);
    EXPECT_NEAR(cloud_light(emptied) / open_sky, 1.0, 0.01) << "the map kept the emptied deck's shadow";
    EXPECT_LT(cloud_light(filled), 0.01 * open_sky) << "the map missed the deck filled again";
    EXPECT_TRUE(only_override_logged(session)) << session.log_messages().back().second;
}

// The map is made whole again when a setting the clouds' density depends on changes, and only
// then: a change of the sun's radiance leaves it to its turns (one cascade every second frame).
// Its frames are timed as "cloud_shadow".
TEST(Layers, TheLayerShadowMapIsMadeAgainWhenTheCloudsChangeOnly) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(32, 18);
    request.camera = {0.0, 2500.0, 0.0};
    request.pose.pitch_deg = -60.0;
    csk_settings s = high();
    s.layer_bottom_m = 600.0f;
    s.layer_top_m = 1400.0f;
    s.layer2_bottom_m = 4000.0f;
    s.layer2_top_m = 5000.0f;
    s.layer2_coverage = 1.0f;
    s.layer2_type = 0.5f;
    host::CloudSession session(gpu::vulkan());
    std::string error;
    {
        LayerShadowMap map(true);
        ASSERT_EQ(session.init(s, 1, &error), CSK_SUCCESS) << error;
    }
    give_uniform_weather(session, 150);
    auto frame_updates_map = [&](const char* what) {
        host::FrameResult r;
        EXPECT_EQ(session.render(request, &r, &error), CSK_SUCCESS) << what << ": " << error;
        request.reset_history = false; // one sequence of frames
        return r.passes.count("cloud_shadow") != 0;
    };
    EXPECT_TRUE(frame_updates_map("first frame")) << "the first frame makes the map";
    EXPECT_FALSE(frame_updates_map("second frame")) << "every second frame updates a cascade";
    EXPECT_TRUE(frame_updates_map("third frame"));
    s.sun_intensity *= 0.5f;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    EXPECT_FALSE(frame_updates_map("after a change of the sun")) << "the sun's radiance is no part of the map";
    EXPECT_TRUE(frame_updates_map("fifth frame"));
    s.layer2_coverage = 2.0f;
    ASSERT_EQ(csk_set_settings(session.context(), &s), CSK_SUCCESS);
    EXPECT_TRUE(frame_updates_map("after a change of the upper deck")) << "a denser deck kept the old map";
    EXPECT_TRUE(only_override_logged(session)) << session.log_messages().back().second;
}

// A layer thinner than 2.5 km lengthens its vertical rays' steps less (step_angle_scale), one
// under 2 km not at all (0.5.6): a 360 m deck seen steeply from the ground, where `high`'s full
// scale (3) left one or two samples a crossing, renders as with step_angle_scale 1 (lavapipe:
// 0.0403 relative RMSE from `reference` both; 0.062 with the scale in proportion to the
// thickness, 0.5.4-0.5.5; 0.206 with the full scale, measured with 0.3's ambient levels),
// while a 2.5 km layer keeps the preset's full scale (its image differs from the unscaled one).
TEST(Layers, AThinDeckLengthensItsVerticalStepsLess) {
    gpu::ValidationCheck validation;
    host::FrameRequest request = gpu::small_request(48, 27);
    request.camera = {0.0, 0.0, 0.0};
    request.pose = {0.0, 65.0, 50.0};
    csk_settings deck = high();
    deck.jitter = CSK_TOGGLE_OFF; // one frame: each sample where its step's middle is
    deck.layer_bottom_m = 400.0f;
    deck.layer_top_m = 760.0f;
    csk_settings reference{};
    csk_settings_default(CSK_PRESET_REFERENCE, &reference);
    reference.layer_bottom_m = deck.layer_bottom_m;
    reference.layer_top_m = deck.layer_top_m;
    csk_settings unscaled = deck;
    unscaled.step_angle_scale = 1.0f;
    const host::FrameResult truth = render(reference, request, 150), a = render(deck, request, 150),
                            b = render(unscaled, request, 150);
    const double error = cloud_rel_rmse(a, truth), error_unscaled = cloud_rel_rmse(b, truth);
    std::printf("a 360 m deck from below: `high` %.4f, with step_angle_scale 1 %.4f relative RMSE from `reference`\n",
                error, error_unscaled);
    EXPECT_GT(cloud_light(truth), 0.0) << "the view shows the deck";
    EXPECT_LT(error, 0.10);
    EXPECT_LT(cloud_rel_rmse(a, b), 1e-4) << "the thin deck's vertical steps were lengthened";

    csk_settings thick = high();
    thick.jitter = CSK_TOGGLE_OFF;
    thick.layer_bottom_m = 400.0f;
    thick.layer_top_m = 2900.0f;
    csk_settings thick_unscaled = thick;
    thick_unscaled.step_angle_scale = 1.0f;
    const double thick_change = cloud_rel_rmse(render(thick, request, 150), render(thick_unscaled, request, 150));
    std::printf("a 2.5 km layer from below: %.4f relative RMSE between `high` and step_angle_scale 1\n", thick_change);
    EXPECT_GT(thick_change, 1e-3) << "a 2.5 km layer's vertical steps lost the preset's scale";
}

} // namespace
