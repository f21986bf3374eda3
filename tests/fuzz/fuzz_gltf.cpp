// libFuzzer target: bytes -> scene::load_gltf_from_memory (cloudsky-sim's glTF loader, on
// tinygltf). The first byte picks the container (odd: .glb, even: .gltf JSON), the rest is
// the file. Invariants (abort on violation): a refusal comes with a message naming the file;
// an accepted scene is drawable: every mesh's arrays agree in length, every index is inside
// its vertices, every material and texture reference exists, every value (positions, normals,
// uvs, vertex colours) is finite.
#include "scene/scene.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

[[noreturn]] void violated(const char* what) {
    std::fprintf(stderr, "fuzz_gltf: invariant violated: %s\n", what);
    std::abort();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const bool binary = data[0] & 1;
    scene::Scene s;
    std::string error;
    // No base directory: external files are not opened ("fuzz" has no files beside it).
    if (!scene::load_gltf_from_memory(data + 1, size - 1, binary, "/nonexistent-fuzz-dir", "fuzz.gltf", &s, &error)) {
        if (error.find("fuzz.gltf") == std::string::npos) violated("a refusal without the file's name");
        return 0;
    }
    if (s.meshes.empty() || s.materials.empty()) violated("an accepted scene with nothing to draw");
    for (const scene::Mesh& m : s.meshes) {
        const size_t vertices = m.positions.size() / 3;
        if (m.positions.size() % 3 || m.normals.size() != m.positions.size() || m.uvs.size() != vertices * 2)
            violated("vertex arrays disagree");
        if (!m.colors.empty() && m.colors.size() != vertices * 4) violated("vertex colours disagree");
        for (float v : m.colors)
            if (!std::isfinite(v)) violated("a non-finite vertex colour");
        for (float v : m.uvs)
            if (!std::isfinite(v)) violated("a non-finite uv");
        if (m.indices.size() % 3) violated("indices not in triangles");
        for (uint32_t i : m.indices)
            if (i >= vertices) violated("an index past the vertices");
        if (m.material >= s.materials.size()) violated("a missing material");
        for (float v : m.positions)
            if (!std::isfinite(v)) violated("a non-finite position");
        for (float v : m.normals)
            if (!std::isfinite(v)) violated("a non-finite normal");
        for (double o : m.origin)
            if (!std::isfinite(o)) violated("a non-finite origin");
    }
    for (const scene::Material& mat : s.materials) {
        if (mat.texture >= int(s.textures.size())) violated("a missing texture");
        for (float c : mat.base_color)
            if (!std::isfinite(c)) violated("a non-finite colour");
    }
    for (const scene::Texture& t : s.textures)
        if (t.rgba.size() != size_t(t.width) * t.height * 4) violated("a texture of the wrong size");
    return 0;
}
