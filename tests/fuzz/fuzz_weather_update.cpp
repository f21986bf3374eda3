// libFuzzer target: bytes -> csk_weather_update -> the update's checks and conversion
// (csk_update_weather without the GPU: passes/weather_pass.h).
//
// The first 28 bytes give the map size (256 << (b % 5)), the region (x, y, width, height:
// small values mostly, with the raw bits sometimes), the format byte, the row pitch, a cut
// of data_bytes and the transition; the rest are the texels, and data_bytes never claims
// more than the fuzzer gave (so ASan sees any read beyond what a host declared).
// Invariants (abort on violation): a refusal is an error with a message ID; an accepted
// update lies inside the map, fits the budget, and its conversion writes exactly
// width * height * 4 bytes whose R and B are the input's (rounded for floats).
#include "passes/weather_pass.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

[[noreturn]] void violated(const char* what) {
    std::fprintf(stderr, "fuzz_weather_update: invariant violated: %s\n", what);
    std::abort();
}

csk_log_id g_last_id = CSK_LOG_ID_NONE;
void on_log(void*, csk_log_level, csk_log_id id, const char*) { g_last_id = id; }

uint32_t read_u32(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 28) return 0;
    const uint32_t map_size = 256u << (data[0] % 5);
    const bool raw = data[1] & 1;
    auto field = [&](int k) { // a region coordinate: small and meaningful, or any value
        const uint32_t v = read_u32(data + 2 + 4 * k);
        return raw ? v : v % (map_size + 8);
    };
    csk_weather_update u{};
    u.x = field(0);
    u.y = field(1);
    u.width = raw ? field(2) : field(2) % 64;
    u.height = raw ? field(3) : field(3) % 64;
    u.format = csk_weather_format(data[18] % 4);
    u.row_pitch_bytes = data[19] & 1 ? size_t(data[20]) * 8 : 0;
    double transition;
    std::memcpy(&transition, data + 20, sizeof transition);
    u.transition_s = data[19] & 2 ? transition : 0.0;
    const std::vector<uint8_t> texels(data + 28, data + size);
    u.texels = texels.empty() ? nullptr : texels.data();
    u.data_bytes = texels.size() - (data[19] & 4 ? std::min<size_t>(texels.size(), data[21]) : 0);

    const csk::Logger log{&on_log, nullptr};
    g_last_id = CSK_LOG_ID_NONE;
    VkDeviceSize bytes = 0;
    const VkDeviceSize budget = 1u << 16;
    const csk_result r = csk::check_weather_update(log, map_size, budget, u, &bytes);
    if (r != CSK_SUCCESS) {
        if (r >= 0) violated("a refusal with a non-error result");
        if (g_last_id == CSK_LOG_ID_NONE) violated("a refusal without a message ID");
        return 0;
    }
    if (u.width == 0 || u.height == 0 || u.x + uint64_t(u.width) > map_size || u.y + uint64_t(u.height) > map_size)
        violated("an accepted region outside the map");
    if (bytes != uint64_t(u.width) * u.height * 4 || bytes > budget) violated("the staged size is wrong");
    std::vector<unsigned char> out(size_t(bytes) + 16, 0xAB);
    csk::convert_weather_texels(u, out.data());
    for (size_t i = size_t(bytes); i < out.size(); ++i)
        if (out[i] != 0xAB) violated("the conversion wrote beyond the staged bytes");
    const size_t texel = u.format == CSK_WEATHER_FORMAT_RGBA8_UNORM ? 4 : 16;
    const size_t pitch = u.row_pitch_bytes ? u.row_pitch_bytes : size_t(u.width) * texel;
    for (uint32_t j = 0; j < u.height; ++j)
        for (uint32_t i = 0; i < u.width; ++i) {
            const unsigned char* in = texels.data() + j * pitch + i * texel;
            const unsigned char* o = out.data() + (size_t(j) * u.width + i) * 4;
            for (int c : {0, 2}) {
                uint8_t expected = in[c];
                if (texel == 16) {
                    float v;
                    std::memcpy(&v, in + 4 * c, 4);
                    expected = uint8_t(std::floor(v * 255.0f + 0.5f));
                }
                if (o[c] != expected) violated("a converted texel differs from the input");
            }
        }
    return 0;
}
