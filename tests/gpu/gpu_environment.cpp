#include "gpu_environment.h"

#include <cstdio>
#include <memory>
#include <vector>

namespace gpu {
namespace {

std::unique_ptr<host::HeadlessVulkan> g_vulkan;
std::unique_ptr<host::CloudSession> g_session;
std::vector<std::function<void()>> g_teardown;

class Environment : public ::testing::Environment {
  public:
    void SetUp() override {
        g_vulkan = std::make_unique<host::HeadlessVulkan>();
        host::VulkanOptions options;
        options.validation = true;
        options.synchronization = true;
        std::string error;
        if (!g_vulkan->init(options, &error)) {
            std::fprintf(stderr, "GPU tests need a Vulkan device with validation layers: %s\n", error.c_str());
            std::exit(1); // a missing device is a failure, never a skip
        }
        std::printf("GPU tests on %s (%s)\n", g_vulkan->properties().deviceName,
                    g_vulkan->driver_description().c_str());
    }
    void TearDown() override {
        for (auto& release : g_teardown) release();
        g_teardown.clear();
        g_session.reset();
        g_vulkan.reset();
    }
};

} // namespace

host::HeadlessVulkan& vulkan() { return *g_vulkan; }

void at_teardown(std::function<void()> release) { g_teardown.push_back(std::move(release)); }

host::CloudSession& shared_session() {
    if (!g_session) {
        g_session = std::make_unique<host::CloudSession>(*g_vulkan);
        csk_settings settings{};
        csk_settings_default(CSK_PRESET_HIGH, &settings);
        std::string error;
        if (g_session->init(settings, 2, &error) != CSK_SUCCESS) {
            ADD_FAILURE() << "shared session: " << error;
        }
    }
    return *g_session;
}

SettingsGuard::SettingsGuard(host::CloudSession& session) : session_(session) {
    csk_get_settings(session_.context(), &saved_);
}

SettingsGuard::~SettingsGuard() {
    csk_set_settings(session_.context(), &saved_);
}

ValidationCheck::ValidationCheck() : before_(g_vulkan->validation_messages().size()) {}

ValidationCheck::~ValidationCheck() {
    const auto& messages = g_vulkan->validation_messages();
    for (size_t i = before_; i < messages.size(); ++i) ADD_FAILURE() << "validation: " << messages[i];
}

void upload_weather(host::CloudSession& session, const std::vector<uint8_t>& texels, uint32_t size) {
    csk_weather_update update{};
    update.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
    update.width = update.height = size;
    update.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
    update.texels = texels.data();
    update.data_bytes = texels.size();
    EXPECT_EQ(csk_update_weather(session.context(), &update), CSK_SUCCESS);
}

host::FrameRequest small_request(uint32_t width, uint32_t height) {
    host::FrameRequest r;
    r.width = width;
    r.height = height;
    r.camera = {0.0, 350.0, 0.0};
    r.pose = {0.0, 8.0, 60.0};
    r.sun_azimuth_deg = 35.0;
    r.sun_elevation_deg = 25.0;
    return r;
}

void metar_three_decks(csk_settings* s) {
    s->layer_bottom_m = 400.0f;
    s->layer_top_m = 760.0f;
    s->layer2_bottom_m = 800.0f;
    s->layer2_top_m = 2050.0f;
    s->layer2_coverage = 1.0f;
    s->layer2_type = 1.0f;
    s->layer3_bottom_m = 2450.0f;
    s->layer3_top_m = 4300.0f;
    s->layer3_coverage = 1.0f;
    s->layer3_type = 0.5f;
}

} // namespace gpu

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    ::testing::AddGlobalTestEnvironment(new gpu::Environment);
    return RUN_ALL_TESTS();
}
