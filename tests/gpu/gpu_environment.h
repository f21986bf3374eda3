// One Vulkan device for every GPU test (lavapipe on CI), with the Khronos validation
// layer and its synchronization validation on. Any validation message fails the test
// that caused it (see ValidationCheck).
#pragma once

#include "host/cloud_session.h"
#include "host/headless_vulkan.h"

#include <gtest/gtest.h>

#include <functional>
#include <vector>

namespace gpu {

host::HeadlessVulkan& vulkan();

// A session with the default settings, created once (noise generation is the slow part on
// lavapipe). Tests that change its settings restore them with SettingsGuard.
host::CloudSession& shared_session();

// Runs `release` at the end of the test program, before the device goes (for sessions a
// test file keeps across its tests).
void at_teardown(std::function<void()> release);

// Restores the shared session's settings on scope exit.
class SettingsGuard {
  public:
    explicit SettingsGuard(host::CloudSession& session);
    ~SettingsGuard();

  private:
    host::CloudSession& session_;
    csk_settings saved_{};
};

// Fails the current test when validation messages appeared since construction.
class ValidationCheck {
  public:
    ValidationCheck();
    ~ValidationCheck();

  private:
    size_t before_;
};

// Gives the session's context a whole weather map of `size`² RGBA8 texels (csk_update_weather).
void upload_weather(host::CloudSession& session, const std::vector<uint8_t>& texels, uint32_t size);

// A small default frame request (the sim's default view at a test resolution).
host::FrameRequest small_request(uint32_t width = 96, uint32_t height = 54);

// The three decks of the METAR FEW012 SCT025 BKN080 as bench's high_3_layers has them (400-760 m
// cumulus as the first layer, 800-2050 m cumulus, 2450-4300 m stratocumulus), into `s`'s layer
// fields; its other fields are left as they are.
void metar_three_decks(csk_settings* s);

} // namespace gpu
