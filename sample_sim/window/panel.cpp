#include "panel.h"

#include "cli.h" // kWeatherMapSize

#include <cloudsky/cloudsky_metar.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_vulkan.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace sim {
namespace {

// The weather scenarios: METAR reports (docs/weather-metar.md), the front as a transition.
struct Scenario {
    const char* name;
    const char* report;
    double transition_s;
};
const Scenario kScenarios[] = {
    {"clear", "XSIM 151200Z 24005KT CAVOK 15/05 Q1020", 0.0},
    {"scattered cumulus", "XSIM 151200Z 24008KT 9999 SCT035TCU 22/12 Q1016", 0.0},
    {"overcast stratus", "XSIM 151200Z 18006KT 4000 BR OVC008 10/09 Q1008", 0.0},
    {"a front moving in (60 s)", "XSIM 151200Z 20018G28KT 6000 -RA BKN012 OVC025 12/10 Q1002", 60.0},
};

} // namespace

Panel::~Panel() = default;

bool Panel::init(Window& window, host::HeadlessVulkan& vulkan, std::string* error) {
    const VkDevice device = vulkan.device();
    VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
    VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pool.maxSets = 16;
    pool.poolSizeCount = 1;
    pool.pPoolSizes = sizes;
    if (vkCreateDescriptorPool(device, &pool, nullptr, &pool_) != VK_SUCCESS) {
        *error = "the panel's descriptor pool could not be created";
        return false;
    }
    // Over the blitted frame: load it, draw, leave it for presentation.
    VkAttachmentDescription color{};
    color.format = window.format();
    color.samples = VK_SAMPLE_COUNT_1_BIT;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    color.initialLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription subpass{};
    subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    subpass.colorAttachmentCount = 1;
    subpass.pColorAttachments = &ref;
    // After the blit of the frame (its layout transition included), before presentation.
    const VkSubpassDependency dependencies[2] = {
        {VK_SUBPASS_EXTERNAL, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
         VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, 0},
        {0, VK_SUBPASS_EXTERNAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT,
         VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, 0, 0}};
    VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rp.attachmentCount = 1;
    rp.pAttachments = &color;
    rp.subpassCount = 1;
    rp.pSubpasses = &subpass;
    rp.dependencyCount = 2;
    rp.pDependencies = dependencies;
    if (vkCreateRenderPass(device, &rp, nullptr, &render_pass_) != VK_SUCCESS) {
        *error = "the panel's render pass could not be created";
        return false;
    }
    device_ = device;
    glfw_ = window.handle();
    if (!make_framebuffers(window, error)) return false;

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr; // no imgui.ini beside the user's files
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForVulkan(window.handle(), true);
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = vulkan.instance();
    info.PhysicalDevice = vulkan.physical_device();
    info.Device = device;
    info.QueueFamily = vulkan.queue_family();
    info.Queue = vulkan.queue();
    info.DescriptorPool = pool_;
    info.MinImageCount = 2;
    info.ImageCount = uint32_t(window.images().size());
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    if (!ImGui_ImplVulkan_Init(&info, render_pass_)) {
        *error = "ImGui_ImplVulkan_Init failed";
        return false;
    }
    if (!vulkan.run_commands([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); }, error)) return false;
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    return true;
}

void Panel::destroy(host::HeadlessVulkan& vulkan) {
    if (!device_) return;
    vkDeviceWaitIdle(vulkan.device());
    ImGui_ImplVulkan_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    destroy_framebuffers();
    vkDestroyRenderPass(device_, render_pass_, nullptr);
    vkDestroyDescriptorPool(device_, pool_, nullptr);
    device_ = VK_NULL_HANDLE;
}

bool Panel::make_framebuffers(const Window& window, std::string* error) {
    destroy_framebuffers();
    for (VkImage image : window.images()) {
        VkImageViewCreateInfo v{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        v.image = image;
        v.viewType = VK_IMAGE_VIEW_TYPE_2D;
        v.format = window.format();
        v.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView view = VK_NULL_HANDLE;
        if (vkCreateImageView(device_, &v, nullptr, &view) != VK_SUCCESS) {
            *error = "a swapchain image view could not be created";
            return false;
        }
        views_.push_back(view);
        VkFramebufferCreateInfo f{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        f.renderPass = render_pass_;
        f.attachmentCount = 1;
        f.pAttachments = &view;
        f.width = window.extent().width;
        f.height = window.extent().height;
        f.layers = 1;
        VkFramebuffer framebuffer = VK_NULL_HANDLE;
        if (vkCreateFramebuffer(device_, &f, nullptr, &framebuffer) != VK_SUCCESS) {
            *error = "a panel framebuffer could not be created";
            return false;
        }
        framebuffers_.push_back(framebuffer);
    }
    generation_ = window.generation();
    return true;
}

void Panel::destroy_framebuffers() {
    for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(device_, f, nullptr);
    for (VkImageView v : views_) vkDestroyImageView(device_, v, nullptr);
    framebuffers_.clear();
    views_.clear();
}

bool Panel::wants_keyboard() const { return active() && visible_ && ImGui::GetIO().WantCaptureKeyboard; }

void Panel::apply_metar(csk_context* context, const char* report, double transition_s) {
    csk_metar_weather weather{};
    const char* problem = nullptr;
    csk_settings settings{};
    csk_get_settings(context, &settings);
    std::vector<uint8_t> texels(size_t(kWeatherMapSize) * kWeatherMapSize * 4);
    if (csk_metar_parse(report, &weather, &problem) != CSK_SUCCESS ||
        csk_metar_apply(&weather, settings.seed, &settings, texels.data(), texels.size(), kWeatherMapSize, &problem) !=
            CSK_SUCCESS) {
        message_ = std::string("METAR: ") + (problem ? problem : "refused");
        return;
    }
    csk_weather_update update{};
    update.type = CSK_STRUCTURE_TYPE_WEATHER_UPDATE;
    update.width = update.height = kWeatherMapSize;
    update.format = CSK_WEATHER_FORMAT_RGBA8_UNORM;
    update.texels = texels.data();
    update.data_bytes = texels.size();
    update.transition_s = transition_s;
    const csk_result r = csk_update_weather(context, &update);
    if (r != CSK_SUCCESS) {
        message_ = std::string("csk_update_weather: ") + csk_result_to_string(r);
        return;
    }
    csk_set_settings(context, &settings);
    csk_set_weather_drift(context, transition_s > 0.0 ? 1.0f : 0.0f); // a front drifts with the wind
    message_.clear();
}

void Panel::build(csk_context* context, const std::map<std::string, double>& passes, double frame_ms,
                  PanelView* view, const std::string& status) {
    if (!active()) return;
    const bool f1 = glfwGetKey(glfw_, GLFW_KEY_F1) == GLFW_PRESS;
    if (f1 && !toggle_key_) visible_ = !visible_;
    toggle_key_ = f1;
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    frame_history_.push_back(float(frame_ms));
    if (frame_history_.size() > 240) frame_history_.erase(frame_history_.begin());
    if (visible_) {
        ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
        ImGui::SetNextWindowSize(ImVec2(360, 520), ImGuiCond_FirstUseEver);
        ImGui::Begin("cloudsky (F1 hides)");
        ImGui::TextUnformatted(status.c_str());
        // GPU time per pass (timestamps), and the frame's total over the last 240 frames.
        for (const auto& [name, ms] : passes) ImGui::Text("%-16s %8.3f ms", name.c_str(), ms);
        ImGui::PlotLines("frame ms", frame_history_.data(), int(frame_history_.size()), 0, nullptr, 0.0f, FLT_MAX,
                         ImVec2(0, 60));
        csk_settings settings{};
        csk_get_settings(context, &settings);
        // Presets: a switch keeps the seed (same noise and weather).
        int preset = int(settings.preset);
        const char* names[CSK_PRESET_COUNT_ - 1];
        for (int p = 1; p < CSK_PRESET_COUNT_; ++p) names[p - 1] = csk_preset_name(csk_preset(p));
        int index = std::max(0, preset - 1);
        if (ImGui::Combo("preset", &index, names, CSK_PRESET_COUNT_ - 1)) {
            csk_settings next{};
            csk_settings_default(csk_preset(index + 1), &next);
            next.seed = settings.seed;
            csk_set_settings(context, &next);
        }
        if (ImGui::CollapsingHeader("weather", ImGuiTreeNodeFlags_DefaultOpen)) {
            for (const Scenario& s : kScenarios)
                if (ImGui::Button(s.name)) apply_metar(context, s.report, s.transition_s);
            csk_weather_state state{};
            state.type = CSK_STRUCTURE_TYPE_WEATHER_STATE;
            if (csk_get_weather_state(context, &state) == CSK_SUCCESS && state.transition_running)
                ImGui::ProgressBar(state.blend, ImVec2(-1, 0), "transition");
        }
        if (ImGui::CollapsingHeader("sun", ImGuiTreeNodeFlags_DefaultOpen)) {
            ImGui::Checkbox("time of day", &view->time_of_day);
            if (view->time_of_day) {
                const double h0 = 0.0, h1 = 24.0;
                ImGui::SliderScalar("hour", ImGuiDataType_Double, &view->hour, &h0, &h1, "%.2f h");
            } else {
                const double a0 = 0.0, a1 = 360.0, e0 = -10.0, e1 = 90.0;
                ImGui::SliderScalar("azimuth", ImGuiDataType_Double, &view->sun_azimuth_deg, &a0, &a1, "%.1f deg");
                ImGui::SliderScalar("elevation", ImGuiDataType_Double, &view->sun_elevation_deg, &e0, &e1, "%.1f deg");
            }
        }
        // Every field of csk_settings, from the library's own reflection.
        if (ImGui::CollapsingHeader("cloud settings")) {
            for (uint32_t i = 0; i < csk_param_count(); ++i) {
                csk_param_info info{};
                if (csk_param_get_info(i, &info) != CSK_SUCCESS || std::string(info.name) == "preset") continue;
                double value = 0.0;
                csk_param_get(&settings, i, &value);
                const double speed = info.kind == CSK_PARAM_KIND_FLOAT ? std::max(std::fabs(value) * 0.005, 1e-4) : 0.2;
                const char* format = info.kind == CSK_PARAM_KIND_FLOAT ? "%.5g" : "%.0f";
                if (ImGui::DragScalar(info.name, ImGuiDataType_Double, &value, float(speed), &info.min_value,
                                      &info.max_value, format)) {
                    if (info.kind != CSK_PARAM_KIND_FLOAT) value = std::round(value);
                    csk_settings next = settings;
                    const char* problem = nullptr;
                    if (csk_param_set(&next, i, value) == CSK_SUCCESS &&
                        csk_settings_validate(&next, nullptr, &problem) == CSK_SUCCESS) {
                        csk_set_settings(context, &next);
                        settings = next;
                        message_.clear();
                    } else {
                        message_ = problem ? problem : "refused";
                    }
                }
                if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s (%s)", info.description, info.unit);
            }
        }
        if (!message_.empty()) ImGui::TextColored(ImVec4(1.0f, 0.5f, 0.4f, 1.0f), "%s", message_.c_str());
        ImGui::End();
    }
    ImGui::Render();
    if (view->time_of_day) {
        // Sunrise in the east at 6, highest (60 deg) at noon in the south, sunset at 18.
        const double day = (view->hour - 6.0) / 12.0;
        view->sun_elevation_deg = 60.0 * std::sin(day * 3.14159265358979323846);
        view->sun_azimuth_deg = 90.0 + 180.0 * day;
    }
}

void Panel::record(VkCommandBuffer cmd, const Window& window, uint32_t image) {
    if (window.generation() != generation_) {
        std::string error;
        if (!make_framebuffers(window, &error)) return;
    }
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = render_pass_;
    begin.framebuffer = framebuffers_[image];
    begin.renderArea.extent = window.extent();
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    vkCmdEndRenderPass(cmd);
}

} // namespace sim
