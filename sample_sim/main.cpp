// cloudsky-sim: the sample flight-simulator host. This version renders headless: it flies
// the camera for --frames frames over a scene (the embedded default, a glTF file, or none:
// the planet's ground only) under the embedded default weather, writes the last frame and
// prints per-pass GPU times.
#include "cli.h"
#include "weather_io.h"
#include "image_io.h"

#include "host/camera.h"
#include "host/cloud_session.h"
#include "host/headless_vulkan.h"
#include "scene/scene.h"
#include "scene/scene_renderer.h"
#include "flight/flight.h"
#include "flight/flight_model.h"
#include "window/panel.h"
#include "window/tone_map.h"
#include "window/window.h"

#include <GLFW/glfw3.h>

#include <cloudsky/cloudsky_reference.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

namespace {

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitBadArguments = 2;

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool ends_with(const std::string& s, const char* suffix) {
    const size_t n = std::strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

int fail(const std::string& message) {
    std::fprintf(stderr, "cloudsky-sim: %s\n", message.c_str());
    return kExitRuntime;
}

bool write_outputs(const sim::Options& options, const host::FrameResult& result, std::string* error) {
    for (const auto& path : options.outputs) {
        const bool ok = ends_with(path, ".exr")
                            ? sim::write_exr(path, result.width, result.height, result.color, result.cloud,
                                             result.depth, error)
                            : sim::write_png(path, result.width, result.height, result.color, options.exposure, error);
        if (!ok) return false;
        std::printf("wrote %s\n", path.c_str());
    }
    return true;
}

// --out-sequence: frame by frame (each read back and written as DIR/frame_NNNNN.png), the
// same flight and the same history as one render of all frames; a progress line on the
// terminal once it runs longer than two seconds.
bool render_sequence(host::CloudSession& session, const sim::Options& options, host::FrameResult* last,
                     std::string* error) {
    std::error_code ec;
    std::filesystem::create_directories(options.out_sequence, ec);
    if (ec) {
        *error = "--out-sequence " + options.out_sequence + ": " + ec.message();
        return false;
    }
    const host::FrameRequest& whole = options.request;
    std::map<std::string, host::PassStats> passes;
    std::vector<double> frame_ms;
    const auto start = std::chrono::steady_clock::now();
    double next_report = 2.0;
    for (uint32_t k = 0; k < whole.frames; ++k) {
        host::FrameRequest one = whole;
        one.frames = 1;
        one.reset_history = k == 0;
        one.time_s = whole.time_s + double(k) / whole.fps;
        // Frame k of the whole run: its camera, from the flight or the velocity.
        std::array<double, 3> camera{};
        host::CameraPose pose;
        host::describe_frame(whole, k, &camera, &pose);
        one.path = nullptr;
        one.camera = camera;
        one.pose = pose;
        one.velocity = {0.0, 0.0, 0.0};
        if (session.render(one, last, error) != CSK_SUCCESS) return false;
        for (const auto& [name, stats] : last->passes)
            passes[name].gpu_ms.insert(passes[name].gpu_ms.end(), stats.gpu_ms.begin(), stats.gpu_ms.end());
        frame_ms.insert(frame_ms.end(), last->frame_gpu_ms.begin(), last->frame_gpu_ms.end());
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05u.png", k);
        if (!sim::write_png(options.out_sequence + name, last->width, last->height, last->color, options.exposure,
                            error))
            return false;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (elapsed >= next_report || (k + 1 == whole.frames && elapsed >= 2.0)) {
            std::fprintf(stderr, "\rcloudsky-sim: frame %u/%u (%.1f frames/s)%s", k + 1, whole.frames,
                         double(k + 1) / elapsed, k + 1 == whole.frames ? "\n" : "");
            std::fflush(stderr);
            next_report = elapsed + 0.5;
        }
    }
    last->passes = std::move(passes);
    last->frame_gpu_ms = std::move(frame_ms);
    std::printf("wrote %u frames to %s\n", whole.frames, options.out_sequence.c_str());
    return true;
}

// The passes shown live: not the generation that runs once (noise, default weather, the
// sky's shared tables), whose newest time would stay on screen for the whole flight.
bool per_frame_pass(const std::string& name) {
    return name != "noise" && name != "weather" && name != "sky_tables";
}

// Where the scene draws the pilot's aircraft (DrawCamera's vehicle fields).
struct VehicleView {
    scene::DrawCamera::Vehicle draw = scene::DrawCamera::Vehicle::Static;
    std::array<double, 3> position{0.0, 0.0, 0.0};
    std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
};

// The windowed run: the same frames as headless (host::CloudSession, one frame per call, the
// frames staying in flight across calls), tone mapped with --exposure (as the PNG) and copied
// into the swapchain after cloudsky's passes.
// The camera follows --flight (time advancing 1/fps per frame, as headless) or the pilot.
bool run_window(sim::Window& window, host::HeadlessVulkan& vulkan, host::CloudSession& session,
                const sim::Options& options, VehicleView* vehicle, host::FrameResult* last, std::string* error) {
    GLFWwindow* w = window.handle();
    sim::Panel panel;
    std::string panel_error;
    if (!panel.init(window, vulkan, &panel_error))
        std::fprintf(stderr, "cloudsky-sim: no tuning panel: %s\n", panel_error.c_str());
    sim::ToneMap tone_map;
    if (!tone_map.init(vulkan, error)) return false;
    sim::PanelView sun;
    sun.sun_azimuth_deg = options.request.sun_azimuth_deg;
    sun.sun_elevation_deg = options.request.sun_elevation_deg;
    std::map<std::string, double> newest; // per-pass GPU ms of the newest timed frame
    const bool scripted = bool(options.request.path);
    const uint32_t frames = options.frames_given || scripted ? options.request.frames : UINT32_MAX;
    sim::AircraftState aircraft;
    aircraft.position = options.request.camera;
    aircraft.yaw_deg = options.request.pose.yaw_deg;
    aircraft.pitch_deg = options.request.pose.pitch_deg;
    sim::CameraMode mode = sim::CameraMode(options.view);
    std::array<double, 3> free_position = aircraft.position;
    host::CameraPose free_pose = options.request.pose;
    bool camera_key = false, screenshot_key = false;
    uint32_t screenshots = 0;
    double sim_time = 0.0, last_title = 0.0;
    auto previous = std::chrono::steady_clock::now();
    std::map<std::string, host::PassStats> passes;
    std::vector<double> frame_ms;
    for (uint32_t k = 0; k < frames; ++k) {
        glfwPollEvents();
        if (window.should_close() || glfwGetKey(w, GLFW_KEY_ESCAPE) == GLFW_PRESS) break;
        const auto now = std::chrono::steady_clock::now();
        const double dt = scripted ? 1.0 / options.request.fps : std::chrono::duration<double>(now - previous).count();
        previous = now;
        // A resize (or a minimised window) recreates the swapchain; the view follows the size.
        uint32_t fw = 0, fh = 0;
        window.framebuffer_size(&fw, &fh);
        if (fw == 0 || fh == 0) {
            glfwWaitEvents();
            --k;
            continue;
        }
        if (fw != window.swapchain_width() || fh != window.swapchain_height()) {
            vkDeviceWaitIdle(vulkan.device());
            if (!window.create_swapchain(vulkan, options.vsync, error)) return false;
        }
        // The panel first: what it changes applies to this frame.
        const char* mode_names[] = {"cockpit", "chase", "free"};
        char status[160];
        if (scripted)
            std::snprintf(status, sizeof status, "scripted flight  t = %.2f s", sim_time);
        else
            std::snprintf(status, sizeof status, "pilot  %s camera  %.0f m  %.0f m/s  throttle %.0f%%",
                          mode_names[int(mode)], aircraft.position[1], aircraft.speed_mps, aircraft.throttle * 100.0);
        panel.build(session.context(), newest, frame_ms.empty() ? 0.0 : frame_ms.back(), &sun, status);
        // The pilot (or the free camera) when no flight is scripted.
        host::FrameRequest one = options.request;
        one.sun_azimuth_deg = sun.sun_azimuth_deg;
        one.sun_elevation_deg = sun.sun_elevation_deg;
        one.path = nullptr;
        one.frames = 1;
        one.width = window.swapchain_width();
        one.height = window.swapchain_height();
        one.reset_history = k == 0;
        one.time_s = options.request.time_s + sim_time;
        if (scripted) {
            host::describe_frame(options.request, k, &one.camera, &one.pose);
        } else {
            const bool typing = panel.wants_keyboard(); // keys go to the panel's fields then
            auto key = [&](int code) { return !typing && glfwGetKey(w, code) == GLFW_PRESS ? 1.0 : 0.0; };
            const bool c_down = key(GLFW_KEY_C) > 0.0;
            if (c_down && !camera_key) mode = sim::CameraMode((int(mode) + 1) % 3);
            camera_key = c_down;
            sim::Controls controls;
            controls.throttle = key(GLFW_KEY_W) - key(GLFW_KEY_S);
            controls.pitch = key(GLFW_KEY_DOWN) - key(GLFW_KEY_UP); // stick back: nose up
            controls.roll = key(GLFW_KEY_RIGHT) - key(GLFW_KEY_LEFT);
            controls.yaw = key(GLFW_KEY_D) - key(GLFW_KEY_A);
            GLFWgamepadstate pad;
            if (glfwJoystickIsGamepad(GLFW_JOYSTICK_1) && glfwGetGamepadState(GLFW_JOYSTICK_1, &pad)) {
                controls.roll += pad.axes[GLFW_GAMEPAD_AXIS_LEFT_X];
                controls.pitch += pad.axes[GLFW_GAMEPAD_AXIS_LEFT_Y];
                controls.yaw += pad.axes[GLFW_GAMEPAD_AXIS_RIGHT_X];
                controls.throttle += pad.axes[GLFW_GAMEPAD_AXIS_RIGHT_TRIGGER] - pad.axes[GLFW_GAMEPAD_AXIS_LEFT_TRIGGER];
            }
            if (mode == sim::CameraMode::Free) {
                // The free camera flies by itself; the aircraft keeps its course.
                free_pose.yaw_deg += controls.yaw * 40.0 * dt;
                free_pose.pitch_deg = std::clamp(free_pose.pitch_deg - controls.pitch * 30.0 * dt, -89.0, 89.0);
                const auto f = host::direction_from_angles(free_pose.yaw_deg, free_pose.pitch_deg);
                for (int c = 0; c < 3; ++c) free_position[size_t(c)] += f[size_t(c)] * controls.throttle * 300.0 * dt;
                sim::step_aircraft(&aircraft, sim::Controls{}, dt);
                one.camera = free_position;
                one.pose = free_pose;
            } else {
                sim::step_aircraft(&aircraft, controls, dt);
                sim::camera_for(aircraft, mode, &one.camera, &one.pose);
                free_position = one.camera;
                free_pose = one.pose;
            }
            // The aircraft is drawn where the pilot flies it, except from its own cockpit.
            vehicle->draw = mode == sim::CameraMode::Cockpit ? scene::DrawCamera::Vehicle::Hidden
                                                              : scene::DrawCamera::Vehicle::Posed;
            vehicle->position = aircraft.position;
            host::CameraPose attitude;
            attitude.yaw_deg = aircraft.yaw_deg;
            attitude.pitch_deg = aircraft.pitch_deg;
            attitude.roll_deg = aircraft.roll_deg;
            double right[3], up[3], forward[3];
            host::camera_basis(attitude, right, up, forward);
            for (int c = 0; c < 3; ++c) { // columns: the aircraft's +X, +Y, +Z (its tail) in the world
                vehicle->rotation[size_t(c)] = right[c];
                vehicle->rotation[size_t(3 + c)] = up[c];
                vehicle->rotation[size_t(6 + c)] = -forward[c];
            }
            one.pose.fov_y_deg = options.request.pose.fov_y_deg;
        }
        sim_time += dt;
        const bool shot = glfwGetKey(w, GLFW_KEY_F12) == GLFW_PRESS && !screenshot_key;
        screenshot_key = glfwGetKey(w, GLFW_KEY_F12) == GLFW_PRESS;
        const bool final_frame = k + 1 == frames;
        one.finish = final_frame || shot; // read back the frame (and wait for the GPU) only then
        one.read_back = one.finish;

        session.wait_for_next_slot();
        const uint32_t slot = session.next_slot();
        uint32_t image = 0;
        VkResult r = window.acquire(vulkan, slot, &image);
        if (r == VK_ERROR_OUT_OF_DATE_KHR) {
            vkDeviceWaitIdle(vulkan.device());
            if (!window.create_swapchain(vulkan, options.vsync, error)) return false;
            --k;
            continue;
        }
        if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR) {
            *error = "vkAcquireNextImageKHR failed (VkResult " + std::to_string(int(r)) + ")";
            return false;
        }
        one.wait_semaphore = window.acquired(slot);
        one.wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
        one.signal_semaphore = window.rendered(image);
        one.after_frame = [&window, &panel, &tone_map, &options, image](uint32_t, VkCommandBuffer cmd,
                                                                        const host::HostImage& color,
                                                                        VkImageLayout layout, std::string* e) {
            const VkFormat f = window.format();
            const bool srgb_swapchain = f == VK_FORMAT_B8G8R8A8_SRGB || f == VK_FORMAT_R8G8B8A8_SRGB;
            if (!tone_map.record(cmd, color, layout, float(options.exposure), !srgb_swapchain, e)) return false;
            window.record_copy(cmd, tone_map.output(), VK_IMAGE_LAYOUT_GENERAL, image, panel.active());
            if (panel.active()) panel.record(cmd, window, image);
            return true;
        };
        if (session.render(one, last, error) != CSK_SUCCESS) return false;
        for (const auto& [name, stats] : last->passes) {
            passes[name].gpu_ms.insert(passes[name].gpu_ms.end(), stats.gpu_ms.begin(), stats.gpu_ms.end());
            if (!stats.gpu_ms.empty() && per_frame_pass(name)) newest[name] = stats.gpu_ms.back();
        }
        frame_ms.insert(frame_ms.end(), last->frame_gpu_ms.begin(), last->frame_gpu_ms.end());
        r = window.present(vulkan, image);
        if (r != VK_SUCCESS && r != VK_SUBOPTIMAL_KHR && r != VK_ERROR_OUT_OF_DATE_KHR) {
            *error = "vkQueuePresentKHR failed (VkResult " + std::to_string(int(r)) + ")";
            return false;
        }
        if (shot && !final_frame) {
            sim::Options shot_options = options;
            char name[64];
            std::snprintf(name, sizeof name, "cloudsky-screenshot-%03u", screenshots++);
            shot_options.outputs = {std::string(name) + ".png", std::string(name) + ".exr"};
            if (!write_outputs(shot_options, *last, error)) return false;
        }
        // The title bar: per-pass GPU times of the newest frames, twice a second.
        const double elapsed = std::chrono::duration<double>(now.time_since_epoch()).count();
        if (elapsed - last_title > 0.5 && !frame_ms.empty()) {
            std::string title = "cloudsky-sim";
            for (const auto& [name, stats] : passes)
                if (!stats.gpu_ms.empty() && per_frame_pass(name)) {
                    char part[64];
                    std::snprintf(part, sizeof part, "  %s %.2f ms", name.c_str(), stats.gpu_ms.back());
                    title += part;
                }
            char part[64];
            std::snprintf(part, sizeof part, "  |  %.0f frames/s", dt > 0.0 ? 1.0 / dt : 0.0);
            glfwSetWindowTitle(w, (title + part).c_str());
            last_title = elapsed;
        }
    }
    // The last presented frame is the one read back (--out): wait for it if the loop ended
    // early (window closed).
    vkDeviceWaitIdle(vulkan.device());
    panel.destroy(vulkan);
    tone_map.destroy();
    last->passes = std::move(passes);
    last->frame_gpu_ms = std::move(frame_ms);
    return true;
}

// The reference renderer's options of the command line, with the weather of --weather or
// --metar (as the GPU run uploads it) in `host_weather`, and the lighting terms and models of
// --reference-terms and --reference-column-* in `lighting`, chained before the weather.
csk_reference_options reference_options(const sim::Options& options, const std::vector<uint8_t>& weather_texels,
                                        csk_reference_weather* host_weather, csk_reference_lighting* lighting) {
    csk_reference_options reference{};
    reference.threads = options.threads;
    reference.step_m = options.reference_step_m;
    reference.light_step_m = options.reference_light_step_m;
    if (!weather_texels.empty()) {
        *host_weather = csk_reference_weather{};
        host_weather->type = CSK_STRUCTURE_TYPE_REFERENCE_WEATHER;
        host_weather->map_size = sim::kWeatherMapSize;
        host_weather->texels = weather_texels.data();
        host_weather->drift = options.weather_drift;
        reference.next = host_weather;
    }
    *lighting = csk_reference_lighting{};
    lighting->type = CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING;
    lighting->next = reference.next;
    lighting->terms = options.reference_terms;
    lighting->column_incidence = options.reference_column_incidence;
    lighting->column_sky_dimming = options.reference_column_sky_dimming;
    reference.next = lighting;
    return reference;
}

// --export-density: the density at the voxel centres of the box, as a Mitsuba 3 grid volume
// (.vol, version 3: "VOL", 3, encoding 1 = float32, x/y/z resolution, 1 channel, the box's
// bounds, then the values with x fastest). Written slab by slab, so memory stays small.
int export_density(const sim::Options& options, const std::vector<uint8_t>& weather_texels) {
    const auto& request = options.request;
    const auto& box = options.export_box;
    std::array<double, 3> camera{};
    host::CameraPose pose;
    const csk_frame frame = host::describe_frame(request, request.frames - 1, &camera, &pose);
    std::array<int64_t, 3> n{};
    for (size_t k = 0; k < 3; ++k) n[k] = std::max<int64_t>(1, int64_t(std::ceil((box[k + 3] - box[k]) / options.export_voxel_m)));
    if (n[0] * n[1] * n[2] > (int64_t(1) << 30))
        return fail("--export-density: " + std::to_string(n[0]) + "x" + std::to_string(n[1]) + "x" +
                    std::to_string(n[2]) + " voxels is more than 2^30; use a larger --voxel or a smaller --box");
    std::ofstream file(options.export_density, std::ios::binary);
    if (!file) return fail("cannot write " + options.export_density);
    auto put_i32 = [&](int32_t v) { file.write(reinterpret_cast<const char*>(&v), 4); };
    auto put_f32 = [&](float v) { file.write(reinterpret_cast<const char*>(&v), 4); };
    file.write("VOL\x03", 4);
    put_i32(1);
    for (int64_t v : n) put_i32(int32_t(v));
    put_i32(1);
    for (double b : box) put_f32(float(b));
    csk_reference_weather host_weather{};
    csk_reference_lighting lighting{};
    const csk_reference_options reference = reference_options(options, weather_texels, &host_weather, &lighting);
    std::vector<double> points(size_t(n[0] * n[1]) * 3);
    std::vector<float> density(size_t(n[0] * n[1]));
    double max_density = 0.0, sum = 0.0;
    const auto start = std::chrono::steady_clock::now();
    for (int64_t z = 0; z < n[2]; ++z) {
        for (int64_t y = 0; y < n[1]; ++y)
            for (int64_t x = 0; x < n[0]; ++x) {
                const size_t i = size_t(y * n[0] + x) * 3;
                const int64_t index[3] = {x, y, z};
                for (size_t k = 0; k < 3; ++k)
                    points[i + k] = box[k] + (box[k + 3] - box[k]) * (double(index[k]) + 0.5) / double(n[k]);
            }
        if (csk_reference_sample_density(&options.settings, &frame, &reference, uint64_t(density.size()),
                                         points.data(), density.data()) != CSK_SUCCESS) {
            std::fprintf(stderr, "cloudsky-sim: --export-density: %s\n", csk_reference_last_error());
            return kExitBadArguments;
        }
        for (float d : density) {
            max_density = std::max(max_density, double(d));
            sum += d;
        }
        file.write(reinterpret_cast<const char*>(density.data()), std::streamsize(density.size() * sizeof(float)));
    }
    if (!file) return fail("cannot write " + options.export_density);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("density: %lldx%lldx%lld voxels of %.3g m, max %.4f, mean %.5f (extinction = %.4g/m x density), "
                "%.2f s -> %s\n",
                (long long)n[0], (long long)n[1], (long long)n[2], options.export_voxel_m, max_density,
                sum / double(n[0] * n[1] * n[2]), double(options.settings.absorption), seconds,
                options.export_density.c_str());
    return kExitOk;
}

// --reference: the last frame on the CPU, same camera, same weather, same outputs.
int render_reference(const sim::Options& options, const std::vector<uint8_t>& weather_texels) {
    const auto& request = options.request;
    std::array<double, 3> camera{};
    host::CameraPose pose;
    const csk_frame frame = host::describe_frame(request, request.frames - 1, &camera, &pose);
    host::FrameResult result;
    result.width = request.width;
    result.height = request.height;
    result.color.resize(size_t(request.width) * request.height * 4);
    result.cloud.resize(result.color.size());
    csk_reference_weather host_weather{};
    csk_reference_lighting lighting{};
    const csk_reference_options reference = reference_options(options, weather_texels, &host_weather, &lighting);
    const auto start = std::chrono::steady_clock::now();
    const csk_result r = csk_reference_render(&options.settings, &frame, request.width, request.height, &reference,
                                              result.color.data(), result.cloud.data());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r != CSK_SUCCESS) {
        std::fprintf(stderr, "cloudsky-sim: --reference: %s\n", csk_reference_last_error());
        return r == CSK_ERROR_OUT_OF_RANGE || r == CSK_ERROR_INVALID_ARGUMENT || r == CSK_ERROR_SIZE_MISMATCH
                   ? kExitBadArguments
                   : kExitRuntime;
    }
    host::FrameRequest last = request;
    last.pose = pose;
    result.depth = host::ground_depth(last, camera, options.settings.planet_radius_m);
    std::string error;
    if (!write_outputs(options, result, &error)) return fail(error);
    std::printf("reference (CPU, double precision): %ux%u in %.2f s wall time\n", request.width, request.height,
                seconds);
    if (!options.stats_path.empty()) {
        nlohmann::json stats = {{"device", "cpu-reference"}, {"width", request.width}, {"height", request.height},
                                {"preset", options.preset_name}, {"cpu_seconds_wall", seconds}};
        std::ofstream file(options.stats_path);
        file << stats.dump(2) << "\n";
        if (!file) return fail("cannot write " + options.stats_path);
    }
    return kExitOk;
}

} // namespace

int main(int argc, char** argv) {
    sim::Options options;
    std::string error;
    if (sim::parse_command_line(argc, argv, &options, &error) != sim::ParseStatus::Ok) {
        std::fprintf(stderr, "cloudsky-sim: %s\n", error.c_str());
        return kExitBadArguments;
    }
    if (options.help) {
        std::fputs(sim::usage_text().c_str(), stdout);
        return kExitOk;
    }
    if (options.list_presets || options.list_params) {
        if (options.list_presets) std::fputs(sim::presets_text().c_str(), stdout);
        if (options.list_params) std::fputs(sim::params_text().c_str(), stdout);
        return kExitOk;
    }

    // A scripted flight drives the camera of every frame (the same code headless and, later,
    // windowed). Without --frames it is rendered whole.
    sim::Flight flight;
    if (!options.flight.empty()) {
        const bool ok = options.flight == "default" ? sim::parse_flight(sim::default_flight_json(), &flight, &error)
                                                    : sim::load_flight(options.flight, &flight, &error);
        if (!ok) {
            std::fprintf(stderr, "cloudsky-sim: --flight %s\n", error.c_str());
            return kExitBadArguments;
        }
        options.request.pose.fov_y_deg = flight.fov_deg;
        options.request.path = [&flight](double t, std::array<double, 3>* camera, host::CameraPose* pose) {
            const sim::FlightPose p = sim::sample_flight(flight, t);
            *camera = p.position;
            *pose = p.pose;
        };
        if (!options.frames_given)
            options.request.frames = uint32_t(std::min(1e6, std::floor(flight.duration() * options.request.fps))) + 1;
    }

    // The weather map: a file, a METAR report (parsed with the arguments), or the seed's own.
    std::vector<uint8_t> weather_texels = options.metar_texels;
    if (options.weather != "default" &&
        !sim::load_weather_image(options.weather, sim::kWeatherMapSize, &weather_texels, &error)) {
        std::fprintf(stderr, "cloudsky-sim: --weather %s\n", error.c_str());
        return kExitBadArguments;
    }

    if (!options.export_density.empty()) {
        if (!options.export_box_given) {
            std::fprintf(stderr, "cloudsky-sim: --export-density needs --box X0,Y0,Z0,X1,Y1,Z1\n");
            return kExitBadArguments;
        }
        return export_density(options, weather_texels);
    }
    if (options.reference) {
        if (weather_texels.empty() && options.weather_drift != 0.0f) {
            std::fprintf(stderr, "cloudsky-sim: --reference moves only a given weather map: --weather-drift needs "
                                 "--weather or --metar there\n");
            return kExitBadArguments;
        }
        if (options.scene != "none" && options.scene != "default")
            std::fprintf(stderr, "cloudsky-sim: --reference draws no scene geometry; %s is not loaded\n",
                         options.scene.c_str());
        return render_reference(options, weather_texels);
    }

    // The scene first: a file that does not load is bad input (exit status 2), found before
    // any GPU work.
    scene::Scene scene;
    if (options.scene == "default") {
        scene = scene::default_scene();
    } else if (options.scene != "none") {
        if (!scene::load_gltf(options.scene, &scene, &error)) {
            std::fprintf(stderr, "cloudsky-sim: --scene %s\n", error.c_str());
            return kExitBadArguments;
        }
    }
    scene::place_scene(&scene, options.scene_scale, options.scene_on_ground, options.scene_offset);


    // Windowed: the window first (no display is bad input: exit status 2), then a device that
    // can present to it. Everything after that is shared with the headless run.
    sim::Window window;
    if (!options.headless && !options.reference) {
        bool no_display = false;
        if (!window.open(options.request.width, options.request.height, "cloudsky-sim", &no_display, &error)) {
            std::fprintf(stderr, "cloudsky-sim: %s%s\n", error.c_str(),
                         no_display ? "; pass --headless to render without a window" : "");
            return no_display ? kExitBadArguments : kExitRuntime;
        }
    }

    host::VulkanOptions vulkan_options;
    if (!options.headless) window.add_to(&vulkan_options);
    const char* env_validation = std::getenv("CSK_VALIDATION");
    vulkan_options.validation = options.validation || (env_validation && std::strcmp(env_validation, "1") == 0);
    vulkan_options.synchronization = vulkan_options.validation;
    vulkan_options.device_filter = options.device_filter;
    host::HeadlessVulkan vulkan;
    if (!vulkan.init(vulkan_options, &error)) return fail("Vulkan setup failed: " + error);
    if (!options.headless && !window.create_swapchain(vulkan, options.vsync, &error)) return fail(error);

    host::FrameResult result;
    csk_memory_usage memory{};
    double prepare_wall_ms = 0.0;
    {
        scene::SceneRenderer renderer;
        // The pilot's aircraft in the windowed sample (run_window sets it; headless: static).
        VehicleView vehicle;
        host::CloudSession* shadow_session = nullptr; // set below when the scene is lit through cloud shadows
        if (options.scene != "none") {
            if (!renderer.init(vulkan, scene, options.request.color_format, VK_FORMAT_D32_SFLOAT, &error))
                return fail("scene renderer: " + error);
            // The scene's depth is reversed Z (the frames' projection too): exact to any distance.
            options.request.reversed_z = true;
            const host::FrameRequest& request = options.request;
            const csk_settings& settings = options.settings;
            options.request.draw_scene = [&renderer, &request, &settings, &vehicle, &shadow_session](VkCommandBuffer cmd,
                                                                          const host::HostImage& color,
                                                                          const host::HostImage& depth,
                                                                          const std::array<double, 3>& camera,
                                                                          const host::CameraPose& pose,
                                                                          std::string* draw_error) {
                scene::DrawCamera c;
                c.position = camera;
                c.view = host::view_matrix(pose);
                c.projection = host::projection_matrix(pose, double(request.width) / double(request.height), true);
                const auto sun = host::direction_from_angles(request.sun_azimuth_deg, request.sun_elevation_deg);
                c.sun = {float(sun[0]), float(sun[1]), float(sun[2])};
                c.sun_radiance = settings.sun_intensity;
                c.ambient = settings.ambient;
                c.vehicle = vehicle.draw;
                c.vehicle_position = vehicle.position;
                c.vehicle_rotation = vehicle.rotation;
                // The map cloudsky's last frame left, for this camera (ready from the second frame).
                csk_vk_cloud_shadow shadow{};
                if (shadow_session && csk_vk_view_get_cloud_shadow(shadow_session->view(), camera.data(), &shadow) ==
                                          CSK_SUCCESS)
                    c.cloud_shadow = &shadow;
                return renderer.record(cmd, color, depth, c, draw_error);
            };
        }
        host::CloudSession session(vulkan);
        if (options.cloud_shadows) {
            csk_vk_cloud_shadow_create_info shadow{};
            shadow.type = CSK_STRUCTURE_TYPE_VK_CLOUD_SHADOW_CREATE_INFO;
            session.enable_cloud_shadow(shadow); // the defaults: 3 cascades of 512^2 to 160 km
            shadow_session = &session;
        }
        if (session.init(options.settings, options.frames_in_flight, &error) != CSK_SUCCESS) return fail(error);
        if (!weather_texels.empty()) {
            csk_weather_update update{};
            update.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
            update.width = update.height = sim::kWeatherMapSize;
            update.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
            update.texels = weather_texels.data();
            update.data_bytes = weather_texels.size();
            const csk_result r = csk_update_weather(session.context(), &update);
            if (r != CSK_SUCCESS) return fail(std::string("csk_update_weather: ") + csk_result_to_string(r));
        }
        if (csk_set_weather_drift(session.context(), options.weather_drift) != CSK_SUCCESS)
            return fail("csk_set_weather_drift failed");
        // Initialisation outside the frame, as an engine does at load time.
        if (session.prepare(&prepare_wall_ms, &error) != CSK_SUCCESS) return fail(error);
        if (!options.headless) {
            const bool ok = run_window(window, vulkan, session, options, &vehicle, &result, &error);
            vkDeviceWaitIdle(vulkan.device());
            if (!ok) return fail(error);
        } else if (options.out_sequence.empty()) {
            if (session.render(options.request, &result, &error) != CSK_SUCCESS) return fail(error);
        } else if (!render_sequence(session, options, &result, &error)) {
            return fail(error);
        }
        csk_get_memory_usage(session.context(), &memory);
    }
    if (!options.headless) window.destroy(vulkan);
    if (!vulkan.validation_messages().empty()) {
        for (const auto& m : vulkan.validation_messages()) std::fprintf(stderr, "validation: %s\n", m.c_str());
        return fail(std::to_string(vulkan.validation_messages().size()) + " validation message(s)");
    }

    if (!write_outputs(options, result, &error)) return fail(error);

    const auto& props = vulkan.properties();
    std::printf("device: %s (%s)\n", props.deviceName, vulkan.driver_description().c_str());
    std::printf("frame: %ux%u, preset %s, %u frame(s)\n", result.width, result.height, options.preset_name.c_str(),
                options.request.frames);
    std::printf("GPU time per pass (GPU timestamps, median over the frames that ran the pass):\n");
    nlohmann::json passes = nlohmann::json::array();
    for (const auto& [name, stats] : result.passes) {
        const double ms = median(stats.gpu_ms);
        double sum = 0.0;
        for (double t : stats.gpu_ms) sum += t;
        const double per_frame = result.frame_gpu_ms.empty() ? 0.0 : sum / double(result.frame_gpu_ms.size());
        std::printf("  %-8s %10.3f ms  (%zu frame%s)\n", name.c_str(), ms, stats.gpu_ms.size(),
                    stats.gpu_ms.size() == 1 ? "" : "s");
        // A pass that skips frames (the cloud shadow map's cascades): its cost a frame.
        if (stats.gpu_ms.size() > 1 && stats.gpu_ms.size() < result.frame_gpu_ms.size())
            std::printf("  %-8s %10.4f ms  a timed frame on average (its %zu frames' sum over %zu)\n", name.c_str(),
                        per_frame, stats.gpu_ms.size(), result.frame_gpu_ms.size());
        passes.push_back({{"name", name},
                          {"gpu_ms_median", ms},
                          {"gpu_ms_last", stats.gpu_ms.empty() ? 0.0 : stats.gpu_ms.back()},
                          {"gpu_ms_per_timed_frame", per_frame},
                          {"frames", stats.gpu_ms.size()}});
    }
    const double frame_ms = median(result.frame_gpu_ms);
    std::printf("  %-8s %10.3f ms  (median frame, %zu timed)\n", "total", frame_ms, result.frame_gpu_ms.size());
    std::printf("prepare (noise and weather, before the first frame): %.1f ms wall clock, record to fence\n",
                prepare_wall_ms);
    std::printf("memory: GPU %.2f MiB (noise %.2f, weather %.2f, views %.2f), host %.1f KiB\n",
                double(memory.gpu_bytes) / 1048576.0, double(memory.gpu_noise_bytes) / 1048576.0,
                double(memory.gpu_weather_bytes) / 1048576.0, double(memory.gpu_view_bytes) / 1048576.0,
                double(memory.host_bytes) / 1024.0);

    if (!options.stats_path.empty()) {
        nlohmann::json stats = {
            {"device", props.deviceName},
            {"driver", vulkan.driver_description()},
            {"width", result.width},
            {"height", result.height},
            {"preset", options.preset_name},
            {"frames", options.request.frames},
            {"passes", passes},
            {"frame_gpu_ms_median", frame_ms},
            {"prepare_wall_ms", prepare_wall_ms},
            {"memory", {{"gpu_bytes", memory.gpu_bytes}, {"host_bytes", memory.host_bytes}}},
        };
        std::ofstream file(options.stats_path);
        file << stats.dump(2) << "\n";
        if (!file) return fail("cannot write " + options.stats_path);
        std::printf("wrote %s\n", options.stats_path.c_str());
    }
    return kExitOk;
}
