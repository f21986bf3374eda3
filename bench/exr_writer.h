// A minimal OpenEXR writer (uncompressed scanlines, 32-bit float channels), so that
// cloudsky-bench depends on nothing but the Vulkan loader and the C++ runtime and can be
// copied to a GPU machine as it is. Written from the OpenEXR file-layout documentation.
#pragma once

#include <string>
#include <vector>

namespace bench {

struct ExrChannel {
    std::string name;
    const float* data; // width * height values, row-major, top row first
    size_t stride;     // floats between consecutive pixels (4 for RGBA, 1 for planar)
};

bool write_exr_float(const std::string& path, int width, int height, std::vector<ExrChannel> channels,
                     std::string* error);

} // namespace bench
