// The glTF corpus (tests/data/gltf, README.md there): public sample files and generated cases,
// each loading or refused with the message its row in cases.tsv gives; and what the decoders
// of compressed content give against the same content uncompressed.
#include "scene/scene.h"

#include "../common/gltf_corpus.h"
#include "../common/gltf_writer.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

namespace {

const std::string kCorpus = CSK_GLTF_CORPUS;

// Loads `path`, with what the loader writes on stderr meanwhile.
struct Loaded {
    bool ok = false;
    std::string error, notes;
    scene::Scene scene;
};
Loaded load_capturing_stderr(const std::string& path) {
    Loaded r;
    std::fflush(stderr);
    FILE* capture = std::tmpfile();
    const int saved = dup(2);
    dup2(fileno(capture), 2);
    r.ok = scene::load_gltf(path, &r.scene, &r.error);
    std::fflush(stderr);
    dup2(saved, 2);
    close(saved);
    std::rewind(capture);
    char buffer[4096];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, capture)) > 0) r.notes.append(buffer, n);
    std::fclose(capture);
    return r;
}

// World-space bounds of a loaded scene: min xyz, max xyz.
std::array<double, 6> bounds(const scene::Scene& s) {
    std::array<double, 6> b{1e300, 1e300, 1e300, -1e300, -1e300, -1e300};
    for (const scene::Mesh& m : s.meshes)
        for (size_t i = 0; i < m.positions.size(); i += 3)
            for (int k = 0; k < 3; ++k) {
                const double v = m.origin[size_t(k)] + double(m.positions[i + size_t(k)]);
                b[size_t(k)] = std::min(b[size_t(k)], v);
                b[size_t(k) + 3] = std::max(b[size_t(k) + 3], v);
            }
    return b;
}

size_t triangles(const scene::Scene& s) {
    size_t n = 0;
    for (const scene::Mesh& m : s.meshes) n += m.indices.size() / 3;
    return n;
}

TEST(GltfCorpus, EveryFileLoadsOrIsRefusedWithItsMessage) {
    const std::vector<testgltf::CorpusCase> cases = testgltf::corpus_cases(kCorpus);
    ASSERT_GE(cases.size(), 40u) << kCorpus << "/cases.tsv";
    // The table names every .gltf and .glb of the corpus once.
    std::set<std::string> listed, files;
    for (const auto& c : cases) EXPECT_TRUE(listed.insert(c.file).second) << "listed twice: " << c.file;
    for (const auto& e : std::filesystem::recursive_directory_iterator(kCorpus)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".gltf" || ext == ".glb") files.insert(std::filesystem::relative(e.path(), kCorpus).string());
    }
    EXPECT_EQ(listed, files) << "cases.tsv and the corpus' files differ";
    size_t loaded = 0, refused = 0;
    for (const auto& c : cases) {
        const std::string path = kCorpus + "/" + c.file;
        const Loaded r = load_capturing_stderr(path);
        if (c.loads) {
            EXPECT_TRUE(r.ok) << c.file << " (" << c.what << "): " << r.error;
            if (!r.ok) continue;
            ++loaded;
            EXPECT_GT(triangles(r.scene), 0u) << c.file;
            if (!c.message.empty()) {
                EXPECT_NE(r.notes.find(c.message), std::string::npos) << c.file << ": " << r.notes;
            }
        } else {
            EXPECT_FALSE(r.ok) << c.file << " (" << c.what << ") loads, expected refused with: " << c.message;
            if (r.ok) continue;
            ++refused;
            EXPECT_EQ(r.error.rfind(path, 0), 0u) << "the message starts with the file's name: " << r.error;
            EXPECT_NE(r.error.find(c.message), std::string::npos) << c.file << ": " << r.error;
        }
        std::printf("%-70s %s\n", c.file.c_str(), r.ok ? "loads" : r.error.substr(path.size() + 2, 110).c_str());
    }
    std::printf("%zu files: %zu load, %zu refused as expected\n", cases.size(), loaded, refused);
}

// What the decoders give, against the same content uncompressed or from the same pixels.
TEST(GltfCorpus, CompressedFilesGiveTheirUncompressedGeometryAndPixels) {
    auto must_load = [](const std::string& file) {
        Loaded r = load_capturing_stderr(kCorpus + "/" + file);
        EXPECT_TRUE(r.ok) << file << ": " << r.error;
        return r;
    };
    // The Khronos Box, plain (.glb), Draco and meshopt + quantized (glTF-Transform's test
    // files): the same 12 triangles in the same unit cube about the origin.
    const Loaded plain = must_load("gltf-transform/Box.glb");
    for (const char* file : {"gltf-transform/BoxDraco.gltf", "gltf-transform/BoxMeshopt.gltf", "gltf-transform/BoxMeshopt.glb"}) {
        const Loaded c = must_load(file);
        if (!c.ok || !plain.ok) continue;
        EXPECT_EQ(triangles(c.scene), triangles(plain.scene)) << file;
        const auto a = bounds(plain.scene), b = bounds(c.scene);
        for (int k = 0; k < 6; ++k) EXPECT_NEAR(a[size_t(k)], b[size_t(k)], 1e-3) << file << " bound " << k;
        // Unit normals, along the axes (octahedral and Draco's normal coding within 1%).
        for (const scene::Mesh& m : c.scene.meshes)
            for (size_t i = 0; i < m.normals.size(); i += 3) {
                const double big = std::max({std::fabs(m.normals[i]), std::fabs(m.normals[i + 1]), std::fabs(m.normals[i + 2])});
                EXPECT_NEAR(big, 1.0, 0.01) << file << " normal " << i / 3;
            }
    }
    // The generated boxes (meshopt with the EXPONENTIAL and OCTAHEDRAL filters, INDICES in a
    // .glb, Draco with uvs, sparse, quantized): the unit box standing on y = 0, 12 triangles.
    for (const char* file : {"generated/meshopt_filters_triangles.gltf", "generated/meshopt_sequence_u32.glb",
                             "generated/meshopt_optional_with_fallback_data.gltf", "generated/draco_box_textured.gltf",
                             "generated/sparse_positions_without_view.gltf", "generated/quantized_short_positions.gltf"}) {
        const Loaded c = must_load(file);
        if (!c.ok) continue;
        EXPECT_EQ(triangles(c.scene), 12u) << file;
        const auto b = bounds(c.scene);
        const std::array<double, 6> expected{-0.5, 0.0, -0.5, 0.5, 1.0, 0.5};
        for (int k = 0; k < 6; ++k) EXPECT_NEAR(b[size_t(k)], expected[size_t(k)], 1e-3) << file << " bound " << k;
    }
    // Draco's uvs: the box's corners (0 or 1, 12-bit quantized).
    const Loaded draco = must_load("generated/draco_box_textured.gltf");
    if (draco.ok) {
        for (float uv : draco.scene.meshes.at(0).uvs) EXPECT_NEAR(std::min(std::fabs(uv), std::fabs(uv - 1.0f)), 0.0f, 1e-3f);
    }
    // The lossless WebP and the PNG of the same 4x4 pattern decode to the same texels.
    const Loaded webp = must_load("generated/webp_required.gltf"), png = must_load("generated/ktx2_with_png_fallback.gltf");
    if (webp.ok && png.ok) {
        ASSERT_EQ(webp.scene.textures.size(), 1u);
        ASSERT_EQ(png.scene.textures.size(), 1u);
        EXPECT_EQ(webp.scene.textures[0].width, 4u);
        EXPECT_EQ(webp.scene.textures[0].rgba, png.scene.textures[0].rgba);
    }
    // An optional WebP beside a PNG fallback: the WebP (the validator's red VP8L) is drawn.
    const Loaded both = must_load("generated/webp_optional_png_fallback.gltf");
    if (both.ok) {
        ASSERT_EQ(both.scene.textures.size(), 1u);
        const auto& t = both.scene.textures[0].rgba;
        ASSERT_GE(t.size(), 4u);
        EXPECT_GT(t[0], 200);
        EXPECT_LT(t[1], 40);
        EXPECT_LT(t[2], 40);
    }
}

} // namespace

namespace {

// A .glb whose image buffer view reaches past the BIN chunk: tinygltf 2.7 hands the image
// callback that view unchecked (fuzz_gltf found the heap overflow); the loader refuses it.
TEST(GltfCorpus, AnImageViewPastItsBufferIsRefused) {
    nlohmann::json doc = testgltf::quad_document(-1, 1, 0, 1, -5);
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    doc["textures"] = {{{"source", 0}}};
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 100000}});
    doc["images"] = {{{"bufferView", doc["bufferViews"].size() - 1}, {"mimeType", "image/png"}}};
    const std::string text = doc.dump();
    scene::Scene s;
    std::string error;
    EXPECT_FALSE(scene::load_gltf_from_memory(reinterpret_cast<const uint8_t*>(text.data()), text.size(), false, ".",
                                              "view.gltf", &s, &error));
    EXPECT_NE(error.find("bufferView reaches past its buffer"), std::string::npos) << error;
}

} // namespace
