#include "image_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>

namespace sim {
namespace {

bool make_parent(const std::string& path, std::string* error) {
    std::error_code ec;
    const auto parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    if (ec) {
        *error = "cannot create the folder of " + path + ": " + ec.message();
        return false;
    }
    return true;
}

} // namespace

bool read_exr(const std::string& path, ExrImage* out, std::string* error) {
    try {
        Imf::InputFile file(path.c_str());
        const auto window = file.header().dataWindow();
        const int w = window.max.x - window.min.x + 1, h = window.max.y - window.min.y + 1;
        if (w <= 0 || h <= 0 || w > 65536 || h > 65536) {
            *error = path + ": an image of " + std::to_string(w) + "x" + std::to_string(h);
            return false;
        }
        *out = ExrImage{};
        out->width = uint32_t(w);
        out->height = uint32_t(h);
        Imf::FrameBuffer fb;
        for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
            std::vector<float>& values = out->channels[it.name()];
            values.assign(size_t(w) * size_t(h), 0.0f);
            // The slice's base is addressed from the data window's origin.
            char* base = reinterpret_cast<char*>(values.data()) -
                         (ptrdiff_t(window.min.x) + ptrdiff_t(window.min.y) * w) * ptrdiff_t(sizeof(float));
            fb.insert(it.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * size_t(w)));
        }
        file.setFrameBuffer(fb);
        file.readPixels(window.min.y, window.max.y);
    } catch (const std::exception& e) {
        *error = "cannot read " + path + ": " + e.what();
        return false;
    }
    return true;
}

bool write_exr(const std::string& path, uint32_t width, uint32_t height, const std::vector<float>& color,
               const std::vector<float>& cloud, const std::vector<float>& depth, std::string* error) {
    if (!make_parent(path, error)) return false;
    const size_t pixels = size_t(width) * height;
    if (color.size() != pixels * 4 || cloud.size() != pixels * 4 || depth.size() != pixels) {
        *error = "internal: image buffers have the wrong size for " + path;
        return false;
    }
    try {
        Imf::Header header(static_cast<int>(width), static_cast<int>(height));
        const char* rgba_names[4] = {"R", "G", "B", nullptr};
        const char* cloud_names[4] = {"cloud.R", "cloud.G", "cloud.B", "cloud.A"};
        Imf::FrameBuffer fb;
        const size_t stride4 = 4 * sizeof(float);
        for (int c = 0; c < 3; ++c) {
            header.channels().insert(rgba_names[c], Imf::Channel(Imf::FLOAT));
            fb.insert(rgba_names[c], Imf::Slice(Imf::FLOAT, (char*)(color.data() + c), stride4, stride4 * width));
        }
        for (int c = 0; c < 4; ++c) {
            header.channels().insert(cloud_names[c], Imf::Channel(Imf::FLOAT));
            fb.insert(cloud_names[c], Imf::Slice(Imf::FLOAT, (char*)(cloud.data() + c), stride4, stride4 * width));
        }
        header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
        fb.insert("Z", Imf::Slice(Imf::FLOAT, (char*)depth.data(), sizeof(float), sizeof(float) * width));
        Imf::OutputFile file(path.c_str(), header);
        file.setFrameBuffer(fb);
        file.writePixels(int(height));
    } catch (const std::exception& e) {
        *error = "cannot write " + path + ": " + e.what();
        return false;
    }
    return true;
}

float tone_map_channel(float linear, double exposure) {
    // ACES filmic fit (Narkowicz 2015), then the sRGB transfer function.
    double x = std::max(0.0, double(linear) * exposure);
    double mapped = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
    mapped = std::clamp(mapped, 0.0, 1.0);
    double srgb = mapped <= 0.0031308 ? 12.92 * mapped : 1.055 * std::pow(mapped, 1.0 / 2.4) - 0.055;
    return float(srgb);
}

bool write_png(const std::string& path, uint32_t width, uint32_t height, const std::vector<float>& color,
               double exposure, std::string* error) {
    if (!make_parent(path, error)) return false;
    std::vector<unsigned char> bytes(size_t(width) * height * 3);
    for (size_t i = 0; i < size_t(width) * height; ++i)
        for (int c = 0; c < 3; ++c)
            bytes[i * 3 + c] = (unsigned char)std::lround(255.0f * tone_map_channel(color[i * 4 + c], exposure));
    if (!stbi_write_png(path.c_str(), int(width), int(height), 3, bytes.data(), int(width) * 3)) {
        *error = "cannot write " + path;
        return false;
    }
    return true;
}

} // namespace sim
