#include "exr_writer.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>

namespace bench {
namespace {

// The file is little-endian, as is every machine we build for (x86-64, arm64).
template <typename T> void put(std::vector<char>& out, T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out.insert(out.end(), bytes, bytes + sizeof(T));
}

void put_string(std::vector<char>& out, const std::string& s) {
    out.insert(out.end(), s.begin(), s.end());
    out.push_back('\0');
}

void attribute(std::vector<char>& out, const char* name, const char* type, const std::vector<char>& value) {
    put_string(out, name);
    put_string(out, type);
    put<int32_t>(out, int32_t(value.size()));
    out.insert(out.end(), value.begin(), value.end());
}

} // namespace

bool write_exr_float(const std::string& path, int width, int height, std::vector<ExrChannel> channels,
                     std::string* error) {
    // Channels are stored sorted by name.
    std::sort(channels.begin(), channels.end(), [](const ExrChannel& a, const ExrChannel& b) { return a.name < b.name; });
    std::vector<char> file;
    put<int32_t>(file, 20000630); // magic number
    put<int32_t>(file, 2);        // version 2, single-part scanline file

    std::vector<char> value;
    for (const auto& c : channels) {
        put_string(value, c.name);
        put<int32_t>(value, 2); // FLOAT
        put<uint8_t>(value, 0); // pLinear
        value.insert(value.end(), 3, '\0');
        put<int32_t>(value, 1); // x sampling
        put<int32_t>(value, 1); // y sampling
    }
    value.push_back('\0');
    attribute(file, "channels", "chlist", value);
    attribute(file, "compression", "compression", std::vector<char>(1, '\0')); // NO_COMPRESSION
    value.clear();
    for (int32_t v : {0, 0, width - 1, height - 1}) put<int32_t>(value, v);
    attribute(file, "dataWindow", "box2i", value);
    attribute(file, "displayWindow", "box2i", value);
    attribute(file, "lineOrder", "lineOrder", std::vector<char>(1, '\0')); // INCREASING_Y
    value.clear();
    put<float>(value, 1.0f);
    attribute(file, "pixelAspectRatio", "float", value);
    value.clear();
    put<float>(value, 0.0f);
    put<float>(value, 0.0f);
    attribute(file, "screenWindowCenter", "v2f", value);
    value.clear();
    put<float>(value, 1.0f);
    attribute(file, "screenWindowWidth", "float", value);
    file.push_back('\0'); // end of header

    // Offset table: one entry per scanline (uncompressed files have one line per block).
    const size_t line_bytes = 8 + channels.size() * size_t(width) * sizeof(float);
    const size_t table_start = file.size();
    const size_t first_line = table_start + size_t(height) * 8;
    for (int y = 0; y < height; ++y) put<uint64_t>(file, uint64_t(first_line + size_t(y) * line_bytes));
    for (int y = 0; y < height; ++y) {
        put<int32_t>(file, y);
        put<int32_t>(file, int32_t(line_bytes - 8));
        for (const auto& c : channels)
            for (int x = 0; x < width; ++x) put<float>(file, c.data[(size_t(y) * width + x) * c.stride]);
    }
    std::ofstream out(path, std::ios::binary);
    out.write(file.data(), std::streamsize(file.size()));
    if (!out) {
        *error = "cannot write " + path;
        return false;
    }
    return true;
}

} // namespace bench
