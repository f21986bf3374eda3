#include "weather_io.h"

#include "image_io.h"

#include <cloudsky/cloudsky_metar.h>

// stb_image's decoder, private to this file (tinygltf carries its own copy).
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace sim {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A weather image as floats: coverage and type per pixel.
struct WeatherImage {
    uint32_t width = 0, height = 0;
    std::vector<float> coverage, type;
};

bool read_png(const std::string& path, WeatherImage* out, std::string* error) {
    int w = 0, h = 0, channels = 0;
    unsigned char* pixels = stbi_load(path.c_str(), &w, &h, &channels, 4);
    if (!pixels) {
        *error = path + ": not a PNG image (" + stbi_failure_reason() + ")";
        return false;
    }
    out->width = uint32_t(w);
    out->height = uint32_t(h);
    out->coverage.resize(size_t(w) * h);
    out->type.resize(size_t(w) * h);
    for (size_t i = 0; i < out->coverage.size(); ++i) {
        out->coverage[i] = pixels[4 * i] / 255.0f;
        out->type[i] = pixels[4 * i + 2] / 255.0f;
    }
    stbi_image_free(pixels);
    return true;
}

bool read_weather_exr(const std::string& path, WeatherImage* out, std::string* error) {
    ExrImage exr;
    if (!read_exr(path, &exr, error)) return false;
    const auto r = exr.channels.find("R");
    if (r == exr.channels.end()) {
        *error = path + ": the EXR has no R channel (coverage)";
        return false;
    }
    const auto b = exr.channels.find("B");
    out->width = exr.width;
    out->height = exr.height;
    out->coverage = r->second;
    out->type = b != exr.channels.end() ? b->second : std::vector<float>(r->second.size(), 0.5f);
    for (size_t i = 0; i < out->coverage.size(); ++i) {
        for (const float v : {out->coverage[i], out->type[i]}) {
            if (!(v >= 0.0f && v <= 1.0f)) {
                char message[160];
                std::snprintf(message, sizeof message, ": pixel (%zu, %zu) holds %g; R and B must be finite and 0..1",
                              i % exr.width, i / exr.width, double(v));
                *error = path + message;
                return false;
            }
        }
    }
    return true;
}

} // namespace

bool load_weather_image(const std::string& path, uint32_t map_size, std::vector<uint8_t>* texels, std::string* error) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        *error = path + ": no such file";
        return false;
    }
    WeatherImage image;
    if (ends_with(path, ".png")) {
        if (!read_png(path, &image, error)) return false;
    } else if (ends_with(path, ".exr")) {
        if (!read_weather_exr(path, &image, error)) return false;
    } else {
        *error = path + ": a weather image is .png or .exr";
        return false;
    }
    if (image.width == 0 || image.height == 0) {
        *error = path + ": the image is empty";
        return false;
    }
    // Bilinear over the periodic image: the map covers one world period, and so does the image.
    texels->assign(size_t(map_size) * map_size * 4, 0);
    auto at = [&](const std::vector<float>& channel, int64_t x, int64_t y) {
        const int64_t w = image.width, h = image.height;
        return channel[size_t(((y % h) + h) % h) * size_t(w) + size_t(((x % w) + w) % w)];
    };
    for (uint32_t j = 0; j < map_size; ++j)
        for (uint32_t i = 0; i < map_size; ++i) {
            const double fx = (i + 0.5) * image.width / map_size - 0.5, fy = (j + 0.5) * image.height / map_size - 0.5;
            const double x0 = std::floor(fx), y0 = std::floor(fy);
            const double tx = fx - x0, ty = fy - y0;
            uint8_t* t = &(*texels)[(size_t(j) * map_size + i) * 4];
            int c = 0;
            for (const std::vector<float>* channel : {&image.coverage, &image.type}) {
                const int64_t x = int64_t(x0), y = int64_t(y0);
                const double v = (1 - ty) * ((1 - tx) * at(*channel, x, y) + tx * at(*channel, x + 1, y)) +
                                 ty * ((1 - tx) * at(*channel, x, y + 1) + tx * at(*channel, x + 1, y + 1));
                t[c] = uint8_t(std::floor(std::min(std::max(v, 0.0), 1.0) * 255.0 + 0.5));
                c += 2; // R coverage, B type
            }
            t[3] = 255;
        }
    return true;
}

bool weather_from_metar(const std::string& report, uint32_t map_size, csk_settings* settings,
                        std::vector<uint8_t>* texels, std::string* error) {
    csk_metar_weather weather{};
    const char* message = nullptr;
    if (csk_metar_parse(report.c_str(), &weather, &message) != CSK_SUCCESS) {
        *error = std::string("malformed METAR report: ") + (message ? message : "");
        return false;
    }
    if (weather.flags & CSK_METAR_FLAG_WARNINGS) std::fprintf(stderr, "cloudsky-sim: METAR report: %s\n", message);
    texels->assign(size_t(map_size) * map_size * 4, 0);
    if (csk_metar_apply(&weather, settings->seed, settings, texels->data(), texels->size(), map_size, &message) !=
        CSK_SUCCESS) {
        *error = std::string("METAR report: ") + (message ? message : "");
        return false;
    }
    return true;
}

} // namespace sim
